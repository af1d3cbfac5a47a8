// `cellmap import`: every vendor format, pose file and calibration file, and the options, broken
// one at a time in small files the case writes. Sizes from the input that would wrap or grow past
// the point budget (--max-points), image headers checked before OpenCV decodes, NaN and infinity
// refused naming the option, options a format does not use refused, rays behind the sensor or
// outside its range refused; every refusal names the file (and line or key) or the option.
#include <cstdint>
#include <string>
#include <vector>

#include "tests/bad_input/catalogue.hpp"

namespace cellmap::test {
namespace {

// --- Inputs that import cleanly; each case breaks one thing ------------------------------------

const std::string kXz = "profile,point,x,z\n0,0,0,100\n0,1,1,100\n1,0,0,101\n1,1,1,101\n";
const std::string kXzTimed =
    "profile,point,x,z,time\n0,0,0,100,0.1\n0,1,1,100,0.1\n1,0,0,101,0.2\n1,1,1,101,0.2\n";

/// A case importing `files` with `args` (the input and -o ds are the caller's).
BadInput importCase(const std::string& name, std::map<std::string, std::string> files,
                    const std::string& args, std::vector<std::string> expect) {
  return BadInput(name, std::move(files), "import " + args, std::move(expect));
}

BadInput xzCase(const std::string& name, const std::string& csv, const std::string& options,
                std::vector<std::string> expect) {
  return importCase(name, {{"scan.csv", csv}}, "xz-csv scan.csv -o ds " + options,
                    std::move(expect));
}

/// An xz-csv import with a robot pose log `robot.log` (sensor poses) of the given layout.
BadInput poseLogCase(const std::string& name, const std::string& format, const std::string& log,
                     std::vector<std::string> expect) {
  return importCase(
      name, {{"scan.csv", kXzTimed}, {"robot.log", log}},
      "xz-csv scan.csv -o ds --poses robot.log --pose-frame sensor --pose-format " + format,
      std::move(expect));
}

std::string be32(std::uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
          static_cast<char>(v)};
}

/// A PNG signature and IHDR chunk (no image data: the header check comes first).
std::string pngHeader(std::uint32_t width, std::uint32_t height, int depth, int colour) {
  return std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + "IHDR" + be32(width) + be32(height) +
         static_cast<char>(depth) + static_cast<char>(colour) + std::string(3, '\0') + be32(0);
}

/// A little-endian TIFF header with one IFD: width, height, bits per sample.
std::string tiffHeader(std::uint32_t width, std::uint32_t height, std::uint16_t bits) {
  const auto le16 = [](std::uint16_t v) {
    return std::string{static_cast<char>(v & 0xFF), static_cast<char>(v >> 8)};
  };
  const auto le32 = [&](std::uint32_t v) {
    return le16(static_cast<std::uint16_t>(v & 0xFFFF)) + le16(static_cast<std::uint16_t>(v >> 16));
  };
  std::string t = std::string("II*\0", 4) + le32(8) + le16(3);
  t += le16(256) + le16(4) + le32(1) + le32(width);
  t += le16(257) + le16(4) + le32(1) + le32(height);
  t += le16(258) + le16(3) + le32(1) + le16(bits) + le16(0);
  return t + le32(0);
}

/// A binary 16-bit PGM of 2 x 2 pixels (heights 1000-1003 counts).
std::string pgm16() {
  return std::string("P5\n2 2\n65535\n") + std::string("\x03\xE8\x03\xE9\x03\xEA\x03\xEB", 8);
}

/// An 8 x 4 grey PGM with a bright stripe down columns 3 and 4: a laser-line camera frame.
std::string stripeFrame() {
  std::string px;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 8; ++c) px += (c == 3 || c == 4) ? '\xFF' : '\x10';
  return "P5\n8 4\n255\n" + px;
}

BadInput rangeImageCase(const std::string& name, const std::string& file, const std::string& bytes,
                        const std::string& options, std::vector<std::string> expect,
                        std::map<std::string, std::string> more = {}) {
  more[file] = bytes;
  // The required numbers, unless the case gives its own.
  std::string base = "--row-pitch 1";
  if (options.find("--x-pitch") == std::string::npos) base += " --x-pitch 0.1";
  if (options.find("--z-scale") == std::string::npos) base += " --z-scale 0.01";
  return importCase(name, std::move(more), "range-image " + file + " -o ds " + base + " " + options,
                    std::move(expect));
}

std::string base64(const std::string& bytes) {
  static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const auto b = [&](std::size_t k) {
      return k < bytes.size() ? static_cast<unsigned>(static_cast<unsigned char>(bytes[k])) : 0u;
    };
    const unsigned n = b(i) << 16 | b(i + 1) << 8 | b(i + 2);
    out += a[n >> 18 & 63];
    out += a[n >> 12 & 63];
    out += i + 1 < bytes.size() ? a[n >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? a[n & 63] : '=';
  }
  return out;
}

/// A SICK height map of `width` x `height` (as text: they may be absurd) over `pixels`.
std::string sickJson(const std::string& width, const std::string& height, const std::string& elems,
                     const std::string& data, const std::string& pixel_size_x = "0.1",
                     const std::string& extra = "") {
  return R"([{"class": "Image", "data": {"PixelSize": {"x": )" + pixel_size_x +
         R"(, "y": 0.2, "z": 0.01}, "Origin": {"x": 0, "y": 0, "z": 0},
  "HandleZeroPixels": "MissingData", "Data": {"ImageType": "uint16", "Width": )" +
         width + R"(, "Height": )" + height + R"(, "Pixels": {"numOfElems": )" + elems +
         R"(, "elemSz": 2, "endian": "big", "data": ")" + data + R"("}}}})" + extra + "]";
}

const std::string kSickPixels = base64(std::string("\x03\xE8\x03\xE9\x03\xEA\x03\xEB", 8));

BadInput sickCase(const std::string& name, const std::string& json, const std::string& options,
                  std::vector<std::string> expect) {
  return importCase(name, {{"map.json", json}}, "sick-json map.json -o ds " + options,
                    std::move(expect));
}

const std::string kGocatorHead = "Profile\nFrame Count,Column Count,X Offset,Y Offset,Z Offset\n";
const std::string kGocatorData = "Frame,Source,Time,Encoder,Z Encoder,Inputs,Exposure,Y,Axis,0,1\n";

/// A Gocator Profile section: the attribute values, then the data rows.
std::string gocator(const std::string& attributes, const std::string& rows) {
  return kGocatorHead + attributes + "\n" + kGocatorData + rows + "End\n";
}

/// One frame of two values that imports cleanly.
const std::string kGocatorFrame = "0,0,0,0,0,0,0,0,Z,10,11\n";

BadInput gocatorCase(const std::string& name, const std::string& csv, const std::string& options,
                     std::vector<std::string> expect) {
  return importCase(name, {{"gocator.csv", csv}}, "gocator-csv gocator.csv -o ds " + options,
                    std::move(expect));
}

const std::string kProfile = "%YAML:1.0\n---\nscan_line: [ 1., 0., 150., 2., 0., 151. ]\n";
const std::string kRobPoses = R"({"RobPoses": [[100, 0, 500, 180, 0, 0]]})";
const std::string kCalibration =
    R"({"Solution": {"HTM": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}})";

/// robot-profiles given the profile file (not the folder): the pose list and calibration beside it
/// are found by default.
BadInput profilesCase(const std::string& name, std::map<std::string, std::string> replace,
                      const std::string& options, std::vector<std::string> expect) {
  std::map<std::string, std::string> files = {{"scans/p1.yml", kProfile},
                                              {"scans/RobPoses.rob", kRobPoses},
                                              {"scans/calibration.sec", kCalibration}};
  for (auto& [path, bytes] : replace) files[path] = bytes;
  return importCase(name, std::move(files), "robot-profiles scans/p1.yml -o ds " + options,
                    std::move(expect));
}

const std::string kCamera =
    "mat:\n- [800, 0, 4]\n- [0, 800, 2]\n- [0, 0, 1]\ncoef:\n- [0, 0, 0, 0]\n";
const std::string kPlane = "laser_plane: {normal: [0, 0.7071, 0.7071], d: 0.2}\n";
const std::string kTuple = "((0.1, 0.2, 0.3), (0, 0, 0, 1))\n";
const std::string kHandEye = "T_flange_sensor: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n";

BadInput laserCase(const std::string& name, std::map<std::string, std::string> replace,
                   const std::string& options, std::vector<std::string> expect) {
  std::map<std::string, std::string> files = {{"frame0001.pgm", stripeFrame()},
                                              {"pose0001.txt", kTuple},
                                              {"camera.yaml", kCamera},
                                              {"plane.yaml", kPlane},
                                              {"he.yaml", kHandEye}};
  for (auto& [path, bytes] : replace) files[path] = bytes;
  return importCase(name, std::move(files),
                    "laser-images frame0001.pgm -o ds --hand-eye he.yaml " + options,
                    std::move(expect));
}

const std::string kLaserOptions = "--camera camera.yaml --laser-plane plane.yaml";

std::string nested(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

}  // namespace

CELLMAP_BAD_INPUTS(import_xz) {
  return {
      // Class 4: a point index sizes the profile.
      xzCase("point_index_int64_max", "profile,point,x,z\n0,0,0,100\n0,9223372036854775807,1,100\n",
             "--row-pitch 1", {"scan.csv:3", "point", "--max-points"}),
      xzCase("point_index_negative", "profile,point,x,z\n0,-1,0,100\n", "--row-pitch 1",
             {"scan.csv:2", "point number >= 0"}),
      xzCase("point_index_beyond_int64", "profile,point,x,z\n0,99999999999999999999,0,100\n",
             "--row-pitch 1", {"scan.csv:2", "point"}),
      xzCase("points_over_budget", kXz, "--row-pitch 1 --max-points 3",
             {"scan.csv", "--max-points 3", "4 points"}),
      xzCase("max_points_zero", kXz, "--row-pitch 1 --max-points 0", {"--max-points", "> 0"}),
      // Class 7: numbers of the options.
      xzCase("mm_per_tick_nan", kXz, "--mm-per-tick nan", {"--mm-per-tick", "finite", "got nan"}),
      xzCase("mm_per_tick_inf", kXz, "--mm-per-tick inf", {"--mm-per-tick", "finite", "got inf"}),
      xzCase("mm_per_tick_zero", kXz, "--mm-per-tick 0",
             {"--mm-per-tick", "other than 0", "got 0"}),
      xzCase("row_pitch_nan", kXz, "--row-pitch nan", {"--row-pitch", "finite"}),
      xzCase("row_pitch_zero", kXz, "--row-pitch 0", {"--row-pitch", "other than 0", "got 0"}),
      xzCase("rate_negative", kXz, "--row-pitch 1 --rate -5", {"--rate", "> 0"}),
      xzCase("rate_nan", kXz, "--row-pitch 1 --rate nan", {"--rate"}),
      xzCase("start_time_inf", kXz, "--row-pitch 1 --start-time inf", {"--start-time", "finite"}),
      xzCase("time_offset_nan", kXz, "--row-pitch 1 --time-offset nan",
             {"--time-offset", "finite"}),
      xzCase("axis_huge", kXz, "--row-pitch 1 --axis 1e308 1e308 0", {"--axis", "finite"}),
      xzCase("row_pitch_kilometres", kXz, "--row-pitch 1e12", {"--row-pitch", "10 km"}),
      xzCase("encoder_int64_extremes",
             "profile,point,x,z,encoder\n0,0,0,100,-9223372036854775808\n1,0,0,100,"
             "9223372036854775807\n",
             "--mm-per-tick 1", {"--mm-per-tick", "10 km"}),
      xzCase("axis_zero", kXz, "--row-pitch 1 --axis 0 0 0", {"--axis"}),
      xzCase("axis_nan", kXz, "--row-pitch 1 --axis nan 0 1", {"--axis", "finite"}),
      xzCase("start_pose_nan", kXz, "--row-pitch 1 --start-pose nan 0 0 0 0 0 1", {"--start-pose"}),
      xzCase("standoff_inf", kXz, "--row-pitch 1 --standoff inf", {"--standoff", "finite"}),
      xzCase("valid_z_nan", kXz, "--row-pitch 1 --valid-z nan 500", {"--valid-z"}),
      xzCase("range_reversed", kXz, "--row-pitch 1 --range 500 10", {"--range", "MIN < MAX"}),
      xzCase("range_nan", kXz, "--row-pitch 1 --range nan 500", {"--range"}),
      xzCase("range_negative", kXz, "--row-pitch 1 --range -5 500", {"--range"}),
      // Class 7: options xz-csv does not use.
      xzCase("x_pitch_not_used", kXz, "--row-pitch 1 --x-pitch 0.1",
             {"--x-pitch", "does not apply to xz-csv"}),
      xzCase("values_not_used", kXz, "--row-pitch 1 --values counts",
             {"--values", "does not apply to xz-csv"}),
      xzCase("camera_not_used", kXz, "--row-pitch 1 --camera camera.yaml",
             {"--camera", "does not apply to xz-csv"}),
      xzCase("threshold_not_used", kXz, "--row-pitch 1 --threshold 100",
             {"--threshold", "does not apply to xz-csv"}),
      // Class 8: rays behind the sensor or outside its range.
      xzCase("points_behind_sensor", "profile,point,x,z\n0,0,0,-50\n0,1,1,-50\n", "--row-pitch 1",
             {"scan.csv", "behind", "profile 0, point 0", "--standoff"}),
      xzCase("points_too_near", "profile,point,x,z\n0,0,0,2\n0,1,1,2\n", "--row-pitch 1",
             {"scan.csv", "2 of 2 points", "outside its range", "--range"}),
      xzCase("points_beyond_given_range", kXz, "--row-pitch 1 --range 10 50",
             {"scan.csv", "outside its range [10.0, 50.0] mm", "--range"}),
      xzCase("metres_read_as_mm_too_far", kXz, "--row-pitch 1 --units m",
             {"scan.csv", "outside its range"}),
      // The file itself.
      xzCase("no_z_column", "profile,point,x\n0,0,0\n", "--row-pitch 1", {"scan.csv:1", "'z'"}),
      xzCase("x_is_text", "profile,point,x,z\n0,0,abc,100\n", "--row-pitch 1",
             {"scan.csv:2", "x", "'abc'"}),
      xzCase("x_is_inf", "profile,point,x,z\n0,0,inf,100\n", "--row-pitch 1", {"scan.csv:2", "x"}),
      xzCase("time_is_nan", "profile,point,x,z,time\n0,0,0,100,nan\n", "--row-pitch 1",
             {"scan.csv:2", "time"}),
      xzCase("profile_split", "profile,point,x,z\n0,0,0,100\n1,0,0,100\n0,1,0,100\n",
             "--row-pitch 1", {"scan.csv:4", "appears again"}),
      xzCase("point_twice", "profile,point,x,z\n0,0,0,100\n0,0,0,100\n", "--row-pitch 1",
             {"scan.csv:3", "appears twice"}),
      xzCase("control_character", std::string("profile,point,x,z\n0,0,0,1") + '\0' + "00\n",
             "--row-pitch 1", {"scan.csv:2", "control character"}),
      xzCase("empty_file", "", "--row-pitch 1", {"scan.csv", "no data"}),
      xzCase("value_beyond_float", "profile,point,x,z\n0,0,0,1e300\n", "--row-pitch 1",
             {"scan.csv:2", "float"}),
  };
}

CELLMAP_BAD_INPUTS(import_poses) {
  return {
      poseLogCase("tum_nan", "tum", "0 nan 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n",
                  {"robot.log:1", "finite"}),
      poseLogCase("tum_zero_quaternion", "tum", "0 0 0 0 0 0 0 0\n1 0 0 0 0 0 0 1\n",
                  {"robot.log:1", "quaternion"}),
      poseLogCase("tum_non_unit_quaternion", "tum", "0 0 0 0 0 0 0 2\n1 0 0 0 0 0 0 1\n",
                  {"robot.log:1", "unit quaternion"}),
      poseLogCase("tum_seven_values", "tum", "0 0 0 0 0 0 1\n", {"robot.log:1", "expected 8"}),
      poseLogCase("tum_stamps_back", "tum", "1 0 0 0 0 0 0 1\n0 0 0 0 0 0 0 1\n",
                  {"robot.log:2", "increase strictly"}),
      poseLogCase("abb_non_unit_quaternion", "abb", "0 0 0 0 0.5 0 0 0\n1 0 0 0 1 0 0 0\n",
                  {"robot.log:1", "unit quaternion"}),
      poseLogCase("kuka_eight_values", "kuka", "0 0 0 0 0 0 0 0\n", {"robot.log:1", "expected 7"}),
      poseLogCase("kuka_inf_angle", "kuka", "0 0 0 0 inf 0 0\n1 0 0 0 0 0 0\n",
                  {"robot.log:1", "finite"}),
      poseLogCase("xyzwpr_text", "xyzwpr", "0 0 0 0 0 0 0\n1 0 0 0 W 0 0\n",
                  {"robot.log:2", "'W'"}),
      poseLogCase("log_control_character", "tum", std::string("0 0 0 0 0 0 0 1\n\x01\n", 18),
                  {"robot.log:2", "control character"}),
      poseLogCase("tum_position_far", "tum", "0 1e300 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n",
                  {"robot.log:1", "10 km"}),
      poseLogCase("kuka_position_far", "kuka", "0 1e12 0 0 0 0 0\n1 0 0 0 0 0 0\n",
                  {"robot.log:1", "10 km"}),
      poseLogCase("log_only_header", "tum", "t x y z qx qy qz qw\n", {"robot.log", "no poses"}),
  };
}

CELLMAP_BAD_INPUTS(import_range_image) {
  return {
      // Image headers, checked before OpenCV allocates from them.
      rangeImageCase("png_sides_beyond_limit", "range.png", pngHeader(100000, 100000, 16, 0), "",
                     {"range.png", "100000x100000"}),
      rangeImageCase("png_over_point_budget", "range.png", pngHeader(60000, 60000, 16, 0), "",
                     {"range.png", "3600000000 pixels", "--max-points"}),
      rangeImageCase("png_over_given_budget", "range.png", pngHeader(100, 100, 16, 0),
                     "--max-points 1000", {"range.png", "--max-points 1000"}),
      rangeImageCase("png_8_bit", "range.png", pngHeader(4, 4, 8, 0), "",
                     {"range.png", "16-bit", "1 channel(s) of 8-bit"}),
      rangeImageCase("png_rgb", "range.png", pngHeader(4, 4, 16, 2), "",
                     {"range.png", "3 channel(s)"}),
      rangeImageCase("png_bad_colour_type", "range.png", pngHeader(4, 4, 16, 5), "",
                     {"range.png", "colour type 5"}),
      rangeImageCase("png_zero_width", "range.png", pngHeader(0, 4, 16, 0), "",
                     {"range.png", "0x4"}),
      rangeImageCase("png_cut_short", "range.png", std::string("\x89PNG\r\n\x1a\n", 8), "",
                     {"range.png", "cut short"}),
      rangeImageCase("png_no_image_data", "range.png", pngHeader(4, 4, 16, 0), "",
                     {"range.png", "decode"}),
      rangeImageCase("tiff_sides_beyond_limit", "range.tif", tiffHeader(70000, 10, 16), "",
                     {"range.tif", "70000x10"}),
      rangeImageCase("tiff_no_height", "range.tif", tiffHeader(10, 0, 16), "",
                     {"range.tif", "10x0"}),
      rangeImageCase("tiff_ifd_beyond_file", "range.tif", std::string("II*\0\xff\xff\x00\x00", 8),
                     "", {"range.tif", "cut short"}),
      rangeImageCase("bigtiff", "range.tif", std::string("II+\0\x08\0\0\0", 8), "",
                     {"range.tif", "BigTIFF"}),
      rangeImageCase("pgm_sides_beyond_limit", "range.pgm", "P5\n100000 100000\n65535\n", "",
                     {"range.pgm", "100000x100000"}),
      rangeImageCase("pgm_max_value_zero", "range.pgm", "P5\n2 2\n0\n", "",
                     {"range.pgm", "maximum value"}),
      rangeImageCase("jpeg", "range.jpg", "\xFF\xD8\xFF\xE0 JFIF", "",
                     {"range.jpg", "not a PNG, TIFF or PGM"}),
      rangeImageCase("empty_file", "range.png", "", "", {"range.png", "not a PNG"}),
      // The options.
      rangeImageCase("x_pitch_nan", "range.pgm", pgm16(), "--x-pitch nan", {"--x-pitch"}),
      rangeImageCase("z_scale_inf", "range.pgm", pgm16(), "--z-scale inf", {"--z-scale"}),
      rangeImageCase("z_offset_nan", "range.pgm", pgm16(), "--z-offset nan",
                     {"--z-offset", "finite"}),
      rangeImageCase("value_offset_inf", "range.pgm", pgm16(), "--value-offset inf",
                     {"--value-offset", "finite"}),
      rangeImageCase("invalid_beyond_16_bit", "range.pgm", pgm16(), "--invalid 70000",
                     {"--invalid", "0 to 65535"}),
      rangeImageCase("units_not_used", "range.pgm", pgm16(), "--units m",
                     {"--units", "does not apply to range-image"}),
      rangeImageCase("source_not_used", "range.pgm", pgm16(), "--source 1",
                     {"--source", "does not apply to range-image"}),
      rangeImageCase("two_intensities_for_one", "range.pgm", pgm16(),
                     "--intensity a.pgm --intensity b.pgm", {"--intensity"},
                     {{"a.pgm", pgm16()}, {"b.pgm", pgm16()}}),
      rangeImageCase("intensity_huge", "range.pgm", pgm16(), "--intensity i.png",
                     {"i.png", "100000x3"}, {{"i.png", pngHeader(100000, 3, 8, 0)}}),
      rangeImageCase("encoder_text", "range.pgm", pgm16(), "--encoder enc.txt --mm-per-tick 1",
                     {"enc.txt:1", "integer"}, {{"enc.txt", "abc\n2\n"}}),
      rangeImageCase("encoder_count", "range.pgm", pgm16(), "--encoder enc.txt --mm-per-tick 1",
                     {"enc.txt", "1 encoder counts", "2 rows"}, {{"enc.txt", "5\n"}}),
      rangeImageCase("standoff_below_points", "range.pgm", pgm16(), "--standoff 5",
                     {"--standoff", "above every point"}),
  };
}

CELLMAP_BAD_INPUTS(import_sick_json) {
  return {
      // Class 4: Width x Height = 2^64 wraps to 0.
      sickCase("width_height_2_pow_32", sickJson("4294967296", "4294967296", "0", ""), "",
               {"map.json", "Width", "--max-points"}),
      sickCase("width_height_over_budget", sickJson("100000", "100000", "0", ""), "",
               {"map.json", "10000000000 points", "--max-points"}),
      sickCase("width_negative", sickJson("-2", "2", "4", kSickPixels), "",
               {"map.json", "Width", "positive"}),
      sickCase("width_text", sickJson("\"2\"", "2", "4", kSickPixels), "",
               {"map.json", "Width", "integer"}),
      sickCase("elements_mismatch", sickJson("2", "2", "5", kSickPixels), "",
               {"map.json", "numOfElems", "Width * Height = 4"}),
      sickCase("data_short", sickJson("2", "3", "6", kSickPixels), "",
               {"map.json", "decodes to 8 bytes, expected 12"}),
      sickCase("base64_broken", sickJson("2", "2", "4", "A*AA"), "", {"map.json", "base64"}),
      sickCase("pixel_size_text", sickJson("2", "2", "4", kSickPixels, "\"x\""), "",
               {"map.json", "PixelSize.x", "finite number"}),
      sickCase("encoder_count",
               sickJson("2", "2", "4", kSickPixels, "0.1",
                        R"(, {"class": "SensorData", "data": {"MetaData": {"data": {"Content":
                          [{"Key": "EncoderValue", "Value": [1, 2, 3]}]}}}})"),
               "--mm-per-tick 1", {"map.json", "one encoder value per row (2)"}),
      sickCase("not_json", "[{\"class\": ", "", {"map.json:1", "not valid JSON"}),
      sickCase("nested_deep", nested(200), "", {"map.json", "nests deeper than 64"}),
      sickCase("empty_list", "[]", "", {"map.json", "expected a list"}),
      sickCase("x_pitch_not_used", sickJson("2", "2", "4", kSickPixels), "--x-pitch 1",
               {"--x-pitch", "does not apply to sick-json"}),
      sickCase("mm_per_tick_nan", sickJson("2", "2", "4", kSickPixels), "--mm-per-tick nan",
               {"--mm-per-tick", "finite"}),
  };
}

CELLMAP_BAD_INPUTS(import_gocator) {
  return {
      gocatorCase("no_profile_section", "Info\nXResolution\n0.1\nEnd\n", "",
                  {"gocator.csv", "'Profile' or 'RawProfile'"}),
      gocatorCase("column_count_mismatch", gocator("1,3,0,0,0", kGocatorFrame), "--row-pitch 1",
                  {"gocator.csv", "Column Count is 3"}),
      gocatorCase("frame_count_mismatch", gocator("5,2,0,0,0", kGocatorFrame), "--row-pitch 1",
                  {"gocator.csv", "Frame Count is 5"}),
      gocatorCase("value_text", gocator("1,2,0,0,0", "0,0,0,0,0,0,0,0,Z,10,abc\n"), "--row-pitch 1",
                  {"gocator.csv:5", "a finite number", "'abc'"}),
      gocatorCase("frames_decrease",
                  gocator("2,2,0,0,0", "1,0,0,0,0,0,0,0,Z,10,11\n" + kGocatorFrame),
                  "--row-pitch 1", {"gocator.csv:6", "frames must increase"}),
      gocatorCase("no_end", kGocatorHead + "1,2,0,0,0\n", "--row-pitch 1",
                  {"gocator.csv", "has no 'End'"}),
      gocatorCase("counts_without_info", gocator("1,2,0,0,0", kGocatorFrame),
                  "--row-pitch 1 --values counts", {"gocator.csv", "'Info' section"}),
      gocatorCase("units_not_used", gocator("1,2,0,0,0", kGocatorFrame), "--row-pitch 1 --units m",
                  {"--units", "does not apply to gocator-csv"}),
      gocatorCase("over_budget", gocator("1,2,0,0,0", kGocatorFrame),
                  "--row-pitch 1 --max-points 1", {"gocator.csv", "--max-points 1"}),
  };
}

CELLMAP_BAD_INPUTS(import_robot_profiles) {
  return {
      // The emitter: found in no RobCalibrator file, so --standoff is required (and the pose list
      // and calibration beside the given p1.yml were found, or the complaint would be --poses).
      profilesCase("no_standoff", {}, "", {"--standoff", "emitter"}),
      profilesCase("standoff_nan", {}, "--standoff nan", {"--standoff", "finite"}),
      profilesCase("behind_the_sensor", {{"scans/p1.yml", "scan_line: [ 1., 0., -30. ]\n"}},
                   "--standoff 0", {"p1.yml", "behind", "profile 0, point 0"}),
      profilesCase("emitter_on_the_profile", {{"scans/p1.yml", "scan_line: [ 1., 0., 3. ]\n"}},
                   "--standoff 0", {"p1.yml", "outside its range", "--standoff"}),
      // Options robot-profiles does not use.
      profilesCase("pose_format_not_used", {}, "--standoff 200 --pose-format tum",
                   {"--pose-format", "does not apply to robot-profiles"}),
      profilesCase("pose_frame_not_used", {}, "--standoff 200 --pose-frame sensor",
                   {"--pose-frame", "does not apply to robot-profiles"}),
      profilesCase("mm_per_tick_not_used", {}, "--standoff 200 --mm-per-tick 1",
                   {"--mm-per-tick", "does not apply to robot-profiles"}),
      profilesCase("x_pitch_not_used", {}, "--standoff 200 --x-pitch 1",
                   {"--x-pitch", "does not apply to robot-profiles"}),
      // The profile file, read by cellmap itself.
      profilesCase("point_infinite",
                   {{"scans/p1.yml", "%YAML:1.0\n---\nscan_line: [ 1., 0., .Inf ]\n"}},
                   "--standoff 200", {"p1.yml:3", "infinite"}),
      profilesCase("point_text", {{"scans/p1.yml", "scan_line: [ 1., 0.,\n abc ]\n"}},
                   "--standoff 200", {"p1.yml:2", "scan_line", "element 2", "'abc'"}),
      profilesCase("point_huge", {{"scans/p1.yml", "scan_line: [ 1., 0., 1e300 ]\n"}},
                   "--standoff 200", {"p1.yml:1", "infinite"}),
      profilesCase("control_character",
                   {{"scans/p1.yml", std::string("scan_line: [ 1., 0.,\x07 3. ]\n")}},
                   "--standoff 200", {"p1.yml:1", "control character"}),
      profilesCase("other_key", {{"scans/p1.yml", kProfile + "width: 3\n"}}, "--standoff 200",
                   {"p1.yml:4", "scan_line", "'width: 3'"}),
      profilesCase("key_twice", {{"scans/p1.yml", kProfile + "scan_line: [ 1., 0., 150. ]\n"}},
                   "--standoff 200", {"p1.yml:4", "twice"}),
      profilesCase("list_not_closed", {{"scans/p1.yml", "scan_line: [ 1., 0., 150.,\n 2.\n"}},
                   "--standoff 200", {"p1.yml", "not closed"}),
      profilesCase("block_list", {{"scans/p1.yml", "scan_line:\n  - 1.\n"}}, "--standoff 200",
                   {"p1.yml:1", "flow list"}),
      profilesCase("not_triplets", {{"scans/p1.yml", "scan_line: [ 1., 0. ]\n"}}, "--standoff 200",
                   {"p1.yml", "triplets, got 2 values"}),
      profilesCase("no_scan_line", {{"scans/p1.yml", "%YAML:1.0\n---\n"}}, "--standoff 200",
                   {"p1.yml", "missing key 'scan_line'"}),
      // The pose list and the hand-eye calibration.
      profilesCase("poses_count", {{"scans/RobPoses.rob", R"({"RobPoses": []})"}}, "--standoff 200",
                   {"RobPoses.rob", "RobPoses", "at least one pose"}),
      profilesCase("pose_far", {{"scans/RobPoses.rob", R"({"RobPoses": [[1e15, 0, 0, 0, 0, 0]]})"}},
                   "--standoff 200", {"RobPoses.rob", "RobPoses[0]", "10 km"}),
      profilesCase("pose_five_numbers",
                   {{"scans/RobPoses.rob", R"({"RobPoses": [[1, 2, 3, 4, 5]]})"}}, "--standoff 200",
                   {"RobPoses.rob", "RobPoses[0]", "6 numbers"}),
      profilesCase("pose_text_nan", {{"scans/robpose.txt", "1 2 3 nan 0 0\n"}},
                   "--standoff 200 --poses scans/robpose.txt", {"robpose.txt:1", "finite"}),
      profilesCase("hand_eye_not_rigid",
                   {{"scans/calibration.sec",
                     R"({"Solution": {"HTM": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}})"}},
                   "--standoff 200", {"calibration.sec", "Solution.HTM", "rigid"}),
      profilesCase("hand_eye_nan", {{"scans/calibration.sec", R"({"Solution": {"HTM": NaN}})"}},
                   "--standoff 200", {"calibration.sec", "not valid JSON"}),
      profilesCase(
          "hand_eye_yaml_quaternion",
          {{"he.yaml", "T_flange_sensor: {position: [0, 0, 0], orientation: [0, 0, 0, 2]}\n"}},
          "--standoff 200 --hand-eye he.yaml", {"he.yaml", "orientation", "unit quaternion"}),
      profilesCase("hand_eye_yaml_nested", {{"he.yaml", "T_flange_sensor: " + nested(40) + "\n"}},
                   "--standoff 200 --hand-eye he.yaml", {"he.yaml:1", "nests"}),
      profilesCase("hand_eye_yaml_control", {{"he.yaml", std::string("units: m\x1b\n")}},
                   "--standoff 200 --hand-eye he.yaml", {"he.yaml:1", "control character"}),
  };
}

CELLMAP_BAD_INPUTS(import_laser_images) {
  return {
      laserCase("no_camera", {}, "--laser-plane plane.yaml", {"--camera"}),
      laserCase("camera_distortion_six", {{"camera.yaml", kCamera + "- [0, 0]\n"}}, kLaserOptions,
                {"camera.yaml", "coef"}),
      laserCase("camera_distortion_count",
                {{"camera.yaml",
                  "mat:\n- [800, 0, 4]\n- [0, 800, 2]\n- [0, 0, 1]\ncoef: [0, 0, 0, "
                  "0, 0, 0]\n"}},
                kLaserOptions, {"camera.yaml", "coef", "got 6"}),
      laserCase("camera_fx_zero",
                {{"camera.yaml",
                  "mat:\n- [0, 0, 4]\n- [0, 800, 2]\n- [0, 0, 1]\ncoef:\n- [0, 0, 0, "
                  "0]\n"}},
                kLaserOptions, {"camera.yaml", "mat", "fx, fy > 0"}),
      laserCase("camera_nan",
                {{"camera.yaml",
                  "mat:\n- [.nan, 0, 4]\n- [0, 800, 2]\n- [0, 0, 1]\ncoef:\n- [0, 0, "
                  "0, 0]\n"}},
                kLaserOptions, {"camera.yaml", "mat"}),
      laserCase("plane_zero_normal", {{"plane.yaml", "laser_plane: {normal: [0, 0, 0], d: 0.2}\n"}},
                kLaserOptions, {"plane.yaml", "normal", "zero"}),
      laserCase("plane_along_axis", {{"plane.yaml", "laser_plane: {normal: [0, 0, 1], d: 0.2}\n"}},
                kLaserOptions, {"plane.yaml", "normal"}),
      laserCase("frame_huge", {{"frame0001.pgm", pngHeader(60000, 60000, 8, 0)}}, kLaserOptions,
                {"frame0001.pgm", "frame limit"}),
      laserCase("frame_not_an_image", {{"frame0001.pgm", "hello"}}, kLaserOptions,
                {"frame0001.pgm", "not a PNG, TIFF or PGM"}),
      laserCase("pose_non_unit", {{"pose0001.txt", "((0.1, 0.2, 0.3), (0, 0, 0, 3))\n"}},
                kLaserOptions, {"pose0001.txt", "unit quaternion"}),
      laserCase("pose_far", {{"pose0001.txt", "((1e9, 0.2, 0.3), (0, 0, 0, 1))\n"}}, kLaserOptions,
                {"pose0001.txt", "10 km"}),
      laserCase("pose_unbalanced", {{"pose0001.txt", "((((0.1, 0.2, 0.3), (0, 0, 0, 1))\n"}},
                kLaserOptions, {"pose0001.txt", "parentheses"}),
      laserCase("pose_huge_file", {{"pose0001.txt", std::string(8192, ' ')}}, kLaserOptions,
                {"pose0001.txt", "at most 4096 bytes"}),
      laserCase("threshold_beyond_grey", {}, kLaserOptions + " --threshold 300", {"--threshold"}),
      laserCase("square_inf", {}, kLaserOptions + " --square inf", {"--square"}),
      laserCase("x_pitch_not_used", {}, kLaserOptions + " --x-pitch 1",
                {"--x-pitch", "does not apply to laser-images"}),
      laserCase("standoff_not_used", {}, kLaserOptions + " --standoff 100",
                {"--standoff", "does not apply to laser-images"}),
      laserCase("pose_format_not_used", {}, kLaserOptions + " --pose-format kuka",
                {"--pose-format", "does not apply to laser-images"}),
      laserCase("calibrate_tiny_frame", {}, "--calibrate cal", {"frame0001.pgm", "--calibrate"}),
      laserCase("board_huge", {}, "--calibrate cal --board 100000x3", {"--board", "2 to 100"}),
      laserCase("max_points_text", {}, kLaserOptions + " --max-points many", {"--max-points"}),
  };
}

}  // namespace cellmap::test
