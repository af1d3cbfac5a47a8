// Every format on files the tests write, imported and loaded back with profiles.load's loader:
// the world points must be the ones the format's documentation and the options say.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "stages/import/poses_io.hpp"
#include "tests/stages/import/import_test_support.hpp"

namespace cellmap::import {
namespace {

using test::base64;
using test::importAndLoad;
using test::requestFor;
using test::TempDir;
using test::writeFile;

/// The loaded cloud's point of profile `row` closest to `expected` (m) lies within 1 µm.
::testing::AssertionResult hasPoint(const LoadResult& result, std::size_t row,
                                    const Eigen::Vector3d& expected) {
  double best = 1e9;
  for (std::size_t i = 0; i < result.cloud.size(); ++i)
    if (result.cloud.profile[i] == row)
      best = std::min(best, (result.cloud.points[i].cast<double>() - expected).norm());
  if (best < 1e-6) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "profile " << row << " has no point at " << expected.transpose() << " (nearest "
         << best * 1e3 << " mm away)";
}

// --- 1. XZ CSV -----------------------------------------------------------------------------

std::string xzCsv(bool with_time) {
  std::ostringstream csv;
  csv << "Profile;Point;X;Z;Intensity" << (with_time ? ";Time" : "") << "\n";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      csv << 10 + r << ";" << c << ";" << c - 1.5 << ";";
      if (!(r == 1 && c == 2)) csv << 100 + c + 10 * r;  // one missing return
      csv << ";" << 5 + c << (with_time ? ";" + std::to_string(0.01 * (r + 1)) : "") << "\n";
    }
  return csv.str();
}

TEST(ImportXzCsv, EncoderAxisPutsProfilesAlongY) {
  TempDir dir;
  ImportRequest r =
      requestFor(Format::XzCsv, {writeFile(dir / "scan.csv", xzCsv(false))}, dir / "out");
  r.motion.mm_per_tick = 0.5;  // the profile number is the encoder: 10, 11, 12
  const LoadResult result = importAndLoad(r);
  ASSERT_EQ(result.cloud.profiles.size(), 3u);
  EXPECT_EQ(result.cloud.size(), 11u);  // 12 - the missing one
  EXPECT_EQ(result.stats.points_dropped, 1u);
  ASSERT_TRUE(result.cloud.hasIntensity());
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 4; ++c) {
      if (row == 1 && c == 2) continue;
      const Eigen::Vector3d p(c - 1.5, 0.5 * row, 100 + c + 10 * row);
      EXPECT_TRUE(hasPoint(result, row, p * 1e-3));
    }
  EXPECT_FLOAT_EQ(result.cloud.intensity[1], 6.0f);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "raw" / "scan.csv"));
  EXPECT_EQ(cellmap::test::readFile(dir / "out" / "raw" / "scan.csv"), xzCsv(false));
}

TEST(ImportXzCsv, MetresAndATumPoseLogWithTimeOffset) {
  TempDir dir;
  std::string csv = xzCsv(true);
  // The same numbers read as metres.
  ImportRequest r = requestFor(Format::XzCsv, {writeFile(dir / "scan.csv", csv)}, dir / "out");
  r.xz.to_mm = 1000.0;
  // The sensor moves along world x at 1 m/s, turned 90 deg about z; robot clock 0.1 s ahead.
  r.motion.pose_log = writeFile(dir / "robot.tum",
                                "0 0 0 0 0 0 0.7071067811865476 0.7071067811865476\n"
                                "1 1 0 0 0 0 0.7071067811865476 0.7071067811865476\n");
  r.motion.pose_frame = PoseFrame::Sensor;
  r.motion.time_offset_s = 0.1;
  // Read as metres the points lie 100 m from the sensor: a range no line laser has, so the import
  // and the load are told the sensor's range.
  r.frame.range = RangeWindow{1.0, 200.0};
  LoadOptions far;
  far.range = RangeWindow{1.0, 200.0};
  const LoadResult result = importAndLoad(r, far);
  ASSERT_EQ(result.cloud.profiles.size(), 3u);
  const Eigen::Matrix3d Rz = rotationZYX(90, 0, 0);
  for (int row = 0; row < 3; ++row) {
    const double t = 0.01 * (row + 1) + 0.1;
    EXPECT_NEAR(result.cloud.profiles[row].stamp, 0.01 * (row + 1), 1e-12);
    const Eigen::Vector3d p_sensor(0 - 1.5, 0, 100 + 10 * row);
    EXPECT_TRUE(hasPoint(result, row, Rz * p_sensor + Eigen::Vector3d(t, 0, 0)));
  }
}

// --- 2. Range images ------------------------------------------------------------------------

/// Height of the test image at (row, col) in mm; 0 at (2, 1) stands for no return.
double heightAt(int r, int c) { return 10.0 + 0.5 * c + r; }

cv::Mat rangeImage(double value_offset, double z_scale) {
  cv::Mat image(4, 5, CV_16UC1);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 5; ++c)
      image.at<std::uint16_t>(r, c) =
          r == 2 && c == 1
              ? 0
              : static_cast<std::uint16_t>(std::lround(value_offset + heightAt(r, c) / z_scale));
  return image;
}

TEST(ImportRangeImage, KeyencePngOnARowPitch) {
  TempDir dir;
  const auto png = dir / "height.png";
  ASSERT_TRUE(cv::imwrite(png.string(), rangeImage(32768, 0.01)));
  ImportRequest r = requestFor(Format::RangeImage, {png}, dir / "out");
  r.image.x_pitch_mm = 0.2;
  r.image.x_offset_mm = -0.4;
  r.image.z_scale_mm = 0.01;
  r.image.value_offset = 32768;  // Keyence LJ-X
  r.image.invalid = 0;
  r.motion.row_pitch_mm = 0.3;
  const LoadResult result = importAndLoad(r);
  EXPECT_EQ(result.cloud.size(), 19u);
  for (int row = 0; row < 4; ++row)
    for (int c = 0; c < 5; ++c)
      if (!(row == 2 && c == 1)) {
        EXPECT_TRUE(hasPoint(result, row,
                             Eigen::Vector3d(-0.4 + 0.2 * c, 0.3 * row, heightAt(row, c)) * 1e-3));
      }
  // The sensor looks down (-z in the world) from above the highest point.
  const Pose& T = result.cloud.profiles[0].T_world_sensor;
  EXPECT_LT((T.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_GT(T.translation().z(), 15e-3);
}

TEST(ImportRangeImage, EncoderCountsPerRowTimesMmPerTick) {
  TempDir dir;
  const auto png = dir / "height.png";
  ASSERT_TRUE(cv::imwrite(png.string(), rangeImage(32768, 0.01)));
  const auto ticks =
      writeFile(dir / "ticks.txt", "encoder\n1000\n1004  # a comment\n\n1010\n1012\n");
  ImportRequest r = requestFor(Format::RangeImage, {png}, dir / "out");
  r.image.x_pitch_mm = 0.2;
  r.image.z_scale_mm = 0.01;
  r.image.value_offset = 32768;
  r.encoder_files = {ticks};
  r.motion.mm_per_tick = 0.25;
  const LoadResult result = importAndLoad(r);
  const double along[] = {0.0, 1.0, 2.5, 3.0};  // (ticks - 1000) x 0.25 mm
  for (int row = 0; row < 4; ++row)
    EXPECT_TRUE(hasPoint(result, row, Eigen::Vector3d(0.0, along[row], heightAt(row, 0)) * 1e-3))
        << row;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "raw" / "ticks.txt"));

  // A count per row, each an integer, or the file and line are named and nothing is written.
  const auto short_ticks = writeFile(dir / "short.txt", "1\n2\n3\n");
  r.encoder_files = {short_ticks};
  r.output = dir / "out2";
  EXPECT_THROW((void)importRecording(r), InputError);
  const auto bad_ticks = writeFile(dir / "bad.txt", "1\n2\nthree\n4\n");
  r.encoder_files = {bad_ticks};
  try {
    (void)importRecording(r);
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt:3"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out2"));
}

TEST(ImportRangeImage, SickTiffWithKukaFlangePosesAndHandEye) {
  TempDir dir;
  const auto tiff = dir / "height.tiff";
  ASSERT_TRUE(cv::imwrite(tiff.string(), rangeImage(0, 0.01)));
  cv::Mat intensity(4, 5, CV_8UC1, cv::Scalar(77));
  ASSERT_TRUE(cv::imwrite((dir / "intensity.png").string(), intensity));
  ImportRequest r = requestFor(Format::RangeImage, {tiff}, dir / "out");
  r.intensity_images = {dir / "intensity.png"};
  r.image.x_pitch_mm = 0.2;
  r.image.z_scale_mm = 0.01;
  r.frame.standoff_mm = 200;
  // The flange moves 1 m along x in 1 s, turned 180 deg about y (looking down); 100 profiles/s.
  r.motion.pose_log = writeFile(dir / "kuka.log", "0 0 0 500 0 180 0\n1 1000 0 500 0 180 0\n");
  r.motion.pose_format = PoseFormat::Kuka;
  r.motion.hand_eye =
      writeFile(dir / "hand_eye.yaml",
                "T_flange_sensor: {position: [0, 0, 0.05], orientation: [0, 0, 0, 1]}\n");
  r.motion.rate_hz = 100;
  const LoadResult result = importAndLoad(r);
  ASSERT_TRUE(result.cloud.hasIntensity());
  EXPECT_FLOAT_EQ(result.cloud.intensity.front(), 77.0f);
  Pose T_flange_vendor = Pose::Identity();
  T_flange_vendor.translation() = Eigen::Vector3d(0, 0, 0.05);
  for (int row = 0; row < 4; ++row) {
    Pose T_world_flange = Pose::Identity();
    T_world_flange.linear() = rotationZYX(0, 180, 0);
    T_world_flange.translation() = Eigen::Vector3d(0.01 * row, 0, 0.5);
    const Eigen::Vector3d p_vendor(0.2 * 3, 0, heightAt(row, 3));
    EXPECT_TRUE(hasPoint(result, row, T_world_flange * T_flange_vendor * (p_vendor * 1e-3)));
  }
}

// --- 3. SICK height map JSON ----------------------------------------------------------------

std::string sickJson(bool big_endian) {
  const int w = 4, h = 3;
  std::vector<std::uint8_t> range, refl;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const std::uint16_t v = r == 1 && c == 3 ? 0 : static_cast<std::uint16_t>(1000 + 300 * r + c);
      range.push_back(static_cast<std::uint8_t>(big_endian ? v >> 8 : v & 0xFF));
      range.push_back(static_cast<std::uint8_t>(big_endian ? v & 0xFF : v >> 8));
      refl.push_back(static_cast<std::uint8_t>(10 * c + r));
    }
  const auto image = [&](const std::string& type, int elem, const std::string& endian,
                         const std::vector<std::uint8_t>& bytes) {
    std::ostringstream s;
    s << R"({"class":"Image","data":{"PixelSize":{"x":0.5,"y":0.25,"z":0.01},)"
      << R"("Origin":{"x":-1,"y":0,"z":2},"HandleZeroPixels":")"
      << (type == "uint16" ? "MissingData" : "Default") << R"(","Data":{"ImageType":")" << type
      << R"(","Width":4,"Height":3,"Pixels":{"numOfElems":12,"elemSz":)" << elem << R"(,"endian":")"
      << endian << R"(","elemTypes":[")" << type << R"("],"data":")" << base64(bytes) << R"("}}}})";
    return s.str();
  };
  return "[" + image("uint16", 2, big_endian ? "big" : "little", range) + "," +
         image("uint8", 1, "neutral", refl) +
         R"(,{"class":"SensorData","data":{"MetaData":{"class":"Container","data":{"Content":[)"
         R"({"Key":"EncoderValue","Type":"int","IsVector":true,"Value":[100,105,110]}]}}}}])";
}

TEST(ImportSickJson, PhysicalIsOriginPlusPixelTimesSizeInBothEndiannesses) {
  for (const bool big : {true, false}) {
    TempDir dir;
    ImportRequest r =
        requestFor(Format::SickJson, {writeFile(dir / "map.json", sickJson(big))}, dir / "out");
    const LoadResult result = importAndLoad(r);
    EXPECT_EQ(result.cloud.size(), 11u);
    for (int row = 0; row < 3; ++row)
      for (int c = 0; c < 4; ++c)
        if (!(row == 1 && c == 3)) {
          EXPECT_TRUE(hasPoint(
              result, row,
              Eigen::Vector3d(-1 + 0.5 * c, 0.25 * row, 2 + (1000 + 300 * row + c) * 0.01) * 1e-3))
              << (big ? "big" : "little") << " endian";
        }
    EXPECT_FLOAT_EQ(result.cloud.intensity[5], 11.0f);  // row 1, col 1
    const auto stamps = readStamps(dir / "out" / "map" / "stamps.csv");
    ASSERT_EQ(stamps.size(), 3u);
    EXPECT_EQ(stamps[2].encoder, 110);
  }
}

TEST(ImportSickJson, EncoderAxisAgreesWithTheRowPitch) {
  TempDir dir;
  ImportRequest r =
      requestFor(Format::SickJson, {writeFile(dir / "map.json", sickJson(true))}, dir / "out");
  r.motion.mm_per_tick = 0.05;               // 5 ticks per row -> the 0.25 mm of PixelSize.y
  r.motion.axis = Eigen::Vector3d(0, 2, 0);  // normalized
  const LoadResult result = importAndLoad(r);
  EXPECT_TRUE(hasPoint(result, 2, Eigen::Vector3d(-1, 0.5, 2 + 1600 * 0.01) * 1e-3));
}

TEST(ImportSickJson, SeveralFilesAreSeveralPasses) {
  TempDir dir;
  ImportRequest r = requestFor(
      Format::SickJson,
      {writeFile(dir / "a.json", sickJson(true)), writeFile(dir / "b.json", sickJson(false))},
      dir / "out");
  r.frame.valid_z_max_mm = 2 + 1301.5 * 0.01;  // drops row 2 and the last pixels of row 1
  const LoadResult result = importAndLoad(r);
  EXPECT_EQ(result.cloud.passes, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(result.cloud.size(), 2u * 6u);
  for (const auto& p : result.cloud.points) EXPECT_LE(p.z() * 1e3, 2 + 1301.5 * 0.01);
}

// --- 4. Gocator CSV -------------------------------------------------------------------------

const char* kGocatorInfo =
    "Info\n"
    "CSV Version,Sensor Count,Trigger Mode,Trigger Rate,Trigger Delay Domain,Trigger Delay,"
    "Operation Mode,XResolution,YResolution,ZResolution,Yspeed,Layout\n"
    "2,1,1,0.00000,0,0.00000,1,0.100000,0.200000,0.005000,0.000000,0\n"
    "End\n"
    "DeviceInfo\n"
    "ID,Model,Version\n"
    "13434,311320-2M-01,4.8.2.29\n"
    "End\n";

TEST(ImportGocatorCsv, ResampledProfilesInMmWithTimeEncoderAndY) {
  TempDir dir;
  std::string csv = kGocatorInfo;
  csv +=
      "Profile\n"
      "Frame Count,Column Count,X Offset,Y Offset,Z Offset\n"
      "3,4,-0.15,0,10\n"
      "Frame,Source,Time,Encoder,Z Encoder,Inputs,Exposure,Y,Axis,-0.15,-0.05,0.05,0.15\n";
  for (int f = 0; f < 3; ++f) {
    const std::string stamp = std::to_string(f) + ",0," + std::to_string(1000000 + 2000 * f) + "," +
                              std::to_string(200 + 10 * f) + ",0,0,500," + std::to_string(0.2 * f) +
                              ",";
    csv += stamp + "Z," + std::to_string(10.5 + f) + ",11," + (f == 1 ? "-32768" : "12") + ",\n";
    csv += stamp + "I,100,110,120,130\n";
  }
  csv += "End\n";
  // The empty last Z cell of every frame is an invalid point too.
  ImportRequest r =
      requestFor(Format::GocatorCsv, {writeFile(dir / "gocator.csv", csv)}, dir / "out");
  const LoadResult result = importAndLoad(r);
  EXPECT_EQ(result.cloud.size(), 8u);
  for (int f = 0; f < 3; ++f) {
    EXPECT_NEAR(result.cloud.profiles[f].stamp, 1.0 + 0.002 * f, 1e-12);  // µs -> s
    EXPECT_TRUE(hasPoint(result, f, Eigen::Vector3d(-0.15, 0.2 * f, 10.5 + f) * 1e-3));
    EXPECT_TRUE(hasPoint(result, f, Eigen::Vector3d(-0.05, 0.2 * f, 11) * 1e-3));
  }
  EXPECT_TRUE(hasPoint(result, 2, Eigen::Vector3d(0.05, 0.4, 12) * 1e-3));
  const auto stamps = readStamps(dir / "out" / "gocator" / "stamps.csv");
  EXPECT_EQ(stamps[1].encoder, 210);
}

TEST(ImportGocatorCsv, RawProfilesInCountsUseTheInfoResolutions) {
  TempDir dir;
  std::string csv = kGocatorInfo;
  csv +=
      "RawProfile\n"
      "Frame Count,Column Count,X Offset,Y Offset,Z Offset\n"
      "2,3,-5,0,20\n"
      "Frame,Source,Time,Encoder,Z Encoder,Inputs,Exposure,Y,Axis,0,1,2\n"
      "0,0,0,0,0,0,0,0,X,0,10,20\n"
      "0,0,0,0,0,0,0,0,Z,100,-32768,300\n"
      "0,1,0,0,0,0,0,0,X,5,5,5\n"  // another sensor: not imported
      "0,1,0,0,0,0,0,0,Z,5,5,5\n"
      "1,0,500,4,0,0,0,0,X,-10,0,-32768\n"
      "1,0,500,4,0,0,0,0,Z,200,400,600\n"
      "End\n";
  ImportRequest r = requestFor(Format::GocatorCsv, {writeFile(dir / "raw.csv", csv)}, dir / "out");
  r.gocator.counts = true;
  r.motion.mm_per_tick = 0.25;
  const LoadResult result = importAndLoad(r);
  EXPECT_EQ(result.cloud.size(), 4u);
  EXPECT_TRUE(hasPoint(result, 0, Eigen::Vector3d(-5, 0, 20 + 100 * 0.005) * 1e-3));
  EXPECT_TRUE(hasPoint(result, 0, Eigen::Vector3d(-5 + 2, 0, 20 + 300 * 0.005) * 1e-3));
  EXPECT_TRUE(hasPoint(result, 1, Eigen::Vector3d(-5 - 1, 1, 20 + 200 * 0.005) * 1e-3));
  EXPECT_TRUE(hasPoint(result, 1, Eigen::Vector3d(-5, 1, 20 + 400 * 0.005) * 1e-3));
}

// --- 5. Robot-pose profiles -----------------------------------------------------------------

TEST(ImportRobotProfiles, FlangePoseTimesHandEyeTimesPointInNameOrder) {
  TempDir dir;
  const auto folder = dir / "scans";
  std::filesystem::create_directories(folder);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // p1, p2, p10: name order is 1, 2, 10 (not the shell's 1, 10, 2).
  const std::vector<std::pair<std::string, std::vector<double>>> files = {
      {"p1.yml", {1, 0, 50, 2, 0, 51, 3, 0, 52}},
      {"p2.yml", {4, 0, 53, 5, 0, nan, 6, 0, 55}},
      {"p10.yml", {7, 0, 56, 8, 0, 57}},
  };
  for (const auto& [name, values] : files) {
    cv::FileStorage fs((folder / name).string(), cv::FileStorage::WRITE);
    fs << "scan_line" << values;
  }
  writeFile(folder / "RobPoses.rob",
            R"({"RobPoses": [[100, 0, 500, 180, 0, 0], [100, 20, 500, 180, 0, 0],
                             [100, 40, 500, 180, 0, 90]]})");
  writeFile(
      folder / "calibration.sec",
      R"({"Solution": {"HTM": [[0, -1, 0, 10], [1, 0, 0, 0], [0, 0, 1, 30], [0, 0, 0, 1]]}})");
  ImportRequest r = requestFor(Format::RobotProfiles, {folder}, dir / "out");
  r.frame.standoff_mm = 0.0;  // the points' z of 50-57 mm are their ranges
  const LoadResult result = importAndLoad(r);
  EXPECT_EQ(result.cloud.size(), 7u);
  Pose hand_eye = Pose::Identity();
  hand_eye.linear() = rotationZYX(90, 0, 0);
  hand_eye.translation() = Eigen::Vector3d(0.01, 0, 0.03);
  const double wpr[3][6] = {
      {100, 0, 500, 180, 0, 0}, {100, 20, 500, 180, 0, 0}, {100, 40, 500, 180, 0, 90}};
  for (int k = 0; k < 3; ++k) {
    Pose T = Pose::Identity();
    T.linear() = rotationZYX(wpr[k][5], wpr[k][4], wpr[k][3]);
    T.translation() = Eigen::Vector3d(wpr[k][0], wpr[k][1], wpr[k][2]) * 1e-3;
    const auto& v = files[k].second;
    EXPECT_TRUE(hasPoint(result, k, T * hand_eye * (Eigen::Vector3d(v[0], v[1], v[2]) * 1e-3)));
  }
}

}  // namespace
}  // namespace cellmap::import
