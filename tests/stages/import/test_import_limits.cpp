// What the importers check before anything is sized from an input (issue 13): the point budget,
// image headers read by cellmap itself, RobCalibrator profiles read without OpenCV, and the rays
// every import checks before it writes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "stages/import/image_file.hpp"
#include "tests/stages/import/import_test_support.hpp"

namespace cellmap::import {
namespace {

using test::errorOf;
using test::has;
using test::requestFor;
using test::TempDir;
using test::writeFile;

TEST(ImportLimits, PointCountsAreCheckedForOverflowAndTheBudget) {
  EXPECT_EQ(checkedPointCount(3, 4, 12, {}), 12u);
  const std::uint64_t big = std::uint64_t{1} << 32;
  const std::string wrap = errorOf([&] {
    (void)checkedPointCount(big, big, 100, Location{"f.json", {}, {}});
  });
  EXPECT_TRUE(has(wrap, "more than 2^64")) << wrap;
  EXPECT_TRUE(has(wrap, "--max-points 100")) << wrap;
  const std::string over = errorOf([&] { (void)checkedPointCount(3, 5, 14, {}); });
  EXPECT_TRUE(has(over, "would make 15 points")) << over;
}

TEST(ImportLimits, ImageHeadersAreReadWithoutADecoder) {
  const auto be32 = [](std::uint32_t v) {
    return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16),
                       static_cast<char>(v >> 8), static_cast<char>(v)};
  };
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + "IHDR" + be32(640) +
                          be32(480) + "\x10" + std::string(4, '\0') + be32(0);
  const ImageHeader h = parseImageHeader(png, "a.png");
  EXPECT_EQ(h.format, "PNG");
  EXPECT_EQ(h.width, 640u);
  EXPECT_EQ(h.height, 480u);
  EXPECT_EQ(h.bit_depth, 16);
  EXPECT_EQ(h.channels, 1);
  const ImageHeader p = parseImageHeader("P5\n# a comment\n7 3\n65535\n", "a.pgm");
  EXPECT_EQ(p.width, 7u);
  EXPECT_EQ(p.height, 3u);
  EXPECT_EQ(p.bit_depth, 16);
  const std::string huge =
      errorOf([] { (void)parseImageHeader("P5 123456789012 2 255\n", "h.pgm"); });
  EXPECT_TRUE(has(huge, "h.pgm")) << huge;
  EXPECT_TRUE(has(huge, "expected 1 to 65536")) << huge;
}

TEST(ImportLimits, ScanLinesAreReadAsOpenCvWritesThem) {
  const auto points = parseScanLine(
      "%YAML:1.0\n---\nscan_line: [ 1.82700005e+01, 0., -1.63049793e+01, .Nan, 0.,\n"
      "    .Nan, 3, 0, 5 ]\n",
      "p1.yml");
  ASSERT_EQ(points.size(), 3u);
  EXPECT_FLOAT_EQ(points[0].x(), 18.27f);
  EXPECT_TRUE(std::isnan(points[1].x()));
  EXPECT_FLOAT_EQ(points[2].z(), 5.0f);
  const std::string inf =
      errorOf([] { (void)parseScanLine("scan_line: [ 1, 2,\n -.Inf ]\n", "p"); });
  EXPECT_TRUE(has(inf, "p:2")) << inf;
}

TEST(ImportLimits, RealRobCalibratorProfilesReadWithoutOpenCv) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "robcal_line_profiles");
  for (const char* name : {"ScanData/p1.yml", "ScanData/ball/1_3C_line.yml"}) {
    const auto file = data / name;
    const auto points = parseScanLine(cellmap::test::readFile(file), file.string());
    EXPECT_GT(points.size(), 1000u) << file;
  }
}

TEST(ImportLimits, RobotProfilesGivenAsFilesFindThePosesAndCalibrationBeside) {
  TempDir dir;
  writeFile(dir / "scans" / "p1.yml", "%YAML:1.0\n---\nscan_line: [ 1., 0., 50., 2., 0., 51. ]\n");
  writeFile(dir / "scans" / "p2.yml", "%YAML:1.0\n---\nscan_line: [ 1., 0., 52. ]\n");
  writeFile(dir / "scans" / "RobPoses.rob",
            R"({"RobPoses": [[0, 0, 500, 180, 0, 0], [0, 10, 500, 180, 0, 0]]})");
  writeFile(dir / "scans" / "calibration.sec",
            R"({"Solution": {"HTM": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}})");
  ImportRequest r = requestFor(Format::RobotProfiles,
                               {dir / "scans" / "p2.yml", dir / "scans" / "p1.yml"}, dir / "out");
  // Without --standoff: refused, naming the option (the emitter is in none of these files).
  const std::string standoff = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(standoff, "--standoff")) << standoff;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  r.frame.standoff_mm = 100.0;
  const ImportSummary s = importRecording(r);
  EXPECT_EQ(s.profiles, 2u);
  EXPECT_EQ(s.valid_points, 3u);
}

TEST(ImportLimits, RaysBehindTheSensorRefuseTheImportAndTheRangeIsWritten) {
  TempDir dir;
  const auto csv = writeFile(dir / "scan.csv", "profile,point,x,z\n0,0,0,-5\n0,1,1,100\n");
  ImportRequest r = requestFor(Format::XzCsv, {csv}, dir / "out");
  r.motion.row_pitch_mm = 1.0;
  const std::string behind = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(behind, "1 of 2 points")) << behind;
  EXPECT_TRUE(has(behind, "behind")) << behind;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  r.frame.standoff_mm = 20.0;
  r.frame.range = RangeWindow{0.005, 0.5};
  (void)importRecording(r);
  const Dataset d = readDataset(dir / "out");
  ASSERT_TRUE(d.sensor.range.has_value());
  EXPECT_NEAR(d.sensor.range->min_m, 0.005, 1e-12);
  EXPECT_NEAR(d.sensor.range->max_m, 0.5, 1e-12);
}

TEST(ImportLimits, NumbersOfTheOptionsMustBeFinite) {
  TempDir dir;
  const auto csv = writeFile(dir / "scan.csv", "profile,point,x,z\n0,0,0,100\n");
  ImportRequest r = requestFor(Format::XzCsv, {csv}, dir / "out");
  r.motion.mm_per_tick = std::numeric_limits<double>::quiet_NaN();
  const std::string nan = errorOf([&] { (void)importRecording(r); });
  EXPECT_TRUE(has(nan, "--mm-per-tick")) << nan;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

}  // namespace
}  // namespace cellmap::import
