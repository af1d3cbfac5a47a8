#pragma once
/// A pipeline that runs end to end in a fraction of a second, as files: a tiny dataset (one pass of
/// `profiles` profiles of `width` points, a binary PCD written by hand, a sensor moving along y)
/// and a config that maps it and writes cloud.pcd, cloud.ply, map.bt and map.ot. For the commit
/// tests (kills, concurrent runs, a full disk) and the bad-input catalogue's output cases.
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>
#include <string>

namespace cellmap::test {

/// Relative path -> bytes: `data/` (the dataset) and `tiny.yaml` (the config, output `out`).
inline std::map<std::string, std::string> tinyRunFiles(int profiles = 30, int width = 40) {
  std::map<std::string, std::string> files;
  std::ostringstream pcd;
  pcd << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
         "TYPE F F F\nCOUNT 1 1 1\nWIDTH "
      << width << "\nHEIGHT " << profiles << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
      << width * profiles << "\nDATA binary\n";
  std::string data = pcd.str();
  for (int r = 0; r < profiles; ++r)
    for (int c = 0; c < width; ++c) {
      const float xyz[3] = {-0.1f + 0.2f * static_cast<float>(c) / static_cast<float>(width - 1),
                            0.0f, 0.4f + 0.05f * static_cast<float>(std::sin(0.3 * c + 0.2 * r))};
      data.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
    }
  files["data/p/profiles.pcd"] = data;
  std::ostringstream stamps;
  stamps << "index,time,encoder\n";
  for (int r = 0; r < profiles; ++r) stamps << r << "," << 0.1 * (r + 1) << ",0\n";
  files["data/p/stamps.csv"] = stamps.str();
  // The sensor looks along world z, moving along y at 0.1 m/s.
  std::ostringstream poses;
  const double end = 0.1 * (profiles + 2);
  poses << "# t x y z qx qy qz qw: T_world_sensor\n0 0 0 0 0 0 0 1\n"
        << end << " 0 " << 0.1 * end << " 0 0 0 0 1\n";
  files["data/p/poses.tum"] = poses.str();
  files["data/dataset.yaml"] =
      "format: cellmap-dataset/1\nname: tiny\nsensor:\n  vendor: test\n  model: tiny\n"
      "  points_per_profile: " +
      std::to_string(width) +
      "\n  units: m\ncalibration:\n  poses: sensor\n  time_offset: 0.0\npasses:\n"
      "  - name: p\n    profiles: p/profiles.pcd\n    stamps: p/stamps.csv\n"
      "    poses: p/poses.tum\n";
  files["tiny.yaml"] =
      "name: tiny\ndataset: data\noutput: out\nstages:\n  - stage: profiles.load\n"
      "  - stage: map.octomap\n    resolution: 10 mm\n"
      "  - stage: export.cloud\n    files: [cloud.pcd, cloud.ply]\n"
      "  - stage: export.octree\n    files: [map.bt, map.ot]\n";
  return files;
}

}  // namespace cellmap::test
