// Fuzzes dataset.yaml through readDataset() and, where it reads, loadDataset() on a small valid
// dataset laid out like the shipped ones (pass_0 ... pass_3, part/, process_path.yaml,
// ground_truth.yaml), so that every key the reader knows can lead somewhere.
#include <fstream>
#include <string>

#include "stages/profiles/dataset.hpp"
#include "stages/profiles/load.hpp"
#include "tools/fuzz/fuzz_support.hpp"

namespace {

namespace fs = std::filesystem;

void writeText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

/// The files a dataset.yaml may name: four passes of 4 x 3 points 0.2 m in front of the sensor,
/// and a world cloud (cloud/world.pcd, cloud/trajectory.tum) for cloud passes.
fs::path makeDatasetFolder() {
  const fs::path dir = cellmap::fuzz::scratch() / "dataset";
  std::string points;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      points += std::to_string(0.01 * c) + " 0 " + std::to_string(0.2 + 0.001 * r) + " 7\n";
  for (int p = 0; p < 4; ++p) {
    const fs::path pass = dir / ("pass_" + std::to_string(p));
    writeText(pass / "profiles.pcd",
              "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
              "WIDTH 4\nHEIGHT 3\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 12\nDATA ascii\n" +
                  points);
    writeText(pass / "stamps.csv", "index,time,encoder\n0,0.1,0\n1,0.2,10\n2,0.3,20\n");
    writeText(pass / "poses.tum", "# t x y z qx qy qz qw\n0 0 0 0 0 0 0 1\n1 0.1 0 0 0 0 0 1\n");
  }
  // A world cloud for cloud passes: origins per point and a time on a trajectory.
  writeText(dir / "cloud" / "world.pcd",
            "VERSION 0.7\nFIELDS x y z vp_x vp_y vp_z time\nSIZE 4 4 4 4 4 4 8\n"
            "TYPE F F F F F F F\nCOUNT 1 1 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 0 0 0 0.5 0.1\n"
            "0.01 0 0 0 0 0.5 0.1\n0.02 0 0 0 0 0.6 0.2\n");
  writeText(dir / "cloud" / "trajectory.tum", "0 0 0 0.5 0 0 0 1\n1 0.1 0 0.5 0 0 0 1\n");
  writeText(dir / "part" / "part.stl", "solid part\nendsolid part\n");
  writeText(dir / "part" / "nominal_pose.yaml",
            "T_world_part: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n");
  writeText(dir / "process_path.yaml", "frame: part\nunits: m\nwaypoints: []\n");
  writeText(dir / "ground_truth.yaml",
            "T_world_part: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n");
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = makeDatasetFolder();
  writeText(dir / "dataset.yaml", cellmap::fuzz::bytes(data, size));
  cellmap::fuzz::refusalsAllowed([&] {
    const cellmap::Dataset dataset = cellmap::readDataset(dir);
    (void)cellmap::loadDataset(dataset);
  });
  return 0;
}
