// The line-laser sensor's geometry: points on a plane, the measuring range, occlusion shadows of
// the laser and of the camera, grazing dropouts and outliers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "tests/support/test_support.hpp"
#include "tests/tools/simulator/sim_fixtures.hpp"
#include "tools/simulator/line_laser_sensor.hpp"
#include "tools/simulator/scene.hpp"

namespace cellmap::sim {
namespace {

using Eigen::Vector3d;
using test::cuboid;
using test::lookingDown;
using test::smallSensor;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Scene sceneOf(const std::vector<TriangleMesh>& meshes) {
  Scene s;
  for (std::size_t i = 0; i < meshes.size(); ++i)
    s.addMesh("m" + std::to_string(i), meshes[i], Pose::Identity());
  s.commit();
  return s;
}

/// The profile's valid points in the world.
std::vector<Vector3d> worldPoints(const Profile& p, const Pose& T_world_sensor) {
  std::vector<Vector3d> out;
  for (const auto& q : p.points)
    if (std::isfinite(q.x())) out.push_back(T_world_sensor * q.cast<double>());
  return out;
}

TEST(LineLaserSensor, PointsOnAKnownPlaneLieOnItWithinTheNoise) {
  LineLaserConfig c = smallSensor();
  c.range_noise = 0.0002;
  const LineLaserSensor sensor(c);
  const Scene scene = sceneOf({makeFloor(3.0)});
  const Pose T = lookingDown({0.05, -0.02, 0.33});
  std::mt19937 rng(cellmap::test::kSeed);
  const Profile p = sensor.scan(scene, T, rng);
  ASSERT_EQ(p.points.size(), c.points_per_profile);
  EXPECT_EQ(p.valid, c.points_per_profile)
      << "a plane inside the range at normal incidence: every ray returns";
  EXPECT_EQ(p.outliers, 0u);
  double sum_sq = 0;
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    const Eigen::Vector3f& q = p.points[i];
    EXPECT_EQ(q.y(), 0.0f) << "points lie in the laser plane";
    const Vector3d w = T * q.cast<double>();
    // Range noise is along the ray: 5 sigma along it is at most 5 sigma in z here.
    EXPECT_LT(std::abs(w.z()), 5 * c.range_noise) << "ray " << i;
    sum_sq += w.z() * w.z();
    // The line: rays evenly spaced at the standoff, so x/z is known for each ray.
    const double x_at_standoff =
        c.field_width * (static_cast<double>(i) / (c.points_per_profile - 1) - 0.5);
    EXPECT_NEAR(q.x() / q.z(), x_at_standoff / c.standoff, 1e-5);
  }
  const double rms = std::sqrt(sum_sq / static_cast<double>(p.points.size()));
  EXPECT_NEAR(rms, c.range_noise, 0.25 * c.range_noise) << "the noise has the configured sigma";
}

TEST(LineLaserSensor, NothingOutsideTheMeasuringRange) {
  const LineLaserConfig c = smallSensor();  // 0.2 … 0.5 m
  const LineLaserSensor sensor(c);
  const Scene scene = sceneOf({makeFloor(3.0)});
  std::mt19937 rng(cellmap::test::kSeed);
  EXPECT_EQ(sensor.scan(scene, lookingDown({0, 0, 0.15}), rng).valid, 0u) << "too near";
  EXPECT_EQ(sensor.scan(scene, lookingDown({0, 0, 0.55}), rng).valid, 0u) << "too far";
  EXPECT_EQ(sensor.scan(scene, lookingDown({0, 0, 0.45}), rng).valid, c.points_per_profile);
}

// A step across the laser line: a 100 mm block at x >= 0, the emitter above the block at
// x = 0.1. The floor just in front of the step (x from -33 mm to 0) is in the laser's shadow.
TEST(LineLaserSensor, LaserShadowBehindAStep) {
  const LineLaserSensor sensor(smallSensor());
  const Scene scene = sceneOf({makeFloor(3.0), cuboid({0.0, -0.2, 0.0}, {0.3, 0.2, 0.1})});
  const Pose T = lookingDown({0.1, 0.0, 0.4});
  std::mt19937 rng(cellmap::test::kSeed);
  const Profile p = sensor.scan(scene, T, rng);
  const double shadow_start =
      -0.1 * 0.1 / (0.4 - 0.1);  // where the ray past the block's edge lands
  std::size_t on_floor_lit = 0, on_block = 0, in_shadow = 0;
  double last_floor_x = -1.0, first_block_x = 1.0;
  for (const auto& w : worldPoints(p, T)) {
    if (w.z() > 0.05) {
      EXPECT_NEAR(w.z(), 0.1, 1e-5);
      EXPECT_GE(w.x(), -1e-5);
      first_block_x = std::min(first_block_x, w.x());
      ++on_block;
    } else {
      EXPECT_NEAR(w.z(), 0.0, 1e-5);
      if (w.x() > shadow_start + 1e-4) ++in_shadow;
      if (w.x() < shadow_start - 0.01) ++on_floor_lit;
      last_floor_x = std::max(last_floor_x, w.x());
    }
  }
  EXPECT_EQ(in_shadow, 0u) << "no floor point where the block hides it from the laser";
  EXPECT_GT(on_floor_lit, 20u) << "the floor before the shadow is seen";
  EXPECT_GT(on_block, 100u) << "the top of the block is seen";
  // The gap in the surface is exactly the shadow: the floor is seen up to its start (rays are
  // ~1.1 mm apart there) and the block from its edge on.
  EXPECT_NEAR(last_floor_x, shadow_start, 0.0025);
  EXPECT_NEAR(first_block_x, 0.0, 0.002);
}

// A step along the laser line, 20 mm beside it: on the camera's side it hides the lit floor from
// the camera (no points at all); on the other side the camera sees past it (all points).
TEST(LineLaserSensor, CameraShadowOnlyOnTheCameraSide) {
  const LineLaserConfig c = smallSensor();
  const LineLaserSensor sensor(c);
  const Pose T = lookingDown({0.0, 0.0, 0.4});
  const double camera_side = (T * c.cameraPosition()).y() > 0 ? 1.0 : -1.0;
  auto scanWithBlockOn = [&](double side) {
    const double y0 = side * 0.02, y1 = side * 0.3;
    const Scene scene = sceneOf(
        {makeFloor(3.0), cuboid({-1.0, std::min(y0, y1), 0.0}, {1.0, std::max(y0, y1), 0.1})});
    std::mt19937 rng(cellmap::test::kSeed);
    return sensor.scan(scene, T, rng);
  };
  const Profile hidden = scanWithBlockOn(camera_side);
  EXPECT_EQ(hidden.valid, 0u) << "the laser lights the floor but the camera cannot see it";
  const Profile seen = scanWithBlockOn(-camera_side);
  EXPECT_EQ(seen.valid, c.points_per_profile);
  for (const auto& w : worldPoints(seen, T)) EXPECT_NEAR(w.z(), 0.0, 1e-5);
}

TEST(LineLaserSensor, DropoutsAtGrazingIncidence) {
  const LineLaserConfig c = smallSensor();
  const LineLaserSensor sensor(c);
  auto validOnPlaneTiltedBy = [&](double tilt) {
    // A plane through (0, 0, 0) tilted about world x: the line along x keeps the range constant.
    Pose T_world_plane = Pose::Identity();
    T_world_plane.linear() = Eigen::AngleAxisd(tilt, Vector3d::UnitX()).toRotationMatrix();
    Scene scene;
    scene.addMesh("plane", makeFloor(3.0), T_world_plane);
    scene.commit();
    std::mt19937 rng(cellmap::test::kSeed);
    return sensor.scan(scene, lookingDown({0, 0, 0.35}), rng);
  };
  EXPECT_EQ(validOnPlaneTiltedBy(30 * kDeg).valid, c.points_per_profile);
  const Profile steep = validOnPlaneTiltedBy(80 * kDeg);
  EXPECT_LT(steep.valid, c.points_per_profile / 2);
  EXPECT_GT(steep.dropouts, 0u);
  EXPECT_EQ(steep.valid + steep.dropouts, c.points_per_profile);
}

TEST(LineLaserSensor, OutliersAtTheConfiguredRateWithinTheRange) {
  LineLaserConfig c = smallSensor();
  c.outlier_rate = 0.05;
  c.points_per_profile = 2000;
  const LineLaserSensor sensor(c);
  const Scene scene = sceneOf({makeFloor(3.0)});
  std::mt19937 rng(cellmap::test::kSeed);
  const Profile p = sensor.scan(scene, lookingDown({0, 0, 0.35}), rng);
  EXPECT_NEAR(static_cast<double>(p.outliers), 0.05 * 2000, 30.0);
  std::size_t off_plane = 0;
  for (const auto& q : p.points) {
    ASSERT_TRUE(std::isfinite(q.z()));
    EXPECT_GE(q.z(), c.nearZ() - 1e-6);
    EXPECT_LE(q.z(), c.farZ() + 1e-6);
    off_plane += std::abs(q.z() - 0.35) > 1e-4 ? 1 : 0;
  }
  // Noiseless: a point off the plane is an outlier, and few outliers land on the plane by chance.
  EXPECT_LE(off_plane, p.outliers);
  EXPECT_GE(off_plane + 5, p.outliers);
}

TEST(LineLaserSensor, SameSeedSameProfile) {
  LineLaserConfig c = smallSensor();
  c.range_noise = 0.0003;
  c.outlier_rate = 0.02;
  const LineLaserSensor sensor(c);
  const Scene scene = sceneOf({makeFloor(3.0), cuboid({0.0, -0.2, 0.0}, {0.3, 0.2, 0.1})});
  const Pose T = lookingDown({0.1, 0.0, 0.4});
  std::mt19937 a(7), b(7), d(8);
  const Profile pa = sensor.scan(scene, T, a), pb = sensor.scan(scene, T, b),
                pd = sensor.scan(scene, T, d);
  ASSERT_EQ(pa.points.size(), pb.points.size());
  bool differs = false;
  for (std::size_t i = 0; i < pa.points.size(); ++i) {
    const bool fa = std::isfinite(pa.points[i].z()), fb = std::isfinite(pb.points[i].z());
    ASSERT_EQ(fa, fb);
    if (fa) {
      EXPECT_EQ(pa.points[i], pb.points[i]);
    }
    const bool fd = std::isfinite(pd.points[i].z());
    differs = differs || fa != fd || (fa && pa.points[i] != pd.points[i]);
  }
  EXPECT_TRUE(differs) << "another seed gives other noise";
}

TEST(LineLaserSensor, BadConfigNamesTheKey) {
  LineLaserConfig c = smallSensor();
  c.measuring_range = -1;
  try {
    c.validate("sensor");
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().key, "sensor.measuring_range");
  }
}

}  // namespace
}  // namespace cellmap::sim
