// PCD files through every command that reads one: `run` (profiles.load reads each pass's
// profiles.pcd, here of a tiny dataset the case writes), `render SCAN.pcd` and
// `localize SCAN.pcd ...` (readPointFile). All of them read a PCD with cellmap's own reader
// (pipeline/io/pcd.hpp); the loader also refuses points whose rays make no physical sense.
#include <cstdint>
#include <cstring>
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/tiny_dataset_case.hpp"

namespace cellmap::test {
namespace {

std::string floats(std::initializer_list<float> values) {
  std::string out;
  for (const float v : values) out.append(reinterpret_cast<const char*>(&v), sizeof v);
  return out;
}

std::string u32(std::uint32_t v) {
  std::string out(4, '\0');
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>((v >> (8 * i)) & 0xff);
  return out;
}

/// A PCD header of float fields x y z.
std::string header(const std::string& data, std::uint64_t width, std::uint64_t height = 1,
                   const std::string& count = "1 1 1") {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
         "TYPE F F F\nCOUNT " +
         count + "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) +
         "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(width * height) + "\nDATA " + data +
         "\n";
}

/// LZF's simplest block: the bytes as literal runs (a run of n <= 32 bytes is n - 1, then them).
std::string lzfLiterals(const std::string& raw) {
  std::string out;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, raw.size() - i);
    out += static_cast<char>(n - 1);
    out += raw.substr(i, n);
  }
  return out;
}

/// binary_compressed data of 2 x 2 points: x x x x y y y y z z z z.
std::string compressedBlock() {
  return lzfLiterals(floats({0.0f, 0.01f, 0.0f, 0.01f, 0, 0, 0, 0, 0.2f, 0.2f, 0.21f, 0.21f}));
}

/// `cellmap run` of profiles.load on the tiny dataset with this profiles.pcd; `sensor_keys` go
/// into dataset.yaml's sensor, `load_keys` into the stage.
BadInput runWith(const std::string& name, const std::string& pcd, std::vector<std::string> expect,
                 const std::string& sensor_keys = "", const std::string& load_keys = "") {
  return tinyDatasetRun(
      name, {{"ds/pass_0/profiles.pcd", pcd}, {"ds/dataset.yaml", tinyDatasetYaml(sensor_keys)}},
      std::move(expect), load_keys);
}

BadInput renderWith(const std::string& name, const std::string& pcd,
                    std::vector<std::string> expect) {
  return BadInput(name, {{"scan.pcd", pcd}}, "render scan.pcd -o scan.png", std::move(expect));
}

BadInput localizeWith(const std::string& name, const std::string& pcd,
                      std::vector<std::string> expect) {
  return BadInput(name, {{"scan.pcd", pcd}},
                  "localize scan.pcd {src}/datasets/box_on_pallet/part/part.stl --initial "
                  "{src}/datasets/box_on_pallet/part/nominal_pose.yaml -o pose.yaml",
                  std::move(expect));
}

}  // namespace

CELLMAP_BAD_INPUTS(pcd) {
  const std::string compressed = header("binary_compressed", 2, 2);
  const std::string block = compressedBlock();
  const std::string points = floats({0, 0, 0.2f, 0.01f, 0, 0.2f, 0, 0, 0.21f, 0.01f, 0, 0.21f});
  const std::string binary = header("binary", 2, 2);
  const std::string profiles = "ds/pass_0/profiles.pcd";
  const std::string ascii_one = header("ascii", 1);
  return {
      // 0-byte PCD (issue 13, class 2: render and localize crashed).
      renderWith("empty_render", "", {"scan.pcd", "empty file"}),
      localizeWith("empty_localize", "", {"scan.pcd", "empty file"}),
      runWith("empty_run", "", {profiles, "empty file"}),
      // binary_compressed with inconsistent sizes (class 2: SIGSEGV, or garbage drawn).
      renderWith("compressed_uncompressed_size_0_render",
                 compressed + u32(static_cast<std::uint32_t>(block.size())) + u32(0) + block,
                 {"scan.pcd", "decompresses to 0 bytes", "are 48 bytes"}),
      localizeWith("compressed_uncompressed_size_0_localize",
                   compressed + u32(static_cast<std::uint32_t>(block.size())) + u32(0) + block,
                   {"scan.pcd", "decompresses to 0 bytes"}),
      runWith("compressed_uncompressed_size_0_run",
              compressed + u32(static_cast<std::uint32_t>(block.size())) + u32(0) + block,
              {profiles, "decompresses to 0 bytes"}),
      renderWith("compressed_uncompressed_size_12_render",
                 compressed + u32(static_cast<std::uint32_t>(block.size())) + u32(12) + block,
                 {"scan.pcd", "decompresses to 12 bytes", "are 48 bytes"}),
      runWith("compressed_uncompressed_too_large_run",
              compressed + u32(static_cast<std::uint32_t>(block.size())) + u32(4000000000u) + block,
              {profiles, "decompresses to 4000000000 bytes"}),
      runWith("compressed_size_0_run", compressed + u32(0) + u32(48) + block,
              {profiles, "size is 0"}),
      renderWith("compressed_size_past_the_file", compressed + u32(1000) + u32(48) + block,
                 {"scan.pcd", "truncated", "1000"}),
      localizeWith("compressed_size_too_small", compressed + u32(10) + u32(48) + block,
                   {"scan.pcd", "corrupt compressed data"}),
      runWith("compressed_sizes_only", compressed + u32(0).substr(0, 3),
              {profiles, "truncated", "8 bytes"}),
      localizeWith("compressed_data_lies",
                   compressed + u32(static_cast<std::uint32_t>(block.size())) + u32(48) +
                       block.substr(0, 20) + std::string(block.size() - 20, '\x1f'),
                   {"scan.pcd", "corrupt compressed data"}),
      runWith("compressed_data_lies_run",
              compressed + u32(static_cast<std::uint32_t>(block.size())) + u32(48) +
                  std::string(1, '\xe0') + block.substr(1),
              {profiles, "corrupt compressed data"}),
      // Binary data that does not fill, or overfills, what the header declares.
      renderWith("binary_truncated", binary + points.substr(0, 40),
                 {"scan.pcd", "truncated binary data", "need 48"}),
      runWith("binary_truncated_run", binary + points.substr(0, 47), {profiles, "truncated"}),
      localizeWith("binary_trailing_bytes", binary + points + "\n",
                   {"scan.pcd", "1 bytes after the data", "not all zero"}),
      // ascii values that are not numbers (class 7: `a b c` was mapped).
      runWith("ascii_tokens_run", header("ascii", 2, 2) + "a b c\na b c\na b c\na b c\n",
              {profiles + ":12", "'a'", "not a number"}),
      renderWith("ascii_tokens_render", header("ascii", 1) + "1 2 x\n",
                 {"scan.pcd:12", "'x'", "not a number"}),
      localizeWith("ascii_too_few_values", header("ascii", 2) + "1 2 3\n4   5\n",
                   {"scan.pcd:13", "2 values, expected 3"}),
      renderWith("ascii_more_points_than_declared", header("ascii", 1) + "1 2 3\n4 5 6\n",
                 {"scan.pcd:13", "more points than the 1"}),
      runWith("ascii_fewer_points_than_declared",
              header("ascii", 2, 2) + "0 0 0.2" + std::string(20, '\n'),
              {profiles, "ends after 1 of the 4 points"}),
      // COUNT 2 for x (class 7: was drawn).
      renderWith("count_2_for_x_render", header("ascii", 1, 1, "2 1 1") + "1 2 3 4\n",
                 {"scan.pcd:6", "'x' has COUNT 2"}),
      runWith("count_2_for_x_run",
              header("ascii", 2, 2, "2 1 1") + "0 0 0 0.2\n0 0 0 0.2\n0 0 0 0.2\n0 0 0 0.2\n",
              {profiles + ":6", "'x' has COUNT 2"}),
      // Sizes from the header alone, refused before anything is allocated for them.
      renderWith("huge_width_times_height", header("binary", 4294967295u, 4294967295u),
                 {"scan.pcd", "more than 2^64"}),
      runWith("huge_width_times_height_run", header("binary", 2, 2000000000u),
              {profiles, "need 48000000000"}),
      localizeWith("huge_count", header("ascii", 1, 1, "4294967295 1 1") + "1 2 3\n",
                   {"scan.pcd:6", "more than 4 GiB"}),
      // Header fields, one wrong at a time.
      renderWith("type_f_size_2",
                 "FIELDS x y z\nSIZE 2 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
                 {"scan.pcd:3", "TYPE 'F' with SIZE 2"}),
      localizeWith("no_data_line", ascii_one.substr(0, ascii_one.find("VIEWPOINT")),
                   {"scan.pcd", "without a DATA line"}),
      runWith("unknown_keyword", "FROB 1\n" + tinyDatasetPcd(),
              {profiles + ":1", "'FROB' is not a PCD header line"}),
      runWith("points_not_width_times_height",
              tinyDatasetPcd().replace(tinyDatasetPcd().find("POINTS 4"), 8, "POINTS 3"),
              {profiles, "3 is not WIDTH x HEIGHT"}),
      renderWith("no_xyz_fields",
                 "FIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
                 {"scan.pcd", "no fields x y z"}),
      renderWith("data_encoding_unknown", header("binary_lz4", 1) + points.substr(0, 12),
                 {"scan.pcd:11", "'binary_lz4'"}),
      localizeWith("keyword_twice", "WIDTH 1\n" + header("ascii", 1) + "1 2 3\n",
                   {"scan.pcd:8", "WIDTH", "twice"}),
      runWith("width_is_not_points_per_profile",
              header("ascii", 4, 1) + "0 0 .2\n0 0 .2\n0 0 .2\n0 0 .2\n",
              {profiles, "width is 4", "points_per_profile is 2"}),
      runWith("stamps_are_not_its_height", header("ascii", 2, 1) + "0 0 .2\n0 0 .2\n",
              {"stamps.csv", "2 profile rows", "1 profiles"}),
      // NaN is no return; an infinite coordinate is refused.
      renderWith("inf_coordinate", header("ascii", 2) + "1 2 3\n1 inf 3\n",
                 {"scan.pcd", "point 1", "infinite"}),
      runWith("inf_coordinate_run", header("ascii", 2, 2) + "0 0 .2\n0 0 .2\n0 0 -inf\n0 0 .2\n",
              {profiles, "profile 1, column 0", "infinite"}),
      localizeWith("only_nan", header("ascii", 2) + "nan nan nan\nnan 0 0\n",
                   {"scan.pcd", "no finite point"}),
      // Rays that make no physical sense (class 8): behind the sensor, or out of its range.
      runWith("points_behind_the_sensor",
              header("ascii", 2, 2) + "0 0 0.2\n0 0 -0.01\n0 0 -0.02\n0 0 0.2\n",
              {profiles, "pass 'pass_0'", "2 of 4 points", "2 lie behind", "profile 0, column 1",
               "implausible_rays"}),
      runWith("points_beyond_the_range",
              header("ascii", 2, 2) + "0 0 0.2\n0 0 0.2\n0 0 0.2\n0 0 12\n",
              {profiles, "1 lie outside its range [0.01 m, 10 m]", "profile 1, column 1",
               "default range"}),
      runWith("points_nearer_than_sensor_range",
              header("ascii", 2, 2) + "0 0 0.2\n0 0 0.2\n0 0 0.2\n0 0 0.2\n",
              {profiles, "4 lie outside its range [0.3 m, 1 m]", "sensor.range"},
              "  range: [300 mm, 1 m]\n"),
      runWith("points_outside_load_range", tinyDatasetPcd(),
              {profiles, "outside its range [0.5 m, 2 m]", "profiles.load range"}, "",
              "    range: [0.5 m, 2 m]\n"),
      runWith("sensor_range_without_unit", tinyDatasetPcd(),
              {"dataset.yaml", "sensor.range", "has no unit"}, "  range: [50, 450]\n"),
      runWith("sensor_range_reversed", tinyDatasetPcd(),
              {"dataset.yaml", "sensor.range", "min < max"}, "  range: [1 m, 50 mm]\n"),
      runWith("sensor_range_one_value", tinyDatasetPcd(),
              {"dataset.yaml", "sensor.range", "[min, max]"}, "  range: 50 mm\n"),
      runWith("load_range_one_value", tinyDatasetPcd(), {"run.yaml", "range", "[min, max]"}, "",
              "    range: [50 mm]\n"),
      runWith("load_implausible_rays_unknown", tinyDatasetPcd(), {"run.yaml", "implausible_rays"},
              "", "    implausible_rays: ignore\n"),
  };
}

}  // namespace cellmap::test
