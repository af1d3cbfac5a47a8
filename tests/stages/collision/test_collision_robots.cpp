// The Multimap's safety property over real-robot states (tests/stages/collision/
// robot_workloads.hpp: cellmap_arm, and the KUKA KR 16-2 and ABB IRB 2400 where
// ../shared/data/robots is present): arm states sampled around the part and the IK path sweep of
// both test cases, on the box_on_pallet map built here and on the OctoMap sample maps beside the
// checkout (the states placed at random there). On every map our verdict is FCL's; every state
// colliding in the source collides in every Multimap (zero misses); with the innermost area at the
// source's resolution every false collision comes from an obstacle outside it, and every shape
// lying inside it gets the source's verdict.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "pipeline/process_path_io.hpp"
#include "stages/collision/fcl_reference.hpp"
#include "stages/collision/octree_collider.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/multimap/multimap.hpp"
#include "stages/multimap/path_through_map.hpp"
#include "tests/stages/collision/collision_test_maps.hpp"
#include "tests/stages/collision/robot_workloads.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::collision {
namespace {

multimap::MultimapConfig parametrization(std::vector<double> radii, double min_voxel,
                                         double max_voxel) {
  multimap::MultimapConfig c;
  c.radii_m = std::move(radii);
  c.min_voxel_m = min_voxel;
  c.max_voxel_m = max_voxel;
  return c;
}

using test::Workload;

struct Verdicts {
  std::vector<bool> ours;
  std::vector<Voxel> voxels;  ///< ours: the obstacle found
  std::size_t disagreements = 0;
  std::string first_disagreement;
};

/// Ours and FCL (shape by shape, stopping at the first hit) on every state; geometries made once.
Verdicts verdicts(const octomap::OcTree& tree, const Workload& w,
                  const std::vector<PreparedGeometry>& prepared) {
  const OctreeCollider ours(tree);
  const FclOctree fcl(tree);
  std::vector<FclShape> fcl_shapes(w.shapes.begin(), w.shapes.end());
  Verdicts v;
  std::vector<PlacedShape> placed;
  for (std::size_t i = 0; i < w.poses.size(); ++i) {
    placed.clear();
    for (std::size_t k = 0; k < prepared.size(); ++k)
      placed.push_back(place(prepared[k], w.poses[i][k]));
    const CollisionResult r = ours.collides(placed);
    bool reference = false;
    for (std::size_t k = 0; k < fcl_shapes.size() && !reference; ++k) {
      fcl_shapes[k].setPose(w.poses[i][k]);
      reference = fcl.collides(fcl_shapes[k]);
    }
    v.ours.push_back(r.collides);
    v.voxels.push_back(r.voxel);
    if (r.collides != reference && v.disagreements++ == 0)
      v.first_disagreement = "state " + std::to_string(i) + ": ours " + std::to_string(r.collides) +
                             ", FCL " + std::to_string(reference);
  }
  return v;
}

double distanceToPath(const ProcessPath& path, const Eigen::Vector3d& p) {
  double best = (p - path.waypoints.front().position).norm();
  for (std::size_t i = 0; i < path.segments(); ++i) {
    const Eigen::Vector3d a = path.waypoints[i].position, ab = path.waypoints[i + 1].position - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-30), 0.0, 1.0);
    best = std::min(best, (p - a - t * ab).norm());
  }
  return best;
}

/// Whether the placed shape's bounding box lies inside the capsules of `radius_m` about the path
/// (every corner within radius of one segment: per segment, as each capsule is convex).
bool insideTube(const PlacedShape& s, const ProcessPath& path, double radius_m) {
  for (std::size_t seg = 0; seg < std::max<std::size_t>(1, path.segments()); ++seg) {
    ProcessPath one;
    one.waypoints.assign(path.waypoints.begin() + static_cast<std::ptrdiff_t>(seg),
                         path.waypoints.begin() +
                             static_cast<std::ptrdiff_t>(std::min(seg + 2, path.waypoints.size())));
    bool inside = true;
    for (int c = 0; c < 8 && inside; ++c) {
      const Eigen::Vector3d corner(c & 1 ? s.aabb_max.x() : s.aabb_min.x(),
                                   c & 2 ? s.aabb_max.y() : s.aabb_min.y(),
                                   c & 4 ? s.aabb_max.z() : s.aabb_min.z());
      inside = distanceToPath(one, corner) <= radius_m;
    }
    if (inside) return true;
  }
  return false;
}

/// The checks on one source map, its path and states; `k` scales the paper's parametrizations
/// to the map's resolution.
void checkStates(const char* what, const octomap::OcTree& source, const ProcessPath& path,
                 const Workload& w, double k) {
  std::vector<PreparedGeometry> prepared;
  for (const Shape& s : w.shapes) prepared.push_back(prepare(s.geometry));
  const std::size_t n = w.poses.size();
  const Verdicts full = verdicts(source, w, prepared);
  EXPECT_EQ(full.disagreements, 0u) << what << " source: " << full.first_disagreement;
  const auto collisions =
      static_cast<std::size_t>(std::count(full.ours.begin(), full.ours.end(), true));
  std::printf("%s: %zu states, %zu collide in the source (%zu nodes)\n", what, n, collisions,
              source.size());
  EXPECT_GT(collisions, 0u) << what;
  EXPECT_LT(collisions, n) << what;
  const double res = source.getResolution();
  const std::pair<const char*, multimap::MultimapConfig> params[] = {
      {"M1", parametrization({0.07 * k, 0.14 * k, 0.25 * k}, 0.04 * k, 0.30 * k)},
      {"M2", parametrization({0.14 * k}, 0.04 * k, 0.30 * k)},
      {"M3", parametrization({0.10 * k, 0.25 * k}, 0.04 * k, 0.15 * k)},
      {"M1 full-res innermost", parametrization({0.07 * k, 0.14 * k, 0.25 * k}, res, 0.30 * k)},
      {"full-res tube 150 mm", parametrization({0.15 * k, 0.25 * k}, res, 0.30 * k)}};
  for (const auto& [name, config] : params) {
    const multimap::Multimap mm = multimap::build(source, path, config);
    const Verdicts v = verdicts(*mm.tree, w, prepared);
    EXPECT_EQ(v.disagreements, 0u) << what << " " << name << ": " << v.first_disagreement;
    std::size_t misses = 0, false_collisions = 0, false_inside = 0;
    for (std::size_t i = 0; i < n; ++i) {
      misses += full.ours[i] && !v.ours[i];
      if (!v.ours[i] || full.ours[i]) continue;
      ++false_collisions;
      const double h = v.voxels[i].size_m / 2;
      false_inside +=
          test::inInnermostArea(mm, v.voxels[i].center.array() - h, v.voxels[i].center.array() + h);
    }
    EXPECT_EQ(misses, 0u) << what << " " << name;
    const bool full_resolution = mm.plan.area_depths.front() >= 16;
    std::size_t inside_shapes = 0, inside_differ = 0;
    if (full_resolution) {
      EXPECT_EQ(false_inside, 0u) << what << " " << name;
      // Every shape inside the innermost area on its own: the source's verdict.
      const OctreeCollider on_source(source), on_multimap(*mm.tree);
      const double radius = config.radii_m.front();
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < prepared.size(); ++k) {
          const std::vector<PlacedShape> shape{place(prepared[k], w.poses[i][k])};
          if (!insideTube(shape.front(), path, radius)) continue;
          ++inside_shapes;
          inside_differ +=
              on_source.collides(shape).collides != on_multimap.collides(shape).collides;
        }
      EXPECT_EQ(inside_differ, 0u) << what << " " << name;
      // The 150 mm tube holds the torch of every path-sweep state: the check is not vacuous.
      if (config.radii_m.front() >= 0.15 * k) {
        EXPECT_GT(inside_shapes, 0u) << what << " " << name;
      }
    }
    std::printf(
        "  %-22s innermost depth %d, %zu nodes: %zu collide, misses %zu, false %zu (%zu "
        "from obstacles in the innermost area); %zu shapes inside it, %zu differ\n",
        name, mm.plan.area_depths.front(), mm.tree->size(),
        static_cast<std::size_t>(std::count(v.ours.begin(), v.ours.end(), true)), misses,
        false_collisions, false_inside, inside_shapes, inside_differ);
  }
}

class RobotStates : public ::testing::TestWithParam<const char*> {
 protected:
  static void SetUpTestSuite() {
    // The box, the pallet and the floor around them, where the arms reach.
    source_ = test::boxOnPalletMap(cellmap::test::sourceDir(), Eigen::Vector3d(-0.6, -0.6, -0.05),
                                   Eigen::Vector3d(0.6, 0.5, 0.8))
                  .release();
  }
  static void TearDownTestSuite() { delete source_; }
  static octomap::OcTree* source_;
};
octomap::OcTree* RobotStates::source_ = nullptr;

const std::filesystem::path kPaths = cellmap::test::sourceDir() / "datasets/box_on_pallet/paths";

/// `n` arm states with the TCP around both test cases' paths (grown by 0.25 m).
test::Sampled statesAroundBothCases(const robot::RobotModel& robot, unsigned seed, std::size_t n) {
  const ProcessPath cases[] = {readProcessPath(kPaths / "case1_edge_world.yaml"),
                               readProcessPath(kPaths / "case2_into_box_world.yaml")};
  Eigen::Vector3d min, max;
  test::boxAroundPaths({cases[0], cases[1]}, 0.25, min, max);
  std::mt19937 rng(seed);
  return test::armStatesAround(robot, rng, min, max, n);
}

TEST_P(RobotStates, NoMissesAndFclVerdictsOnBoxOnPalletAndItsMultimaps) {
  const cellmap::test::TempDir dir;
  const auto robot = test::cellRobot(GetParam(), dir.path());
  if (!robot) GTEST_SKIP() << "../shared/data/robots/" << GetParam() << " is absent";
  const ProcessPath cases[] = {readProcessPath(kPaths / "case1_edge_world.yaml"),
                               readProcessPath(kPaths / "case2_into_box_world.yaml")};
  // The mesh robots' exact hull tests are slow in our engine (see the benchmark): fewer states.
  const std::size_t n = std::string(GetParam()) == "cellmap_arm" ? 2000 : 1000;
  const test::Sampled arm = statesAroundBothCases(*robot, cellmap::test::kSeed, n);
  ASSERT_EQ(arm.q.size(), n);
  const Workload arm_states = test::workload("arm states", *robot, arm.q);
  for (std::size_t c = 0; c < 2; ++c) {
    const std::string name = std::string(GetParam()) + " case " + std::to_string(c + 1);
    checkStates((name + " arm states").c_str(), *source_, cases[c], arm_states, 1.0);
    const test::Sweep sweep = test::sweepAlong(*robot, test::toolPosesAlong(cases[c], 0.002));
    EXPECT_EQ(sweep.unreachable, 0u) << name;
    ASSERT_FALSE(sweep.q.empty());
    checkStates((name + " path sweep").c_str(), *source_, cases[c],
                test::workload("path sweep", *robot, sweep.q), 1.0);
  }
}

// Conservative at contact (issue 15): arm states bisected to the contact boundary on the real
// map, both FCL's boundary and ours, then moved 1e-12, 1e-9 and 1e-6 m in and out: wherever FCL
// says colliding, ours says colliding; a clearance at or below the contact tolerance comes with a
// collision.
TEST_P(RobotStates, AtTheContactBoundaryNeverFreerThanFcl) {
  const cellmap::test::TempDir dir;
  const auto robot = test::cellRobot(GetParam(), dir.path());
  if (!robot) GTEST_SKIP() << "../shared/data/robots/" << GetParam() << " is absent";
  const test::Sampled arm = statesAroundBothCases(*robot, cellmap::test::kSeed + 15, 200);
  const OctreeCollider ours(*source_);
  const FclOctree fcl(*source_);
  const Workload shapes = test::workload("shapes", *robot, {arm.q.front()});
  std::vector<PreparedGeometry> prepared;
  for (const Shape& s : shapes.shapes) prepared.push_back(prepare(s.geometry));
  std::vector<FclShape> fcl_shapes(shapes.shapes.begin(), shapes.shapes.end());
  const auto oursCollides = [&](const robot::JointVector& q) {
    std::vector<PlacedShape> placed;
    const auto poses = test::statePoses(*robot, q);
    for (std::size_t k = 0; k < prepared.size(); ++k)
      placed.push_back(place(prepared[k], poses[k]));
    return ours.collides(placed).collides;
  };
  const auto fclCollides = [&](const robot::JointVector& q) {
    const auto poses = test::statePoses(*robot, q);
    for (std::size_t k = 0; k < fcl_shapes.size(); ++k) {
      fcl_shapes[k].setPose(poses[k]);
      if (fcl.collides(fcl_shapes[k])) return true;
    }
    return false;
  };
  std::vector<robot::JointVector> free, hit;
  for (const auto& q : arm.q) (fclCollides(q) ? hit : free).push_back(q);
  ASSERT_FALSE(free.empty());
  ASSERT_FALSE(hit.empty());
  std::size_t clearance_without_hit = 0;
  const std::size_t pairs = std::min<std::size_t>(20, std::min(free.size(), hit.size()));
  const test::ContactComparison c = test::compareAtContact(
      *robot, free, hit, pairs, fclCollides, oursCollides,
      [&](const robot::JointVector& q, bool collides) {
        if (collides) return;
        for (const Shape& s : test::stateShapes(*robot, q)) {
          const ClearanceResult r = ours.clearance(s, 1e-6);
          clearance_without_hit += r.found && r.distance_m <= kContactToleranceM;
        }
      });
  EXPECT_EQ(c.reference_only, 0u) << "states FCL calls colliding and ours free";
  EXPECT_EQ(clearance_without_hit, 0u) << "shapes within the tolerance of the map, yet free";
  std::printf(
      "%s: %zu states at %zu contact boundaries (2 x %zu pairs); FCL only %zu, ours only "
      "%zu\n",
      GetParam(), c.states, 2 * pairs, pairs, c.reference_only, c.ours_only);
}

INSTANTIATE_TEST_SUITE_P(Robots, RobotStates,
                         ::testing::Values("cellmap_arm", "kuka_kr16_2", "abb_irb2400"),
                         [](const auto& info) { return std::string(info.param).substr(0, 4); });

/// cellmap_arm's arm states (around box_on_pallet's part) carried onto the OctoMap sample maps:
/// the part's box centred on a random occupied point near the map's path, turned by a random yaw.
class RealMapRobotStates : public ::testing::TestWithParam<const char*> {};

TEST_P(RealMapRobotStates, NoMissesAndFclVerdictsInItsMultimaps) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "octomaps");
  const auto source = readOctree(data / GetParam());
  const double k = source->getResolution() / 0.0032;
  const ProcessPath path = multimap::pathThroughOccupiedSpace(*source, 4);
  ASSERT_EQ(path.waypoints.size(), 4u);
  const cellmap::test::TempDir dir;
  const auto robot = test::cellRobot("cellmap_arm", dir.path());
  const ProcessPath box_case = readProcessPath(kPaths / "case1_edge_world.yaml");
  Eigen::Vector3d min, max;
  test::boxAroundPaths({box_case}, 0.25, min, max);
  std::mt19937 rng(cellmap::test::kSeed);
  const test::Sampled arm = test::armStatesAround(*robot, rng, min, max, 2000);
  std::uniform_int_distribution<std::size_t> waypoint(0, path.waypoints.size() - 1);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  Workload states = test::workload("arm states", *robot, arm.q);
  Pose T_map_cell = Pose::Identity();
  for (std::size_t i = 0; i < arm.q.size(); ++i) {
    // A new placement every 100 states.
    if (i % 100 == 0) {
      T_map_cell = Eigen::Translation3d(path.waypoints[waypoint(rng)].position) *
                   Eigen::AngleAxisd(yaw(rng), Eigen::Vector3d::UnitZ()) *
                   Eigen::Translation3d(-0.5 * (min + max));
    }
    for (Pose& pose : states.poses[i]) pose = T_map_cell * pose;
  }
  checkStates(GetParam(), *source, path, states, k);
}

INSTANTIATE_TEST_SUITE_P(Octomaps, RealMapRobotStates,
                         ::testing::Values("geb079.bt", "fr_078_tidyup.bt"),
                         [](const auto& info) { return std::string(info.param).substr(0, 6); });

}  // namespace
}  // namespace cellmap::collision
