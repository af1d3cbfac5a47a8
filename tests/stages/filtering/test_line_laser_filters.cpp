// The outlier filters and the profile-wise spike filter: synthetic profiles with known artefacts,
// and the real line-laser recordings beside the checkout (openlmd robscan, RobCalibrator).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/filtering/filtering_stages.hpp"
#include "stages/filtering/outlier_removal.hpp"
#include "stages/filtering/profile_spikes.hpp"
#include "tests/support/stage_harness.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;

/// Profiles seen from 0.5 m above the floor (sensor z down, x along the line, profiles 2 mm
/// apart in y), cast as a fan of 400 rays 2 mrad apart from the emitter: a 0.1 m high block
/// (|x| < 50 mm), a 60 deg ramp up to a ledge that ends in a 52 mm drop, 0.1 mm range noise.
/// Artefacts at known places: single and double spikes on the flat parts, one mixed pixel at each
/// depth jump (the block's two edges, the ledge's), between the two sides in range.
struct SyntheticProfiles {
  SensorCloud cloud;
  std::set<std::size_t> spikes, mixed;  ///< point indices
};

/// Range (sensor z) where the ray at `angle` first meets the scene; *flat: it hit a flat part.
double castRay(double angle, bool* flat) {
  const double tan_a = std::tan(angle);
  const double slope = std::tan(M_PI / 3);
  double best = 0.5;  // the floor
  *flat = true;
  const auto consider = [&](double z, double x0, double x1, bool is_flat) {
    const double x = z * tan_a;
    if (x >= x0 && x < x1 && z < best) {
      best = z;
      *flat = is_flat;
    }
  };
  consider(0.4, -0.05, 0.05, true);                                         // block top
  consider((0.5 + 0.1 * slope) / (1.0 + slope * tan_a), 0.1, 0.13, false);  // ramp
  consider(0.5 - 0.03 * slope, 0.13, 0.16, true);                           // ledge
  return best;
}

SyntheticProfiles syntheticProfiles(int profiles = 40) {
  SyntheticProfiles s;
  s.cloud.passes = {"synthetic"};
  std::mt19937 rng(test::kSeed);
  std::normal_distribution<double> noise(0.0, 0.0001);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Matrix3d down = Eigen::Vector3d(1, -1, -1).asDiagonal();
  for (int k = 0; k < profiles; ++k) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(k);
    info.T_world_sensor.linear() = down;
    info.T_world_sensor.translation() = Eigen::Vector3d(0.0, 0.002 * k, 0.5);
    s.cloud.profiles.push_back(info);
    const auto push = [&](double angle, double range) {
      const Eigen::Vector3d p(range * std::tan(angle), 0.0, range);
      s.cloud.push((info.T_world_sensor * p).cast<float>(), static_cast<std::uint32_t>(k));
      return s.cloud.size() - 1;
    };
    double previous = 0.0;
    bool previous_flat = true;
    for (int c = -200; c < 200; ++c) {
      const double angle = 0.002 * c + 0.001;
      bool flat = true;
      const double range = castRay(angle, &flat);
      // A depth jump between this ray and the one before: a mixed pixel in between.
      if (c > -200 && std::abs(range - previous) > 0.02)
        s.mixed.insert(
            push(angle - 0.001, previous + (0.3 + 0.4 * unit(rng)) * (range - previous)));
      const double z = range + noise(rng);
      const bool spike_here = flat && previous_flat && std::abs(range - previous) < 1e-9;
      if (spike_here && c % 37 == 0) {
        s.spikes.insert(push(angle, z + (unit(rng) < 0.5 ? -1 : 1) * (0.003 + 0.01 * unit(rng))));
      } else if (spike_here && c % 53 == 0) {
        s.spikes.insert(push(angle, z - 0.005));  // two in a row
        s.spikes.insert(push(angle + 0.0002, z - 0.0052));
      } else {
        push(angle, z);
      }
      previous = range;
      previous_flat = flat;
    }
  }
  return s;
}

TEST(ProfileSpikes, RemovesExactlyTheKnownArtefactsAndKeepsTheRamp) {
  const SyntheticProfiles s = syntheticProfiles();
  const ProfileSpikeResult result = profileSpikes(s.cloud, ProfileSpikeOptions{});
  EXPECT_EQ(result.spikes, s.spikes.size());
  EXPECT_EQ(result.mixed_pixels, s.mixed.size());
  EXPECT_EQ(result.isolated, 0u);
  EXPECT_EQ(result.profiles, 40u);
  // Exactly the artefacts are gone: the kept points are the others, in order, with their rays.
  std::size_t j = 0;
  for (std::size_t i = 0; i < s.cloud.size(); ++i) {
    if (s.spikes.count(i) || s.mixed.count(i)) continue;
    ASSERT_LT(j, result.cloud.size());
    EXPECT_EQ(result.cloud.points[j], s.cloud.points[i]);
    EXPECT_EQ(result.cloud.profile[j], s.cloud.profile[i]);
    ++j;
  }
  EXPECT_EQ(j, result.cloud.size());
  EXPECT_EQ(result.cloud.profiles.size(), s.cloud.profiles.size());
}

TEST(ProfileSpikes, OrderOfThePointsDoesNotMatter) {
  SyntheticProfiles s = syntheticProfiles(4);
  const ProfileSpikeResult in_order = profileSpikes(s.cloud, ProfileSpikeOptions{});
  // Reverse the cloud: profiles interleave differently and run backwards.
  std::reverse(s.cloud.points.begin(), s.cloud.points.end());
  std::reverse(s.cloud.profile.begin(), s.cloud.profile.end());
  const ProfileSpikeResult reversed = profileSpikes(s.cloud, ProfileSpikeOptions{});
  EXPECT_EQ(reversed.spikes, in_order.spikes);
  EXPECT_EQ(reversed.mixed_pixels, in_order.mixed_pixels);
}

TEST(ProfileSpikes, IsolatedPointsOnlyWhenAsked) {
  SensorCloud c;
  c.passes = {"p"};
  c.profiles.resize(1);
  for (int i = 0; i < 20; ++i) c.push(Eigen::Vector3f(0.001f * i, 0.0f, 0.5f), 0);
  c.push(Eigen::Vector3f(0.05f, 0.0f, 0.5f), 0);  // 31 mm beyond the others along the line
  ProfileSpikeOptions o;
  EXPECT_EQ(profileSpikes(c, o).cloud.size(), 21u);
  o.remove_isolated = true;
  const ProfileSpikeResult r = profileSpikes(c, o);
  EXPECT_EQ(r.isolated, 1u);
  EXPECT_EQ(r.cloud.size(), 20u);
}

// max_gap is a distance across the line (angle apart times range), not an angle: at 0.25 m,
// points 2 mm apart are 8 mrad apart, more than 5 mrad, and still neighbours.
TEST(ProfileSpikes, MaxGapIsADistanceAtTheNearerRange) {
  SensorCloud c;
  c.passes = {"p"};
  c.profiles.resize(1);
  for (int i = 0; i < 21; ++i) {
    const float range = i == 10 ? 0.27f : 0.25f;  // one spike 20 mm off the flat line
    c.push(Eigen::Vector3f(0.002f * (i - 10) * range / 0.25f, 0.0f, range), 0);
  }
  ProfileSpikeOptions o;
  o.remove_isolated = true;
  const ProfileSpikeResult r = profileSpikes(c, o);
  EXPECT_EQ(r.spikes, 1u);
  EXPECT_EQ(r.isolated, 0u);
  EXPECT_EQ(r.cloud.size(), 20u);
  o.max_gap_m = 0.0015;  // now every point is alone
  EXPECT_EQ(profileSpikes(c, o).isolated, 21u);
}

TEST(ProfileSpikes, BadOptionsNameTheirKey) {
  ProfileSpikeOptions o;
  o.max_run = 0;
  try {
    (void)profileSpikes(SensorCloud{}, o);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().key, "max_run");
  }
}

/// A 1 mm grid on a plane with a few far outliers, two profiles.
SensorCloud planeWithOutliers(std::size_t& outliers) {
  SensorCloud c;
  c.passes = {"p"};
  c.profiles.resize(2);
  c.profiles[1].T_world_sensor.translation() = Eigen::Vector3d(0, 0, 1);
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j)
      c.push(Eigen::Vector3f(0.001f * i, 0.001f * j, 0.0f), i < 30 ? 0u : 1u);
  const std::vector<Eigen::Vector3f> far = {
      {0.03f, 0.03f, 0.02f}, {0.1f, 0.0f, 0.0f}, {0.01f, 0.05f, -0.03f}};
  for (const auto& p : far) c.push(p, 1);
  outliers = far.size();
  return c;
}

TEST(OutlierRemoval, StatisticalAndRadiusRemoveTheFarPointsAndKeepRays) {
  std::size_t outliers = 0;
  const SensorCloud c = planeWithOutliers(outliers);
  const OutlierRemovalResult s = statisticalOutlierRemoval(c, StatisticalOutlierOptions{});
  RadiusOutlierOptions radius;
  radius.radius_m = 0.0012;
  radius.min_neighbours = 2;
  const OutlierRemovalResult r = radiusOutlierRemoval(c, radius);
  for (const OutlierRemovalResult* result : {&s, &r}) {
    EXPECT_EQ(result->points_removed, outliers);
    ASSERT_EQ(result->cloud.size(), c.size() - outliers);
    for (std::size_t i = 0; i < result->cloud.size(); ++i) {
      EXPECT_EQ(result->cloud.points[i], c.points[i]);
      EXPECT_EQ(result->cloud.profile[i], c.profile[i]);
    }
  }
  // A grid corner has 2 others within 1.2 mm (its edge neighbours), an edge point 3: at 3 only
  // the four corners go too, so min_neighbours counts the others, not the point itself.
  radius.min_neighbours = 3;
  EXPECT_EQ(radiusOutlierRemoval(c, radius).points_removed, outliers + 4);
}

Registry registry() {
  Registry r;
  registerFilteringStages(r);
  return r;
}

TEST(LineLaserFilterStages, ReportWhatTheyRemoved) {
  const SyntheticProfiles s = syntheticProfiles(8);
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", s.cloud);
  const auto spikes =
      test::runStage(registry(), "filter.profile_spikes", "threshold: 1 mm", a, dir.path());
  EXPECT_EQ(spikes.stats["spikes"], s.spikes.size());
  EXPECT_EQ(spikes.stats["mixed_pixels"], s.mixed.size());
  EXPECT_EQ(spikes.stats["points_removed"], s.spikes.size() + s.mixed.size());
  const auto stat =
      test::runStage(registry(), "filter.statistical_outlier", "mean_k: 10", a, dir.path());
  EXPECT_TRUE(stat.stats.contains("points_removed"));
  const auto radius = test::runStage(registry(), "filter.radius_outlier",
                                     "radius: 0.1 mm\nmin_neighbours: 5", a, dir.path());
  EXPECT_EQ(a.get<SensorCloud>("cloud").size(), 0u);
  EXPECT_EQ(radius.warnings.size(), 1u);
  EXPECT_THAT(test::configErrorOf(registry(), "filter.profile_spikes", "max_run: 0"),
              HasSubstr("max_run: must be >= 1"));
  EXPECT_THAT(test::configErrorOf(registry(), "filter.radius_outlier", "radius: -1 mm"),
              HasSubstr("radius"));
}

/// The real robscan cloud (no profiles, so no spike filter): what the outlier filters remove.
TEST(LineLaserFiltersOnRealData, OpenLmdRobscanOutliers) {
  CELLMAP_REQUIRE_SHARED_DATA(dir, "openlmd_robot_linescan");
  pcl::PointCloud<pcl::PointXYZ> pcd;
  ASSERT_EQ(pcl::io::loadPCDFile(dir / "downsampled.pcd", pcd), 0);
  SensorCloud cloud;
  cloud.passes = {"robscan"};
  cloud.profiles.resize(1);
  for (const auto& q : pcd)
    if (std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z))
      cloud.push({q.x, q.y, q.z}, 0);
  const OutlierRemovalResult s = statisticalOutlierRemoval(cloud, StatisticalOutlierOptions{});
  RadiusOutlierOptions radius;
  radius.radius_m = 0.002;
  const OutlierRemovalResult r = radiusOutlierRemoval(cloud, radius);
  std::printf(
      "openlmd robscan, %zu points: statistical_outlier (k 20, 3 sigma) removed %zu, "
      "radius_outlier (2 mm, 3 neighbours) removed %zu\n",
      cloud.size(), s.points_removed, r.points_removed);
  // A downsampled real scan: some outliers, but only a small fraction of the points.
  EXPECT_GT(s.points_removed, 0u);
  EXPECT_LT(s.points_removed, cloud.size() / 50);
  EXPECT_LT(r.points_removed, cloud.size() / 50);
}

/// A RobCalibrator profile file (OpenCV YAML): `scan_line: [x, 0, z, ...]` in mm, sensor frame,
/// ".Nan" where there is no return.
std::vector<Eigen::Vector3d> readScanLine(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const auto open = s.find('['), close = s.find(']');
  std::vector<double> values;
  std::stringstream list(s.substr(open + 1, close - open - 1));
  std::string item;
  while (std::getline(list, item, ',')) {
    std::stringstream word(item);
    std::string w;
    word >> w;
    values.push_back(w == ".Nan" ? std::numeric_limits<double>::quiet_NaN() : std::stod(w));
  }
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i + 2 < values.size(); i += 3)
    points.emplace_back(values[i] * 1e-3, values[i + 1] * 1e-3, values[i + 2] * 1e-3);
  return points;
}

/// The real sphere profiles of RobCalibrator: what the spike filter removes from 15 clean
/// profiles of a 40 mm sphere (0.03 mm pitch).
TEST(LineLaserFiltersOnRealData, RobCalibratorSphereProfiles) {
  CELLMAP_REQUIRE_SHARED_DATA(dir, "robcal_line_profiles");
  SensorCloud cloud;
  cloud.passes = {"sphere"};
  std::size_t nan = 0;
  for (int k = 1; k <= 15; ++k) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(k - 1);
    // The files' sensor frame has its origin near the part (z about -16 mm), not at the emitter;
    // the filter orders rays from the origin, so put the emitter 200 mm back along z.
    info.T_world_sensor.translation() = Eigen::Vector3d(0.0, 0.0, -0.2);
    cloud.profiles.push_back(info);
    for (const Eigen::Vector3d& p :
         readScanLine(dir / "ScanData" / ("p" + std::to_string(k) + ".yml"))) {
      if (!p.allFinite()) {
        ++nan;
        continue;
      }
      cloud.push(p.cast<float>(), info.index);
    }
  }
  ASSERT_GT(cloud.size(), 15u * 1000u);
  ProfileSpikeOptions o;
  o.threshold_m = 0.0005;
  o.max_gap_m = 0.001;
  const ProfileSpikeResult r = profileSpikes(cloud, o);
  std::printf(
      "robcal sphere, 15 profiles, %zu points (%zu no return): profile_spikes (0.5 mm, "
      "max_run 2, 1 mm gap) removed %zu spikes, %zu mixed pixels\n",
      cloud.size(), nan, r.spikes, r.mixed_pixels);
  // A smooth sphere: the filter must leave almost every point.
  EXPECT_LT(r.spikes + r.mixed_pixels, cloud.size() / 200);
}

// radiusOutlierRemoval writes PCL's filter out to report progress: the same points kept, and the
// progress reaches every point.
// The neighbour searches run on every core, in chunks: the kept points must still be PCL's, on a
// cloud of many chunks with far points among them.
TEST(StatisticalOutlier, KeepsWhatPclsFilterKeepsAndReportsEveryPoint) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(0.0f, 0.2f);
  SensorCloud cloud;
  cloud.passes = {"p"};
  cloud.profiles.resize(1);
  for (int i = 0; i < 20000; ++i) {
    const float far = i % 97 == 0 ? 3.0f : 1.0f;
    cloud.push({u(rng), u(rng), far * 0.05f * u(rng)}, 0);
  }
  auto pcl_cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : cloud.points) pcl_cloud->push_back({p.x(), p.y(), p.z()});
  for (const int mean_k : {1, 8, 20}) {
    StatisticalOutlierOptions options;
    options.mean_k = mean_k;
    options.stddev_mul = 1.0;
    std::uint64_t done = 0, total = 0;
    const OutlierRemovalResult r = statisticalOutlierRemoval(
        cloud, options, [&](std::uint64_t d, std::uint64_t t, const char*) {
          EXPECT_GE(d, done);
          done = d;
          total = t;
        });
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> filter;
    filter.setInputCloud(pcl_cloud);
    filter.setMeanK(mean_k);
    filter.setStddevMulThresh(options.stddev_mul);
    pcl::Indices kept;
    filter.filter(kept);
    ASSERT_EQ(r.cloud.size(), kept.size()) << mean_k;
    EXPECT_GT(r.points_removed, 100u) << mean_k;
    for (std::size_t i = 0; i < kept.size(); ++i)
      EXPECT_EQ(r.cloud.points[i], cloud.points[static_cast<std::size_t>(kept[i])]);
    EXPECT_EQ(done, cloud.size());
    EXPECT_EQ(total, cloud.size());
  }
}

TEST(RadiusOutlier, KeepsWhatPclsFilterKeepsAndReportsEveryPoint) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 0.05f);
  SensorCloud cloud;
  cloud.passes = {"p"};
  cloud.profiles.resize(1);
  for (int i = 0; i < 3000; ++i) cloud.push({u(rng), u(rng), 0.1f * u(rng)}, 0);
  auto pcl_cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : cloud.points) pcl_cloud->push_back({p.x(), p.y(), p.z()});
  for (const int min_neighbours : {1, 3, 6}) {
    RadiusOutlierOptions options;
    options.radius_m = 0.002;
    options.min_neighbours = min_neighbours;
    std::uint64_t done = 0, total = 0;
    const OutlierRemovalResult r =
        radiusOutlierRemoval(cloud, options, [&](std::uint64_t d, std::uint64_t t, const char*) {
          done = d;
          total = t;
        });
    pcl::RadiusOutlierRemoval<pcl::PointXYZ> filter;
    filter.setInputCloud(pcl_cloud);
    filter.setRadiusSearch(options.radius_m);
    filter.setMinNeighborsInRadius(min_neighbours);
    pcl::Indices kept;
    filter.filter(kept);
    ASSERT_EQ(r.cloud.size(), kept.size()) << min_neighbours;
    if (min_neighbours == 6) {
      EXPECT_GT(r.points_removed, 0u);
    }
    for (std::size_t i = 0; i < kept.size(); ++i)
      EXPECT_EQ(r.cloud.points[i], cloud.points[static_cast<std::size_t>(kept[i])]);
    EXPECT_EQ(done, cloud.size());
    EXPECT_EQ(total, cloud.size());
  }
}

}  // namespace
}  // namespace cellmap
