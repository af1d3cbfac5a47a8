// `cellmap import cloud`: world-frame .pcd/.ply clouds broken one thing at a time (empty, NaN,
// infinity, origins missing a field or not finite, a trajectory that does not cover a point's
// time, a time field absent, a file that lies about its size, a cloud in mm read as m), and the
// options (units, --origin without units or not finite, origin options that conflict, --range);
// then a dataset without origins refused by map.octomap. Each refusal names the file or option.
#include <string>
#include <vector>

#include "tests/bad_input/catalogue.hpp"

namespace cellmap::test {
namespace {

/// An ascii PCD of `rows` points with FIELDS `fields` (float32 each).
std::string pcd(const std::string& fields, const std::vector<std::string>& rows,
                std::size_t declared = static_cast<std::size_t>(-1)) {
  std::size_t n = 1;
  for (const char c : fields) n += c == ' ';
  std::string size, type, count;
  for (std::size_t i = 0; i < n; ++i) {
    size += " 4";
    type += " F";
    count += " 1";
  }
  const std::size_t points = declared == static_cast<std::size_t>(-1) ? rows.size() : declared;
  std::string s = "VERSION 0.7\nFIELDS " + fields + "\nSIZE" + size + "\nTYPE" + type + "\nCOUNT" +
                  count + "\nWIDTH " + std::to_string(points) +
                  "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) +
                  "\nDATA ascii\n";
  for (const auto& r : rows) s += r + "\n";
  return s;
}

const std::string kCloud = pcd("x y z", {"0 0 0", "0.5 0.2 0.1"});
const std::string kTimed = pcd("x y z time", {"0 0 0 0.5", "0.5 0.2 0.1 1.5"});
const std::string kTrajectory = "0 0 0 1 0 0 0 1\n2 0 0 1 0 0 0 1\n";

BadInput cloudCase(const std::string& name, std::map<std::string, std::string> files,
                   const std::string& options, std::vector<std::string> expect) {
  return BadInput(name, std::move(files), "import cloud scan.pcd -o ds " + options,
                  std::move(expect));
}

BadInput plainCase(const std::string& name, const std::string& cloud, const std::string& options,
                   std::vector<std::string> expect) {
  return cloudCase(name, {{"scan.pcd", cloud}}, options, std::move(expect));
}

}  // namespace

CELLMAP_BAD_INPUTS(import_cloud) {
  std::vector<BadInput> cases = {
      // The cloud.
      plainCase("empty", pcd("x y z", {}), "", {"scan.pcd", "holds no finite point", "empty"}),
      plainCase("all_nan", pcd("x y z", {"nan 0 0", "0 nan 0"}), "",
                {"scan.pcd", "holds no finite point", "all 2 are NaN"}),
      plainCase("inf", pcd("x y z", {"0 0 0", "inf 0 0"}), "",
                {"scan.pcd", "point 1", "infinite coordinate"}),
      plainCase("no_z", pcd("x y", {"0 0"}), "", {"scan.pcd", "x y z"}),
      plainCase("vp_missing_one", pcd("x y z vp_x vp_y", {"0 0 0 0 0"}), "",
                {"scan.pcd", "vp_x vp_y vp_z but not vp_z", "needs all three"}),
      plainCase("vp_not_finite", pcd("x y z vp_x vp_y vp_z", {"0 0 0 0 0 1", "1 0 0 nan 0 1"}), "",
                {"scan.pcd", "point 1", "non-finite sensor origin"}),
      plainCase("vp_out_of_range", pcd("x y z vp_x vp_y vp_z", {"0 0 0 0 0 50"}), "",
                {"scan.pcd", "outside its range", "50 m from it", "--range"}),
      plainCase("size_lie_pcd", pcd("x y z", {"0 0 0", "1 0 0"}, 5), "", {"scan.pcd"}),
      BadInput("size_lie_ply",
               {{"scan.ply",
                 "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty "
                 "float x\nproperty float y\nproperty float z\nend_header\n" +
                     std::string(24, '\0')}},
               "import cloud scan.ply -o ds", {"scan.ply"}),
      plainCase("mm_read_as_m", pcd("x y z", {"0 0 0", "1500 200 100"}), "",
                {"scan.pcd", "spans 1500 m", "in mm?", "--units"}),
      BadInput("not_a_cloud", {{"scan.xyz", "0 0 0\n"}}, "import cloud scan.xyz -o ds",
               {"scan.xyz", "expected a .pcd or .ply"}),
      BadInput("missing_file", {}, "import cloud scan.pcd -o ds", {"scan.pcd"}),
      // A trajectory.
      cloudCase("trajectory_short",
                {{"scan.pcd", pcd("x y z time", {"0 0 0 0.5", "0 0 0 9"})}, {"t.tum", kTrajectory}},
                "--trajectory t.tum",
                {"scan.pcd", "point 1", "time 9 s", "outside the trajectory", "t.tum"}),
      cloudCase("time_field_absent", {{"scan.pcd", kCloud}, {"t.tum", kTrajectory}},
                "--trajectory t.tum", {"scan.pcd", "no field 'time'", "--time-field"}),
      cloudCase("time_field_named_absent", {{"scan.pcd", kTimed}, {"t.tum", kTrajectory}},
                "--trajectory t.tum --time-field stamp",
                {"scan.pcd", "no field 'stamp'", "--time-field"}),
      cloudCase(
          "time_not_finite",
          {{"scan.pcd", pcd("x y z time", {"0 0 0 0.5", "0 0 0 nan"})}, {"t.tum", kTrajectory}},
          "--trajectory t.tum", {"scan.pcd", "point 1", "time that is not finite"}),
      cloudCase("trajectory_missing", {{"scan.pcd", kTimed}}, "--trajectory t.tum", {"t.tum"}),
      cloudCase("trajectory_bad_line", {{"scan.pcd", kTimed}, {"t.tum", "0 0 0 1 0 0 0\n"}},
                "--trajectory t.tum", {"t.tum", "expected 8 values"}),
      plainCase("time_field_without_trajectory", kTimed, "--time-field time",
                {"--time-field", "only with --trajectory"}),
      // The options.
      plainCase("units_wrong", kCloud, "--units inch", {"--units", "expected m or mm, got 'inch'"}),
      plainCase("origin_nan", kCloud, "--origin 0 0 nan m", {"--origin", "'nan'"}),
      plainCase("origin_inf", kCloud, "--origin 0m 0m infm", {"--origin", "'infm'"}),
      plainCase("origin_bare", kCloud, "--origin 0 0 1.5", {"--origin", "has no unit"}),
      plainCase("origin_bad_unit", kCloud, "--origin 0 0 1.5 furlong",
                {"--origin", "length unit", "'furlong'"}),
      plainCase("origin_and_no_origins", kCloud, "--origin 0 0 1 m --no-origins",
                {"--no-origins", "at most one of --trajectory, --origin and --no-origins"}),
      cloudCase("trajectory_and_origin", {{"scan.pcd", kTimed}, {"t.tum", kTrajectory}},
                "--trajectory t.tum --origin 0 0 1 m", {"--origin", "at most one"}),
      plainCase("origin_out_of_range", kCloud, "--origin 0 0 20 m",
                {"scan.pcd", "2 of 2 points", "outside its range", "--range"}),
      plainCase("range_bare", kCloud, "--range 10 2000", {"--range", "has no unit"}),
      plainCase("range_inverted", kCloud, "--range 2 1 m", {"--range", "MIN < MAX"}),
      plainCase("max_points", kCloud, "--max-points 1", {"scan.pcd", "more than --max-points 1"}),
      cloudCase("output_not_empty", {{"scan.pcd", kCloud}, {"ds/keep.txt", "mine"}}, "",
                {"ds", "not empty", "--force"}),
      BadInput("no_format", {}, "import", {"FORMAT", "give a format: cloud"}),
      BadInput("no_input", {}, "import xz-csv -o ds", {"INPUT", "give the exported files"}),
      BadInput("cloud_no_input", {}, "import cloud -o ds", {"INPUT"}),
      // A dataset without origins: map.octomap refuses to carve free space from invented ones.
      BadInput(
          "octomap_without_origins",
          {{"ds/dataset.yaml",
            "format: cellmap-dataset/1\nsensor:\n  units: m\npasses:\n  - name: scan\n"
            "    cloud: scan.pcd\n    origins: none\n"},
           {"ds/scan.pcd", kCloud},
           {"run.yaml",
            "dataset: ds\nstages:\n  - stage: profiles.load\n  - stage: "
            "map.octomap\n    resolution: 10 mm\n"}},
          "run run.yaml --output {dir}/out",
          {"map.octomap", "pass 'scan'", "no sensor origins", "map.endpoints", "never invented"}, 2,
          {"out", "out/report.failed.json"}),
  };
  return cases;
}

}  // namespace cellmap::test
