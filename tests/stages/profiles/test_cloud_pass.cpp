// World-cloud passes (dataset.yaml `cloud:`): parsed by readDataset, loaded by loadDataset into
// world points whose origins are profiles: per point (grouped), from a trajectory at each point's
// time, fixed, or none (the cloud says so, and ray-casting stages refuse it).
#include <gtest/gtest.h>

#include <chrono>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/export/cloud_writer.hpp"
#include "stages/profiles/cloud_pass.hpp"
#include "stages/profiles/load.hpp"
#include "tests/stages/profiles/tiny_dataset.hpp"

namespace cellmap {
namespace {

using test::TempDir;
using test::throwsWith;
using test::writeFile;

/// An ascii PCD with the given FIELDS and rows (one point per row).
std::string asciiPcd(const std::string& fields, const std::vector<std::string>& rows) {
  std::size_t n = 1;
  for (const char c : fields) n += c == ' ';
  std::ostringstream s;
  s << "VERSION .7\nFIELDS " << fields << "\nSIZE";
  for (std::size_t i = 0; i < n; ++i) s << " 8";
  s << "\nTYPE";
  for (std::size_t i = 0; i < n; ++i) s << " F";
  s << "\nCOUNT";
  for (std::size_t i = 0; i < n; ++i) s << " 1";
  s << "\nWIDTH " << rows.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << rows.size()
    << "\nDATA ascii\n";
  for (const auto& r : rows) s << r << "\n";
  return s.str();
}

/// A dataset folder of one cloud pass: `pass` is the YAML of the pass's keys after name.
std::filesystem::path cloudDataset(const TempDir& dir, const std::string& units,
                                   const std::string& pass, const std::string& extra_sensor = "") {
  return writeFile(dir / "ds" / "dataset.yaml",
                   "format: cellmap-dataset/1\nsensor:\n  units: " + units + "\n" + extra_sensor +
                       "passes:\n  - name: scan\n" + pass);
}

TEST(CloudPass, PerPointOriginsGroupConsecutiveEqualOnesIntoProfiles) {
  TempDir dir;
  writeFile(dir / "ds" / "scan.pcd",
            asciiPcd("x y z vp_x vp_y vp_z", {"1 0 0 0 0 1", "1 1 0 0 0 1", "nan 0 0 0 0 1",
                                              "2 0 0 0 0 2", "2 1 0 0 0 1"}));
  const Dataset d =
      readDataset(cloudDataset(dir, "m", "    cloud: scan.pcd\n    origins: per_point\n"));
  ASSERT_TRUE(d.passes[0].cloud);
  EXPECT_EQ(d.sensor.points_per_profile, 0u);  // no profile pass, no width
  const LoadResult r = loadDataset(d);
  EXPECT_EQ(r.cloud.origins, RayOrigins::OriginsOnly);
  ASSERT_EQ(r.cloud.size(), 4u);           // the NaN point is no return
  ASSERT_EQ(r.cloud.profiles.size(), 3u);  // (0 0 1) x2, (0 0 2), (0 0 1) again
  EXPECT_EQ(r.cloud.profile, (std::vector<std::uint32_t>{0, 0, 1, 2}));
  EXPECT_EQ(r.cloud.origin(2), Eigen::Vector3d(0, 0, 2));
  EXPECT_EQ(r.stats.points_read, 5u);
  EXPECT_EQ(r.stats.points_dropped, 1u);
}

TEST(CloudPass, ReadsItsOwnExportedCloudBackWithTheSameRays) {
  // export.cloud writes one origin per profile; read back, the profiles are as compact again.
  SensorCloud cloud;
  cloud.passes = {"p"};
  for (int k = 0; k < 4; ++k) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(k);
    info.T_world_sensor.translation() = Eigen::Vector3d(0.1 * k, 0.0, 0.5);
    cloud.profiles.push_back(info);
    for (int i = 0; i < 5; ++i)
      cloud.push(Eigen::Vector3f(0.1f * k, 0.01f * i, 0.0f), static_cast<std::uint32_t>(k));
  }
  TempDir dir;
  writeCloud(cloud, dir / "ds" / "cloud.pcd");
  const LoadResult r = loadDataset(
      readDataset(cloudDataset(dir, "m", "    cloud: cloud.pcd\n    origins: per_point\n")));
  ASSERT_EQ(r.cloud.size(), cloud.size());
  EXPECT_EQ(r.cloud.profiles.size(), 4u);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_EQ(r.cloud.points[i], cloud.points[i]);
    EXPECT_LT((r.cloud.origin(i) - cloud.origin(i)).norm(), 1e-7);
  }
}

TEST(CloudPass, TrajectoryGivesEachTimeItsInterpolatedSensorPose) {
  TempDir dir;
  writeFile(dir / "ds" / "scan.pcd",
            asciiPcd("time z y x", {"0.5 0 0 1", "0.5 0 1 1", "1.5 0 0 2"}));  // any field order
  writeFile(dir / "ds" / "traj.tum", "0 0 0 1 0 0 0 1\n2 2 0 1 0 0 0 1\n");
  const Dataset d = readDataset(cloudDataset(
      dir, "m",
      "    cloud: scan.pcd\n    origins: trajectory\n    trajectory: traj.tum\n    time_field: "
      "time\n"));
  const LoadResult r = loadDataset(d);
  EXPECT_EQ(r.cloud.origins, RayOrigins::SensorPoses);
  ASSERT_EQ(r.cloud.profiles.size(), 2u);
  EXPECT_DOUBLE_EQ(r.cloud.profiles[0].stamp, 0.5);
  EXPECT_LT((r.cloud.origin(0) - Eigen::Vector3d(0.5, 0, 1)).norm(), 1e-12);
  EXPECT_LT((r.cloud.origin(2) - Eigen::Vector3d(1.5, 0, 1)).norm(), 1e-12);
  EXPECT_EQ(r.cloud.points[2], Eigen::Vector3f(2, 0, 0));
}

TEST(CloudPass, TrajectoryNotCoveringAPointNamesItAndNeverExtrapolates) {
  TempDir dir;
  writeFile(dir / "ds" / "scan.pcd", asciiPcd("x y z t", {"1 0 0 0.5", "1 0 0 7"}));
  writeFile(dir / "ds" / "traj.tum", "0 0 0 1 0 0 0 1\n2 2 0 1 0 0 0 1\n");
  const Dataset d = readDataset(cloudDataset(dir, "m",
                                             "    cloud: scan.pcd\n    origins: trajectory\n    "
                                             "trajectory: traj.tum\n    time_field: t\n"));
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)loadDataset(d); },
                                     {"scan.pcd", "point 1", "time 7 s", "outside the trajectory",
                                      "traj.tum", "never extrapolated"}));
}

TEST(CloudPass, FixedOriginIsOneProfileAndItsRangeWindowIsChecked) {
  TempDir dir;
  writeFile(dir / "ds" / "scan.pcd", asciiPcd("x y z", {"1000 0 0", "0 1000 0"}));
  const Dataset d = readDataset(cloudDataset(
      dir, "mm", "    cloud: scan.pcd\n    origins: fixed\n    origin: [0 m, 0 m, 1500 mm]\n"));
  const LoadResult r = loadDataset(d);
  ASSERT_EQ(r.cloud.profiles.size(), 1u);
  EXPECT_EQ(r.cloud.origins, RayOrigins::OriginsOnly);
  EXPECT_EQ(r.cloud.origin(1), Eigen::Vector3d(0, 0, 1.5));
  EXPECT_EQ(r.cloud.points[0], Eigen::Vector3f(1, 0, 0));  // mm -> m
  // The range window applies to |point - origin| (1.80 m here); behind is undefined.
  LoadOptions near;
  near.range = RangeWindow{0.01, 1.0};
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)loadDataset(d, near); },
                                     {"scan.pcd", "2 of 2 points", "outside its range",
                                      "point 0, 1.80278 m from it", "origins: fixed"}));
  near.implausible_rays = ImplausibleRays::Drop;
  EXPECT_EQ(loadDataset(d, near).cloud.size(), 0u);
}

TEST(CloudPass, NoOriginsSaysSoAndBareOriginValuesAreRefused) {
  TempDir dir;
  writeFile(dir / "ds" / "scan.pcd", asciiPcd("x y z vp_x vp_y vp_z", {"1 0 0 5 5 5"}));
  const LoadResult r =
      loadDataset(readDataset(cloudDataset(dir, "m", "    cloud: scan.pcd\n    origins: none\n")));
  EXPECT_EQ(r.cloud.origins, RayOrigins::None);
  EXPECT_FALSE(r.cloud.hasOrigins());
  EXPECT_TRUE(throwsWith<InputError>(
      [&] { requireOrigins(r.cloud, "map.octomap", "casts rays", "use map.endpoints"); },
      {"map.octomap", "'scan'", "no sensor origins", "use map.endpoints", "never invented"}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        (void)readDataset(cloudDataset(
            dir, "m", "    cloud: scan.pcd\n    origins: fixed\n    origin: [0, 0, 1.5]\n"));
      },
      {"dataset.yaml", "origin", "1.5 has no unit: write 1.5 mm or 1.5 m"}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        (void)readDataset(cloudDataset(
            dir, "m", "    cloud: scan.pcd\n    origins: none\n    origin: [0 m, 0 m, 0 m]\n"));
      },
      {"origin", "applies only to origins: fixed"}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        (void)readDataset(cloudDataset(dir, "m", "    cloud: scan.pcd\n    origins: guess\n"));
      },
      {"origins", "expected per_point, trajectory, fixed or none, got 'guess'"}));
}

TEST(CloudPass, PerPointWithoutOriginFieldsOrWithOnlySomeIsRefused) {
  TempDir dir;
  writeFile(dir / "ds" / "a.pcd", asciiPcd("x y z", {"1 0 0"}));
  writeFile(dir / "ds" / "b.pcd", asciiPcd("x y z vp_x vp_z", {"1 0 0 0 1"}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        (void)loadDataset(
            readDataset(cloudDataset(dir, "m", "    cloud: a.pcd\n    origins: per_point\n")));
      },
      {"a.pcd", "origins: per_point", "no fields vp_x vp_y vp_z"}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        (void)loadDataset(
            readDataset(cloudDataset(dir, "m", "    cloud: b.pcd\n    origins: per_point\n")));
      },
      {"b.pcd", "vp_x vp_y vp_z but not vp_y"}));
}

TEST(CloudPass, ACloudSpanningMoreThanAKilometreIsInTheWrongUnits) {
  TempDir dir;
  writeFile(dir / "ds" / "scan.pcd", asciiPcd("x y z", {"0 0 0", "1500 0 0"}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        (void)loadDataset(
            readDataset(cloudDataset(dir, "m", "    cloud: scan.pcd\n    origins: none\n")));
      },
      {"scan.pcd", "spans 1500 m", "in mm?", "sensor.units"}));
}

TEST(CloudPass, MixesWithProfilePassesAndTheCloudKnowsTheLeastOfThem) {
  TempDir dir;
  test::TinyDataset tiny;
  tiny.write(dir / "ds");
  writeFile(dir / "ds" / "scan.pcd", asciiPcd("x y z", {"0.1 0 0"}));
  std::string yaml = test::readFile(dir / "ds" / "dataset.yaml");
  yaml += "  - name: world\n    cloud: scan.pcd\n    origins: none\n";
  writeFile(dir / "ds" / "dataset.yaml", yaml);
  const LoadResult r = loadDataset(readDataset(dir / "ds"));
  EXPECT_EQ(r.cloud.origins, RayOrigins::None);
  EXPECT_EQ(r.cloud.passes.back(), "world");
  EXPECT_EQ(r.stats.passes.back().points_kept, 1u);
}

/// What a per-point-unique origin costs: one profile per point.
TEST(CloudPass, UniqueOriginPerPointCostsOneProfileEach) {
  TempDir dir;
  SensorCloud cloud;
  cloud.passes = {"p"};
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(i);
    info.T_world_sensor.translation() = Eigen::Vector3d(1e-5 * i, 0, 0.5);
    cloud.profiles.push_back(info);
    cloud.push(Eigen::Vector3f(1e-5f * i, 0.0f, 0.0f), static_cast<std::uint32_t>(i));
  }
  writeCloud(cloud, dir / "ds" / "cloud.pcd");
  const auto start = std::chrono::steady_clock::now();
  const LoadResult r = loadDataset(
      readDataset(cloudDataset(dir, "m", "    cloud: cloud.pcd\n    origins: per_point\n")));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.cloud.profiles.size(), static_cast<std::size_t>(n));
  std::cout << n << " points with unique origins: " << r.cloud.profiles.size() << " profiles of "
            << sizeof(ProfileInfo) << " bytes (" << sizeof(ProfileInfo) * n / 1e6
            << " MB beside the points' " << (sizeof(Eigen::Vector3f) + 4) * n / 1e6
            << " MB), loaded in " << s << " s\n";
}

}  // namespace
}  // namespace cellmap
