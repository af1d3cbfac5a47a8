#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "pipeline/core/error.hpp"
#include "stages/localization/model.hpp"
#include "stages/localization/scene_prep.hpp"
#include "tests/stages/localization/localization_test_meshes.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

/// The L-shaped part resting on a 0.6 m square table (z = 0) with clutter far from it.
struct TableScene {
  TriangleModel mesh;
  Pose T_world_part = Pose::Identity();
  std::vector<Eigen::Vector3d> part, table, clutter;

  [[nodiscard]] std::vector<Eigen::Vector3d> all() const {
    std::vector<Eigen::Vector3d> points = table;
    points.insert(points.end(), part.begin(), part.end());
    points.insert(points.end(), clutter.begin(), clutter.end());
    return points;
  }
};

TableScene tableScene(const test::TempDir& dir) {
  TableScene s;
  const auto path = dir / "l_shape.stl";
  test::writeAsciiStl(path, test::lShapeTriangles());
  s.mesh = loadModel(path);
  s.T_world_part.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).matrix();
  s.T_world_part.translation() = Eigen::Vector3d(0.05, -0.08, 0.0);
  const Eigen::Vector3d ray = s.T_world_part.linear().transpose() * Eigen::Vector3d(0.3, 0.4, -1);
  for (const Eigen::Vector3d& p :
       sampleSurface(s.mesh, {0.0015, test::kSeed, std::vector<Eigen::Vector3d>{ray}}).points)
    s.part.push_back(s.T_world_part * p);
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> across(-0.3, 0.3), up(0.01, 0.2);
  std::normal_distribution<double> noise(0.0, 0.0002);
  for (int i = 0; i < 8000; ++i) s.table.emplace_back(across(rng), across(rng), noise(rng));
  for (int i = 0; i < 300; ++i) {
    Eigen::Vector3d p(across(rng), across(rng), up(rng));
    if ((p.head<2>() - s.T_world_part.translation().head<2>()).norm() > 0.2) s.clutter.push_back(p);
  }
  return s;
}

TEST(ScenePrep, CropKeepsThePartAndDropsFarPoints) {
  const test::TempDir dir;
  const TableScene s = tableScene(dir);
  ScenePrepOptions options;
  options.T_world_part = s.T_world_part;
  options.part_box = partBox(s.mesh);
  options.margin_m = 0.02;
  options.remove_plane = false;
  const PreparedScene prepared = prepareScene(s.all(), options);
  EXPECT_EQ(prepared.points_in, s.all().size());
  EXPECT_EQ(prepared.points_out, prepared.points.size());
  EXPECT_EQ(prepared.points_after_crop, prepared.points.size());
  // Every part point is kept, no clutter point, and only the table under the grown box.
  std::size_t part_kept = 0;
  for (const Eigen::Vector3d& p : s.part)
    for (const Eigen::Vector3d& q : prepared.points)
      if ((p - q).norm() == 0.0) {
        ++part_kept;
        break;
      }
  EXPECT_EQ(part_kept, s.part.size());
  for (const Eigen::Vector3d& q : prepared.points)
    EXPECT_LT((q - s.T_world_part * Eigen::Vector3d(0.04, 0.025, 0.015)).norm(), 0.1);
  EXPECT_LT(prepared.points.size(), s.part.size() + s.table.size() / 10);
  EXPECT_FALSE(prepared.plane);
}

TEST(ScenePrep, PlaneRemovalRemovesTheSupportPlane) {
  const test::TempDir dir;
  const TableScene s = tableScene(dir);
  for (const bool with_axis : {false, true}) {
    ScenePrepOptions options;
    options.remove_plane = true;
    if (with_axis) options.up_axis = Eigen::Vector3d::UnitZ();
    options.plane_distance_m = 0.002;
    const PreparedScene prepared = prepareScene(s.all(), options);
    ASSERT_TRUE(prepared.plane) << "with_axis " << with_axis;
    EXPECT_NEAR(std::abs(prepared.plane->z()), 1.0, 1e-3);
    EXPECT_NEAR(prepared.plane->w(), 0.0, 5e-4);
    // The table is gone; the part (minus its points within 2 mm of the table) and clutter stay.
    EXPECT_GE(prepared.plane_points_removed, s.table.size() * 99 / 100);
    EXPECT_EQ(prepared.points_in - prepared.plane_points_removed, prepared.points_out);
    std::size_t table_left = 0;
    for (const Eigen::Vector3d& q : prepared.points)
      if (std::abs(q.z()) < 0.001) ++table_left;
    EXPECT_LT(table_left, s.table.size() / 100);
    EXPECT_GE(prepared.points_out, s.part.size() * 9 / 10 + s.clutter.size());
  }
}

TEST(ScenePrep, SmallPlaneIsKeptAndVoxelsDownsample) {
  const test::TempDir dir;
  const TableScene s = tableScene(dir);
  ScenePrepOptions options;
  options.min_plane_fraction = 0.99;  // the table holds ~90 % of the points
  options.voxel_m = 0.01;
  const PreparedScene prepared = prepareScene(s.all(), options);
  EXPECT_FALSE(prepared.plane);
  EXPECT_EQ(prepared.plane_points_removed, 0U);
  EXPECT_LT(prepared.points_out, prepared.points_in / 2);
  EXPECT_GT(prepared.points_out, 3000U);  // 60 x 60 table voxels at least
}

/// A flat-topped part seen from above in a tight crop: its top face (z = 40 mm) holds more points
/// than the table (z = 0) around it.
struct FlatTopScene {
  std::vector<Eigen::Vector3d> top, table;
  [[nodiscard]] std::vector<Eigen::Vector3d> all() const {
    std::vector<Eigen::Vector3d> points = table;
    points.insert(points.end(), top.begin(), top.end());
    return points;
  }
};

FlatTopScene flatTopScene() {
  FlatTopScene s;
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> x(-0.08, 0.08), y(-0.06, 0.06);
  std::normal_distribution<double> noise(0.0, 0.0003);
  while (s.top.size() < 3000) {
    const Eigen::Vector3d p(x(rng), y(rng), 0.04 + noise(rng));
    if (std::abs(p.x()) < 0.055 && std::abs(p.y()) < 0.03) s.top.push_back(p);
  }
  while (s.table.size() < 1500) {
    const Eigen::Vector3d p(x(rng), y(rng), noise(rng));
    if (std::abs(p.x()) > 0.06 || std::abs(p.y()) > 0.035) s.table.push_back(p);
  }
  return s;
}

// Planes within 5 mm and 10 deg of horizontal holding a tenth of the points.
ScenePrepOptions flatTopOptions() {
  ScenePrepOptions options;
  options.up_axis = Eigen::Vector3d::UnitZ();
  options.plane_distance_m = 0.005;
  options.min_plane_fraction = 0.1;
  return options;
}

TEST(ScenePrep, AKnownPlaneIsRemovedWhereTheLargestPlaneIsThePartsFace) {
  const FlatTopScene s = flatTopScene();
  const std::vector<Eigen::Vector3d> points = s.all();
  ScenePrepOptions options = flatTopOptions();

  // RANSAC alone takes the part's top for the support plane and removes it.
  const PreparedScene fitted = prepareScene(points, options);
  ASSERT_TRUE(fitted.plane);
  EXPECT_NEAR(std::abs(fitted.plane->w()), 0.04, 0.002);
  EXPECT_EQ(fitted.plane_points_removed, s.top.size());

  // Given the table's plane (e.g. from a larger region), only the table goes.
  options.known_plane = Eigen::Vector4d(0.0, 0.0, 1.0, 0.0);
  const PreparedScene known = prepareScene(points, options);
  ASSERT_TRUE(known.plane);
  EXPECT_EQ(*known.plane, *options.known_plane);
  EXPECT_EQ(known.plane_points_removed, s.table.size());
  EXPECT_EQ(known.points_out, s.top.size());
  for (const Eigen::Vector3d& p : known.points) EXPECT_NEAR(p.z(), 0.04, 0.002);

  // remove_plane: false keeps it, known or not.
  options.remove_plane = false;
  EXPECT_EQ(prepareScene(points, options).points_out, points.size());
}

TEST(ScenePrep, OfSeveralPlaneCandidatesTheLowestIsTheSupport) {
  const FlatTopScene s = flatTopScene();
  ASSERT_GT(s.top.size(), s.table.size());  // the part's top is the largest plane
  const std::vector<Eigen::Vector3d> points = s.all();
  ScenePrepOptions options = flatTopOptions();
  options.plane_candidates = 3;
  const PreparedScene prepared = prepareScene(points, options);
  ASSERT_TRUE(prepared.plane);
  EXPECT_NEAR(prepared.plane->w(), 0.0, 0.002);  // z = 0, the normal turned up
  EXPECT_GT(prepared.plane->z(), 0.99);
  EXPECT_EQ(prepared.plane_points_removed, s.table.size());
  EXPECT_EQ(prepared.points_out, s.top.size());
  for (const Eigen::Vector3d& p : prepared.points) EXPECT_NEAR(p.z(), 0.04, 0.002);

  // The table alone: the one candidate there is, taken.
  const PreparedScene table_only = prepareScene(s.table, options);
  EXPECT_EQ(table_only.plane_points_removed, s.table.size());
}

TEST(ScenePrep, InvalidOptionsNameTheKey) {
  const auto expectKey = [](const ScenePrepOptions& options, const std::string& key) {
    try {
      options.validate();
      FAIL() << "expected a ConfigError for " << key;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.where().key, key) << e.what();
    }
  };
  ScenePrepOptions o;
  o.margin_m = -0.01;
  expectKey(o, "crop_margin");
  o = {};
  o.plane_distance_m = 0.0;
  expectKey(o, "plane_distance");
  o = {};
  o.min_plane_fraction = 1.5;
  expectKey(o, "min_plane_fraction");
  o = {};
  o.voxel_m = std::numeric_limits<double>::quiet_NaN();
  expectKey(o, "voxel");
  o = {};
  o.plane_candidates = 0;
  expectKey(o, "plane_candidates");
  o = {};
  o.T_world_part = Pose::Identity();  // no box
  expectKey(o, "crop_box");
  o = {};
  o.known_plane = Eigen::Vector4d(0.0, 0.0, 2.0, 0.0);  // not a unit normal
  expectKey(o, "known_plane");
  EXPECT_THROW((void)prepareScene({{0, 0, std::numeric_limits<double>::infinity()}}, {}),
               InputError);
}

}  // namespace
}  // namespace cellmap
