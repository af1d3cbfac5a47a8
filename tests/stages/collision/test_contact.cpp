// Conservative at contact (issue 15): a shape within the contact tolerance of an occupied voxel
// collides, and so do two links within the self-contact tolerance of each other — for every
// shape of the shipped arm and of the real KUKA KR 16-2 and ABB IRB 2400 (../shared/data, where
// present), in every orientation tried, touching face to face and corner to vertex. Where FCL
// says colliding, cellmap says colliding too; a clearance at or below the tolerance comes with a
// collision. (On robot states bisected to the contact boundary of the real map:
// test_collision_robots.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "stages/collision/fcl_reference.hpp"
#include "stages/collision/octree_collider.hpp"
#include "stages/robot/self_collision.hpp"
#include "tests/stages/collision/robot_workloads.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::collision {
namespace {

/// Every link and tool shape of the robots present (cellmap_arm always), with its robot's name.
std::vector<std::pair<std::string, Shape>> robotShapes(const std::filesystem::path& folder) {
  std::vector<std::pair<std::string, Shape>> out;
  for (const char* name : {"cellmap_arm", "kuka_kr16_2", "abb_irb2400"}) {
    const auto robot = test::cellRobot(name, folder);
    if (!robot) continue;
    for (const auto& link : robot->links())
      for (const auto& shape : link.shapes)
        out.emplace_back(std::string(name) + " " + link.name, Shape{shape.geometry, {}});
  }
  return out;
}

/// The point of the shape placed at T that lies farthest in direction u (unit).
Eigen::Vector3d supportPoint(const Geometry& g, const Eigen::Isometry3d& T,
                             const Eigen::Vector3d& u) {
  if (const auto* s = std::get_if<Sphere>(&g)) return T.translation() + s->radius * u;
  if (const auto* c = std::get_if<Capsule>(&g)) {
    const Eigen::Vector3d a = T * Eigen::Vector3d(0, 0, -c->length / 2);
    const Eigen::Vector3d b = T * Eigen::Vector3d(0, 0, c->length / 2);
    return (a.dot(u) >= b.dot(u) ? a : b) + c->radius * u;
  }
  std::vector<Eigen::Vector3d> vertices;
  if (const auto* b = std::get_if<Box>(&g)) {
    for (int i = 0; i < 8; ++i)
      vertices.push_back(Eigen::Vector3d(i & 1 ? 0.5 : -0.5, i & 2 ? 0.5 : -0.5, i & 4 ? 0.5 : -0.5)
                             .cwiseProduct(b->size));
  } else {
    vertices = std::get<ConvexHull>(g).vertices;
  }
  Eigen::Vector3d best = T * vertices.front();
  for (const auto& v : vertices)
    if ((T * v).dot(u) > best.dot(u)) best = T * v;
  return best;
}

/// A pose of the geometry, turned by `R`, that puts its farthest point in direction -u at `at`:
/// then the shape lies beyond the plane through `at` normal to u, touching it there.
Eigen::Isometry3d touchingAt(const Geometry& g, const Eigen::Matrix3d& R, const Eigen::Vector3d& u,
                             const Eigen::Vector3d& at) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = at - supportPoint(g, T, -u);
  return T;
}

/// One occupied 0.2 m voxel, the cube [0, 0.2]^3, and the ways to touch it: along +x onto its
/// face (the shape's nearest point projects onto the face's middle), and at the corner that lies
/// farthest in a random direction with every component non-zero.
struct OneVoxel {
  OneVoxel() : tree(0.2) {
    tree.updateNode(octomap::point3d(0.1f, 0.1f, 0.1f), true);
    tree.updateInnerOccupancy();
  }
  octomap::OcTree tree;
};

TEST(Contact, AShapeWithinTheToleranceOfAnOccupiedVoxelCollides) {
  const cellmap::test::TempDir dir;
  const auto shapes = robotShapes(dir.path());
  ASSERT_FALSE(shapes.empty());
  const OneVoxel voxel;
  const OctreeCollider ours(voxel.tree);
  const FclOctree fcl(voxel.tree);
  std::mt19937 rng(cellmap::test::kSeed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::size_t checks = 0, fcl_misses_at_contact = 0, fcl_misses_deep = 0;
  for (const auto& [name, shape] : shapes) {
    for (int trial = 0; trial < 6; ++trial) {
      const Eigen::Matrix3d R = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
      Eigen::Vector3d u(unit(rng), unit(rng), unit(rng));
      u = (u.array().abs() < 0.2).select(0.2 * u.array().sign(), u.array()).matrix().normalized();
      const bool face = trial % 2 == 0;
      const Eigen::Vector3d dir_out = face ? Eigen::Vector3d::UnitX() : u;
      // The cube's point farthest along dir_out: the middle of its +x face, or a corner.
      const Eigen::Vector3d contact =
          face ? Eigen::Vector3d(0.2, 0.1, 0.1)
               : Eigen::Vector3d(0.1, 0.1, 0.1) + 0.1 * dir_out.array().sign().matrix();
      for (const double gap :
           {-1e-6, -3e-7, -1e-9, -1e-12, 0.0, 1e-12, 1e-10, 5e-10, 1e-9, 1e-8, 1e-6}) {
        Shape placed{shape.geometry,
                     touchingAt(shape.geometry, R, dir_out, contact + gap * dir_out)};
        const bool o = ours.collides(placed).collides;
        const bool f = fcl.collides(FclShape(placed));
        ++checks;
        const std::string what =
            name + (face ? " face" : " corner") + " gap " + std::to_string(gap * 1e9) + " nm";
        // The distance is the gap exactly: the shape lies beyond the plane through the contact
        // point normal to dir_out, the cube before it, and the two touch at that point (a gap
        // below 0 pushes the shape's nearest point into the cube).
        if (gap <= kContactToleranceM) {
          EXPECT_TRUE(o) << what;
        }
        if (gap >= 1e-8) {
          EXPECT_FALSE(o) << what;
        }
        if (f) {
          EXPECT_TRUE(o) << what << ": FCL says colliding";
        }
        fcl_misses_at_contact += !f && gap <= 0.0;
        fcl_misses_deep += !f && gap == -3e-7;
        const ClearanceResult c = ours.clearance(placed, 1.0);
        if (c.found && c.distance_m <= kContactToleranceM) {
          EXPECT_TRUE(o) << what << ": clearance " << c.distance_m << " m without a collision";
        }
        if (gap >= 0.0) {
          EXPECT_LE(c.distance_m, gap + 1e-9) << what;
        }
      }
    }
  }
  std::printf(
      "%zu contact checks on %zu shapes; FCL called %zu touching or penetrating ones free, %zu "
      "of them 0.3 um deep\n",
      checks, shapes.size(), fcl_misses_at_contact, fcl_misses_deep);
  // Why the README says FCL misses penetrations of up to 0.3 um (capsules: libccd's tolerance).
  if (shapes.size() > 10) {
    EXPECT_GT(fcl_misses_deep, 0u);
  }
  EXPECT_GT(checks, 10 * shapes.size());
}

/// A robot of two links that touch along u at q = (0, 0): shape A on the base link, shape B on a
/// link two joints away (a revolute joint that stays at 0, then a prismatic one along u), so the
/// pair is checked; q[1] is B's gap from A (A lies before the plane through the origin normal to
/// u, B beyond it, and they touch at the origin).
robot::RobotModel touchingPair(const Geometry& a, const Geometry& b, const Eigen::Matrix3d& Ra,
                               const Eigen::Matrix3d& Rb, const Eigen::Vector3d& u) {
  robot::RobotDescription d;
  d.name = "pair";
  const Eigen::Isometry3d Ta = touchingAt(a, Ra, -u, Eigen::Vector3d::Zero());
  const Eigen::Isometry3d Tb = touchingAt(b, Rb, u, Eigen::Vector3d::Zero());
  d.links.push_back({"a", -1, Pose::Identity(), {Shape{a, Ta}}, ""});
  // The middle link needs a shape to count as one (a small ball far from both).
  Shape far{Sphere{0.001}, Pose::Identity()};
  far.pose.translation() = Eigen::Vector3d(10, 10, 10);
  d.links.push_back({"m", 0, Pose::Identity(), {far}, "a"});
  d.links.push_back({"b", 1, Pose::Identity(), {Shape{b, Tb}}, "m"});
  robot::Joint j1;
  j1.name = "turn";
  j1.parent_link = "a";
  j1.child_link = "m";
  j1.lower = -1.0;
  j1.upper = 1.0;
  robot::Joint j2 = j1;
  j2.name = "slide";
  j2.type = robot::Joint::Type::Prismatic;
  j2.parent_link = "m";
  j2.child_link = "b";
  j2.axis = u;
  d.joints = {j1, j2};
  d.tip = 2;
  return robot::RobotModel(d);
}

TEST(Contact, TwoLinksWithinTheSelfContactToleranceCollide) {
  const cellmap::test::TempDir dir;
  const auto shapes = robotShapes(dir.path());
  ASSERT_FALSE(shapes.empty());
  std::mt19937 rng(cellmap::test::kSeed + 1);
  std::uniform_int_distribution<std::size_t> pick(0, shapes.size() - 1);
  double largest_growth = 0.0;
  for (const auto& s : shapes)
    largest_growth =
        std::max(largest_growth, robot::growthOf(s.second.geometry, robot::kSelfContactToleranceM));
  std::size_t pairs = 0, fcl_misses_at_contact = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const auto& [name_a, a] = shapes[pick(rng)];
    const auto& [name_b, b] = shapes[pick(rng)];
    const Eigen::Vector3d u = Eigen::Vector3d::Random().normalized();
    const robot::RobotModel pair =
        touchingPair(a.geometry, b.geometry, Eigen::Quaterniond::UnitRandom().toRotationMatrix(),
                     Eigen::Quaterniond::UnitRandom().toRotationMatrix(), u);
    ASSERT_EQ(pair.collisionPairs().size(), 1u);
    const robot::SelfCollisionChecker checker(pair);
    ++pairs;
    const std::string what = name_a + " / " + name_b;
    for (const double gap : {0.0, 1e-12, 1e-9, 1e-7, 5e-7, 1e-6}) {
      EXPECT_TRUE(checker.check(robot::JointVector::Zero(2) + gap * Eigen::Vector2d::UnitY(), true)
                      .collides())
          << what << " at " << gap * 1e6 << " um";
    }
    // Raw FCL on the shapes as they are, touching: often "free" (why the shapes are grown).
    const auto world = pair.worldShapes(Eigen::Vector2d::Zero());
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    FclShape fa(world[0].shape), fb(world[1].shape);
    fcl_misses_at_contact += fcl::collide(&fa.object(), &fb.object(), request, result) == 0;
    // Farther apart than both growths and FCL's slack: free.
    const double far = 2.0 * largest_growth + 1e-6;
    EXPECT_FALSE(checker.check(Eigen::Vector2d(0.0, far), true).collides())
        << what << " at " << far * 1e6 << " um";
  }
  std::printf("%zu touching pairs; raw FCL called %zu of them free; largest growth %.2f um\n",
              pairs, fcl_misses_at_contact, largest_growth * 1e6);
  // The README's bound on the growth, for the shipped and shared robots together.
  if (shapes.size() > 10)
    cellmap::test::Doc("README.md")
        .expect("a hull grows by at most ([0-9.]+) µm", largest_growth * 1e6);
}

// Real robots' states bisected to their self-collision boundary (as raw FCL on the shapes as
// they are decides it, and as the checker does), then moved 1e-12, 1e-9 and 1e-6 m in and out:
// wherever raw FCL finds two links colliding, the checker does too.
TEST(Contact, RealRobotsAtTheirSelfContactBoundaryAreNeverFreerThanFcl) {
  const cellmap::test::TempDir dir;
  std::size_t robots = 0;
  for (const char* name : {"cellmap_arm", "kuka_kr16_2", "abb_irb2400"}) {
    const auto robot = test::cellRobot(name, dir.path());
    if (!robot) continue;
    ++robots;
    const robot::SelfCollisionChecker checker(*robot);
    // Raw FCL: every checked pair's shapes, as they are.
    std::vector<std::vector<FclShape>> link_shapes;
    for (const auto& link : robot->links()) {
      link_shapes.emplace_back();
      for (const auto& shape : link.shapes) link_shapes.back().emplace_back(shape);
    }
    const auto rawCollides = [&](const robot::JointVector& q) {
      const auto T = robot->linkPoses(q);
      const fcl::CollisionRequestd request;
      for (const auto& [i, j] : robot->collisionPairs()) {
        for (std::size_t a = 0; a < link_shapes[i].size(); ++a) {
          for (std::size_t b = 0; b < link_shapes[j].size(); ++b) {
            link_shapes[i][a].setPose(T[i] * robot->links()[i].shapes[a].pose);
            link_shapes[j][b].setPose(T[j] * robot->links()[j].shapes[b].pose);
            fcl::CollisionResultd result;
            if (fcl::collide(&link_shapes[i][a].object(), &link_shapes[j][b].object(), request,
                             result) > 0)
              return true;
          }
        }
      }
      return false;
    };
    const auto oursCollides = [&](const robot::JointVector& q) {
      return checker.check(q, true).collides();
    };
    std::mt19937 rng(cellmap::test::kSeed + 16);
    std::vector<robot::JointVector> free, hit;
    for (int i = 0; i < 4000 && (free.size() < 20 || hit.size() < 20); ++i) {
      const robot::JointVector q = cellmap::test::randomJoints(*robot, rng);
      auto& bucket = rawCollides(q) ? hit : free;
      if (bucket.size() < 20) bucket.push_back(q);
    }
    ASSERT_FALSE(free.empty()) << name;
    ASSERT_FALSE(hit.empty()) << name;
    const test::ContactComparison c =
        test::compareAtContact(*robot, free, hit, free.size(), rawCollides, oursCollides,
                               [](const robot::JointVector&, bool) {});
    EXPECT_EQ(c.reference_only, 0u)
        << name << ": states raw FCL calls self-colliding and the checker free";
    std::printf("%s: %zu states at self-contact boundaries; FCL only %zu, ours only %zu\n", name,
                c.states, c.reference_only, c.ours_only);
  }
  EXPECT_GT(robots, 0u);
}

}  // namespace
}  // namespace cellmap::collision
