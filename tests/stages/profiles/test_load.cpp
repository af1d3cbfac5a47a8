#include <gtest/gtest.h>

#include <chrono>
#include <random>

#include "pipeline/core/error.hpp"
#include "stages/profiles/load.hpp"
#include "tests/stages/profiles/tiny_dataset.hpp"

namespace cellmap {
namespace {

using test::TempDir;
using test::throwsWith;
using test::TinyDataset;
using test::TinyPass;
using test::writeFile;

LoadResult loadTiny(const TinyDataset& tiny, const TempDir& dir, const LoadOptions& options = {}) {
  return loadDataset(readDataset(tiny.write(dir.path())), options);
}

/// Profile poses and world points equal the analytic ones at the profile stamps (which lie
/// between the pose samples).
void expectAnalytic(const TinyDataset& tiny, const LoadResult& result) {
  const TinyPass& pass = tiny.passes.front();
  const double scale = tiny.units == "mm" ? 0.001 : 1.0;
  ASSERT_EQ(result.cloud.profiles.size(), static_cast<std::size_t>(pass.height));
  ASSERT_EQ(result.cloud.size(), static_cast<std::size_t>(pass.width * pass.height));
  for (int r = 0; r < pass.height; ++r) {
    const ProfileInfo& info = result.cloud.profiles[r];
    const double stamp = pass.first_stamp + r * pass.stamp_step;
    EXPECT_EQ(info.index, static_cast<std::uint32_t>(r));
    EXPECT_DOUBLE_EQ(info.stamp, stamp);
    const Pose truth = tiny.sensorPose(stamp);
    EXPECT_TRUE(test::poseNear(info.T_world_sensor, truth, 1e-9, 1e-9)) << "profile " << r;
    for (int c = 0; c < pass.width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r * pass.width + c);
      EXPECT_EQ(result.cloud.profile[i], static_cast<std::uint32_t>(r));
      const Eigen::Vector4f v = pass.point(r, c);
      const Eigen::Vector3d expected = truth * (v.head<3>().cast<double>() * scale);
      EXPECT_LT((result.cloud.points[i].cast<double>() - expected).norm(), 1e-6) << r << "," << c;
    }
  }
}

TEST(LoadDataset, FlangePosesInterpolatedAgainstAnalyticTrajectory) {
  TempDir dir;
  TinyDataset tiny;
  const LoadResult result = loadTiny(tiny, dir);
  expectAnalytic(tiny, result);
  EXPECT_EQ(result.cloud.passes, std::vector<std::string>{"pass_0"});
  ASSERT_TRUE(result.cloud.hasIntensity());
  EXPECT_FLOAT_EQ(result.cloud.intensity[4 * 2 + 3], 23.0f);
  EXPECT_EQ(result.stats.profiles, 5u);
  EXPECT_EQ(result.stats.points_read, 20u);
  EXPECT_EQ(result.stats.points_kept, 20u);
  EXPECT_EQ(result.stats.points_dropped, 0u);
  checkConsistent(result.cloud);
}

TEST(LoadDataset, TimeOffsetIsApplied) {
  TempDir dir;
  TinyDataset tiny;
  tiny.time_offset = 0.033;
  const LoadResult result = loadTiny(tiny, dir);
  expectAnalytic(tiny, result);  // sensorPose() adds the offset
  // And the pose is not the one at the bare sensor time.
  const Pose at_sensor_time = tiny.trajectory.at(0.05) * tiny.T_flange_sensor;
  EXPECT_GT(translationDistance(result.cloud.profiles[0].T_world_sensor, at_sensor_time), 1e-3);
}

TEST(LoadDataset, SensorPosesUsedAsIs) {
  TempDir dir;
  TinyDataset tiny;
  tiny.poses = "sensor";
  expectAnalytic(tiny, loadTiny(tiny, dir));
}

TEST(LoadDataset, MillimetreUnitsAndUncompressedBinaryWithoutIntensity) {
  TempDir dir;
  TinyDataset tiny;
  tiny.units = "mm";
  tiny.passes[0].intensity = false;
  tiny.passes[0].compressed = false;
  tiny.passes[0].point = [](int r, int c) {
    return Eigen::Vector4f(10.0f * static_cast<float>(c), 0.0f, 200.0f + static_cast<float>(r),
                           0.0f);
  };
  const LoadResult result = loadTiny(tiny, dir);
  expectAnalytic(tiny, result);
  EXPECT_FALSE(result.cloud.hasIntensity());
}

TEST(LoadDataset, KeepIntensityOff) {
  TempDir dir;
  TinyDataset tiny;
  LoadOptions options;
  options.keep_intensity = false;
  EXPECT_FALSE(loadTiny(tiny, dir, options).cloud.hasIntensity());
}

TEST(LoadDataset, NaNPointsDroppedAndCounted) {
  TempDir dir;
  TinyDataset tiny;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto base = tiny.passes[0].point;
  tiny.passes[0].point = [=](int r, int c) {
    Eigen::Vector4f v = base(r, c);
    if (r == 1) v.head<3>().setConstant(nan);  // a whole profile without return
    if (r == 2 && c == 0) v.head<3>().setConstant(nan);
    if (r == 3 && c == 1) v[0] = nan;  // one coordinate only: still no point
    if (r == 4 && c == 2) v[3] = nan;  // the intensity of a point without return
    if (r == 4 && c == 2) v[1] = nan;
    return v;
  };
  const LoadResult result = loadTiny(tiny, dir);
  EXPECT_EQ(result.stats.points_read, 20u);
  EXPECT_EQ(result.stats.points_dropped, 7u);
  EXPECT_EQ(result.stats.points_kept, 13u);
  EXPECT_EQ(result.cloud.size(), 13u);
  EXPECT_EQ(result.cloud.intensity.size(), 13u);
  ASSERT_EQ(result.stats.passes.size(), 1u);
  EXPECT_EQ(result.stats.passes[0].empty_profiles, 1u);
  EXPECT_EQ(result.cloud.profiles.size(), 5u);  // the empty profile is still listed
  for (const auto& p : result.cloud.points) EXPECT_TRUE(p.allFinite());
  for (std::size_t i = 0; i < result.cloud.size(); ++i) EXPECT_NE(result.cloud.profile[i], 1u);
}

TEST(LoadDataset, InfiniteCoordinateOrIntensityIsRefused) {
  TempDir dir;
  TinyDataset tiny;
  const auto base = tiny.passes[0].point;
  tiny.passes[0].point = [=](int r, int c) {
    Eigen::Vector4f v = base(r, c);
    if (r == 3 && c == 2) v[2] = std::numeric_limits<float>::infinity();
    return v;
  };
  const auto yaml = tiny.write(dir.path());
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)loadDataset(readDataset(yaml)); },
                                     {"profiles.pcd", "pass 'pass_0' profile 3, column 2",
                                      "infinite coordinate", "passes[0] (pass_0).profiles"}));
  tiny.passes[0].point = [=](int r, int c) {
    Eigen::Vector4f v = base(r, c);
    if (r == 1 && c == 0) v[3] = std::numeric_limits<float>::quiet_NaN();
    return v;
  };
  tiny.write(dir.path());
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)loadDataset(readDataset(yaml)); },
                                     {"profile 1, column 0", "intensity"}));
  LoadOptions no_intensity;
  no_intensity.keep_intensity = false;  // then it is not read
  EXPECT_EQ(loadDataset(readDataset(yaml), no_intensity).cloud.size(), 20u);
}

/// The tiny pass with some points behind the sensor (z < 0) and one 12 m away.
TinyDataset withImplausiblePoints() {
  TinyDataset tiny;
  const auto base = tiny.passes[0].point;
  tiny.passes[0].point = [=](int r, int c) {
    Eigen::Vector4f v = base(r, c);
    if (r == 1 && c == 3) v[2] = -0.05f;
    if (r == 2 && c == 0) v[2] = -0.01f;
    if (r == 2 && c == 1) v[2] = 0.0f;  // on the sensor's x-y plane: no ray either
    if (r == 4 && c == 2) v[2] = 12.0f;
    return v;
  };
  return tiny;
}

TEST(LoadDataset, RaysBehindTheSensorOrOutOfRangeAreRefused) {
  TempDir dir;
  const auto yaml = withImplausiblePoints().write(dir.path());
  EXPECT_TRUE(throwsWith<InputError>(
      [&] { (void)loadDataset(readDataset(yaml)); },
      {"profiles.pcd", "pass 'pass_0': 4 of 20 points make no physical sense",
       "3 lie behind it (sensor-frame z <= 0; the first at profile 1, column 3, z = -0.05 m)",
       "1 lie outside its range [0.01 m, 10 m] (the default range",
       "profile 4, column 2, 12 m from the sensor", "implausible_rays: drop or keep"}));
}

TEST(LoadDataset, ImplausibleRaysDroppedOrKeptAndCounted) {
  TempDir dir;
  const TinyDataset tiny = withImplausiblePoints();
  const Dataset dataset = readDataset(tiny.write(dir.path()));
  LoadOptions drop;
  drop.implausible_rays = ImplausibleRays::Drop;
  const LoadResult dropped = loadDataset(dataset, drop);
  EXPECT_EQ(dropped.cloud.size(), 16u);
  EXPECT_EQ(dropped.stats.points_kept, 16u);
  EXPECT_EQ(dropped.stats.points_dropped, 0u);  // no NaN: the four are counted as implausible
  EXPECT_EQ(dropped.stats.points_behind, 3u);
  EXPECT_EQ(dropped.stats.points_outside_range, 1u);
  ASSERT_EQ(dropped.stats.passes.size(), 1u);
  EXPECT_EQ(dropped.stats.passes[0].points_behind, 3u);
  EXPECT_EQ(dropped.cloud.intensity.size(), 16u);
  for (std::size_t i = 0; i < dropped.cloud.size(); ++i) {
    const Eigen::Vector3d p_sensor =
        dropped.cloud.profiles[dropped.cloud.profile[i]].T_world_sensor.inverse() *
        dropped.cloud.points[i].cast<double>();
    EXPECT_GT(p_sensor.z(), 0.1);
    EXPECT_LT(p_sensor.norm(), 1.0);
  }
  LoadOptions keep;
  keep.implausible_rays = ImplausibleRays::Keep;
  const LoadResult kept = loadDataset(dataset, keep);
  EXPECT_EQ(kept.cloud.size(), 20u);
  EXPECT_EQ(kept.stats.points_behind, 3u);
  EXPECT_EQ(kept.stats.points_outside_range, 1u);
}

TEST(LoadDataset, RangeWindowFromTheDatasetOrTheOptions) {
  TempDir dir;
  TinyDataset tiny;  // points 0.2 m in front of the sensor
  tiny.sensor_yaml = "  range: [250 mm, 2 m]\n";
  const Dataset dataset = readDataset(tiny.write(dir.path()));
  ASSERT_TRUE(dataset.sensor.range.has_value());
  EXPECT_DOUBLE_EQ(dataset.sensor.range->min_m, 0.25);
  EXPECT_DOUBLE_EQ(dataset.sensor.range->max_m, 2.0);
  EXPECT_TRUE(
      throwsWith<InputError>([&] { (void)loadDataset(dataset); },
                             {"20 of 20 points", "outside its range [0.25 m, 2 m]",
                              "sensor.range of " + dataset.yaml.string(), "profile 0, column 0"}));
  LoadOptions options;
  options.range = RangeWindow{0.1, 0.3};  // the stage's key overrides the dataset's
  const LoadResult result = loadDataset(dataset, options);
  EXPECT_EQ(result.cloud.size(), 20u);
  EXPECT_EQ(result.stats.range_from, "profiles.load range");
  EXPECT_DOUBLE_EQ(result.stats.range.max_m, 0.3);
  options.range = RangeWindow{0.1, 0.15};
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)loadDataset(dataset, options); },
                                     {"outside its range [0.1 m, 0.15 m] (profiles.load range"}));
  // Millimetre datasets: the window is in metres whatever the PCD's units.
  TempDir mm_dir;
  TinyDataset mm;
  mm.units = "mm";
  mm.passes[0].point = [](int r, int c) {
    return Eigen::Vector4f(10.0f * static_cast<float>(c), 0.0f, 200.0f + static_cast<float>(r),
                           0.0f);
  };
  mm.sensor_yaml = "  range: [190 mm, 210 mm]\n";
  EXPECT_EQ(loadDataset(readDataset(mm.write(mm_dir.path()))).cloud.size(), 20u);
}

TEST(LoadDataset, TwoPassesAndPassSelection) {
  TempDir dir;
  TinyDataset tiny;
  TinyPass second;
  second.name = "pass_1";
  second.height = 3;
  second.first_stamp = 0.5;
  tiny.passes.push_back(second);
  tiny.write(dir.path());
  const Dataset dataset = readDataset(dir.path());

  const LoadResult all = loadDataset(dataset);
  EXPECT_EQ(all.cloud.passes, (std::vector<std::string>{"pass_0", "pass_1"}));
  EXPECT_EQ(all.cloud.profiles.size(), 8u);
  EXPECT_EQ(all.cloud.profiles[5].pass, 1u);
  EXPECT_EQ(all.cloud.profiles[5].index, 0u);
  ASSERT_EQ(all.stats.passes.size(), 2u);
  EXPECT_EQ(all.stats.passes[1].profiles, 3u);
  EXPECT_EQ(all.stats.passes[1].points_kept, 12u);
  EXPECT_TRUE(
      test::poseNear(all.cloud.profiles[5].T_world_sensor, tiny.sensorPose(0.5), 1e-9, 1e-9));

  LoadOptions only;
  only.passes = {"pass_1"};
  std::size_t calls = 0;
  const LoadResult one = loadDataset(dataset, only, [&](std::size_t done, std::size_t total) {
    EXPECT_LE(done, total);
    EXPECT_EQ(total, 3u);
    ++calls;
  });
  EXPECT_GE(calls, 1u);
  EXPECT_EQ(one.cloud.passes, std::vector<std::string>{"pass_1"});
  EXPECT_EQ(one.cloud.size(), 12u);
  EXPECT_EQ(one.cloud.profiles[0].pass, 0u);

  only.passes = {"pass_9"};
  EXPECT_TRUE(throwsWith<ConfigError>([&] { (void)loadDataset(dataset, only); },
                                      {"pass_9", "pass_0, pass_1"}));
}

TEST(LoadDataset, ExtrapolationNamesThePassAndProfile) {
  TempDir dir;
  TinyDataset tiny;
  tiny.passes[0].log_end = 0.3;  // profiles at 0.05 .. 0.45: profile 3 (0.35 s) is past the log
  const auto yaml = tiny.write(dir.path());
  const auto stamps = (dir / "pass_0/stamps.csv").string();
  EXPECT_TRUE(
      throwsWith<InputError>([&] { (void)loadDataset(readDataset(yaml)); },
                             {"pass 'pass_0' profile 3", "never extrapolated", stamps + ":5"}));
  // Before the log too, through the time offset.
  tiny.passes[0].log_end = 1.0;
  tiny.time_offset = -0.1;
  tiny.write(dir.path());
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)loadDataset(readDataset(yaml)); },
                                     {"pass 'pass_0' profile 0", "time_offset", stamps + ":2"}));
}

TEST(LoadDataset, WrongWidthNamesThePcd) {
  TempDir dir;
  TinyDataset tiny;
  const auto yaml = tiny.write(dir.path());
  TinyPass wide = tiny.passes[0];
  wide.width = 6;
  TinyDataset::writePcd(wide, dir / "pass_0/profiles.pcd");
  EXPECT_TRUE(throwsWith<InputError>(
      [&] { (void)loadDataset(readDataset(yaml)); },
      {"profiles.pcd", "width is 6", "points_per_profile is 4", "passes[0]"}));
}

TEST(LoadDataset, StampRowsMustMatchPcdHeight) {
  TempDir dir;
  TinyDataset tiny;
  const auto yaml = tiny.write(dir.path());
  writeFile(dir / "pass_0/stamps.csv", "index,time,encoder\n0,0.05,0\n1,0.15,0\n2,0.25,0\n");
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)loadDataset(readDataset(yaml)); },
                                     {"stamps.csv", "3 profile rows", "5 profiles"}));
}

TEST(ReadStamps, MalformedLinesNameFileAndLine) {
  TempDir dir;
  const auto file = dir / "stamps.csv";
  const auto expectBad = [&](const std::string& text, int line, const std::string& what) {
    writeFile(file, text);
    EXPECT_TRUE(throwsWith<InputError>([&] { (void)readStamps(file); },
                                       {file.string() + ":" + std::to_string(line), what}))
        << text;
  };
  expectBad("idx,time,encoder\n0,0.1,0\n", 1, "header");
  expectBad("index,time,encoder\n0,0.1,0\n1,0.2\n", 3, "3 comma-separated");
  expectBad("index,time,encoder\n0,0.1,0\n2,0.2,0\n", 3, "index 1");
  expectBad("index,time,encoder\n0,0.1,0\n1,abc,0\n", 3, "time");
  expectBad("index,time,encoder\n0,0.1,0\n1,0.1,0\n", 3, "increase strictly");
  expectBad("index,time,encoder\n0,0.1,0.5\n", 2, "encoder");
  writeFile(file, "index,time,encoder\r\n0,0.1,7\r\n\n1,0.2,8\n");
  const auto rows = readStamps(file);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].encoder, 8);
  EXPECT_EQ(rows[1].line, 4);
}

TEST(ReadTumTrajectory, MalformedLinesNameFileAndLine) {
  TempDir dir;
  const auto file = dir / "poses.tum";
  const auto expectBad = [&](const std::string& text, int line, const std::string& what) {
    writeFile(file, text);
    const std::string at = line > 0 ? file.string() + ":" + std::to_string(line) : file.string();
    EXPECT_TRUE(throwsWith<InputError>([&] { (void)readTumTrajectory(file); }, {at, what})) << text;
  };
  expectBad("# header\n0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n", 3, "8 values");
  expectBad("0 0 0 0 0 0 0 1\n1 0 0 x 0 0 0 1\n", 2, "value 4");
  expectBad("0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 0\n", 2, "zero");
  expectBad("0 0 0 0 0 0 0 1\n0 0 0 0 0 0 0 1\n", 2, "increase strictly");
  expectBad("# nothing\n", 0, "no poses");
  writeFile(file, "# t x y z qx qy qz qw\n0 1 2 3 0 0 0 2  # unnormalized\n\n1 1 2 3 0 0 1 1\n");
  const Trajectory t = readTumTrajectory(file);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR(Eigen::Quaterniond(t.poses()[1].T.rotation()).norm(), 1.0, 1e-12);
  EXPECT_TRUE(test::poseNear(t.at(0.0), makePose({1, 2, 3}, {0, 0, 0, 1}), 1e-12, 1e-12));
}

TEST(LoadDataset, MalformedPoseLineNamesFileAndLine) {
  TempDir dir;
  TinyDataset tiny;
  const auto yaml = tiny.write(dir.path());
  writeFile(dir / "pass_0/poses.tum", "# t x y z qx qy qz qw\n0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n");
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)loadDataset(readDataset(yaml)); },
                                     {(dir / "pass_0/poses.tum").string() + ":3", "8 values"}));
}

/// About a million points (1280 x 800), compressed: the loader should take about a second.
TEST(LoadDataset, MillionPointsQuickly) {
  TempDir dir;
  TinyDataset tiny;
  tiny.passes[0].width = 1280;
  tiny.passes[0].height = 800;
  tiny.passes[0].first_stamp = 0.01;
  tiny.passes[0].stamp_step = 0.001;
  tiny.passes[0].point = [](int r, int c) -> Eigen::Vector4f {
    if ((r * 1280 + c) % 97 == 0)
      return Eigen::Vector4f::Constant(std::numeric_limits<float>::quiet_NaN());
    return Eigen::Vector4f(0.0001f * static_cast<float>(c), 0.0f,
                           0.3f + 0.0001f * static_cast<float>(r % 7), 1.0f);
  };
  const auto yaml = tiny.write(dir.path());
  const auto start = std::chrono::steady_clock::now();
  const LoadResult result = loadDataset(readDataset(yaml));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(result.stats.points_read, 1024000u);
  EXPECT_EQ(result.stats.points_dropped, (1024000u + 96) / 97);
  RecordProperty("load_seconds", std::to_string(seconds));
  std::cout << "[          ] loaded " << result.stats.points_read << " points in " << seconds
            << " s\n";
  EXPECT_LT(seconds, 5.0);
}

}  // namespace
}  // namespace cellmap
