#pragma once
/// A tiny valid dataset for catalogue cases that run `cellmap run` on profiles.load: ds/ with one
/// pass of 2 profiles of 2 points 0.2 m in front of the sensor (ascii PCD), its stamps and
/// poses, and run.yaml. A case changes one file and expects the run to stop on it.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "tests/bad_input/catalogue.hpp"

namespace cellmap::test {

/// ds/dataset.yaml; `sensor_keys` are added to its sensor map (two-space indented lines).
inline std::string tinyDatasetYaml(const std::string& sensor_keys = "") {
  return "format: cellmap-dataset/1\nname: tiny\nsensor:\n  points_per_profile: 2\n  units: m\n" +
         sensor_keys +
         "calibration:\n  poses: sensor\npasses:\n  - name: pass_0\n"
         "    profiles: pass_0/profiles.pcd\n    stamps: pass_0/stamps.csv\n"
         "    poses: pass_0/poses.tum\n";
}

/// The 2 x 2 points as an ascii PCD.
inline std::string tinyDatasetPcd() {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
         "TYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\n"
         "DATA ascii\n0 0 0.2\n0.01 0 0.2\n0 0 0.21\n0.01 0 0.21\n";
}

/// `cellmap run run.yaml --output {dir}/out` on the tiny dataset with some files replaced (or
/// added, or, with the value "<absent>", left out). `load_keys` are keys of profiles.load.
inline BadInput tinyDatasetRun(std::string name, const std::map<std::string, std::string>& changes,
                               std::vector<std::string> expect, const std::string& load_keys = "") {
  std::map<std::string, std::string> files = {
      {"ds/dataset.yaml", tinyDatasetYaml()},
      {"ds/pass_0/profiles.pcd", tinyDatasetPcd()},
      {"ds/pass_0/stamps.csv", "index,time,encoder\n0,0.1,0\n1,0.2,0\n"},
      {"ds/pass_0/poses.tum", "# t x y z qx qy qz qw\n0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n"},
      {"run.yaml", "dataset: ds\nstages:\n  - stage: profiles.load\n" + load_keys}};
  for (const auto& [file, bytes] : changes) {
    if (bytes == "<absent>")
      files.erase(file);
    else
      files[file] = bytes;
  }
  return BadInput(std::move(name), std::move(files), "run run.yaml --output {dir}/out",
                  std::move(expect), 2, {"out", "out/report.failed.json"});
}

}  // namespace cellmap::test
