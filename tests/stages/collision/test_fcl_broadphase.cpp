// FCL's broadphase (FclShapeSet: a state's shapes in one fcl::DynamicAABBTreeCollisionManagerd,
// one manager.collide() against the octree) gives FCL's per-shape verdict and ours on every state:
// the box_on_pallet map built here and its Multimap 1. A state is six shapes of every kind and
// size (made once, moved per state, as a planner's links), one or two of them near the surface. The
// test checks that it can see what it is meant to catch: states where only one shape collides, for
// every shape (a shape left out of the manager, or a pose not updated, turns them free); free
// states where a shape's AABB meets an occupied leaf (a callback stopping at a cell without the
// narrow phase turns them colliding); and free states whose shapes touch free leaves (a callback
// whose narrow phase ignored the cells' occupancy would turn them colliding).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <random>

#include "stages/collision/fcl_reference.hpp"
#include "stages/collision/octree_collider.hpp"
#include "stages/multimap/multimap.hpp"
#include "tests/stages/collision/collision_test_maps.hpp"
#include "tests/stages/collision/collision_test_shapes.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::collision {
namespace {

struct States {
  std::vector<Shape> shapes;                          ///< geometry fixed, made once
  std::vector<std::vector<Eigen::Isometry3d>> poses;  ///< per state, one per shape
};

/// `n` states of six shapes (0.01..0.3 m across), randomly oriented: one or two of them (chosen
/// at random) near a random occupied leaf, their origin 1..2 times their bounding radius
/// from its centre, the others at random points of the tree's bounding box where FCL finds them
/// free.
States randomStates(std::mt19937& rng, const octomap::OcTree& tree, std::size_t n) {
  States s;
  for (double size : {0.01, 0.02, 0.04, 0.08, 0.15, 0.3})
    s.shapes.push_back(test::randomShape(rng, Eigen::Vector3d::Zero(), size));
  const FclOctree fcl(tree);
  std::vector<FclShape> per_shape(s.shapes.begin(), s.shapes.end());
  const std::vector<Eigen::Vector3d> anchors = test::occupiedCenters(tree);
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  std::uniform_int_distribution<std::size_t> pick(0, anchors.size() - 1);
  std::uniform_int_distribution<std::size_t> which(0, s.shapes.size() - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t near1 = which(rng), near2 = u(rng) < 0.3 ? which(rng) : near1;
    std::vector<Eigen::Isometry3d> poses;
    for (std::size_t k = 0; k < s.shapes.size(); ++k) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().matrix();
      if (k == near1 || k == near2) {
        const double r = test::boundingRadius(s.shapes[k]);
        const Eigen::Vector3d away = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
        T.translation() = anchors[pick(rng)] + (1.0 + u(rng)) * r * away;
      } else {
        for (int attempt = 0; attempt < 100; ++attempt) {
          T.translation() = Eigen::Vector3d(x0 + u(rng) * (x1 - x0), y0 + u(rng) * (y1 - y0),
                                            z0 + u(rng) * (z1 - z0));
          per_shape[k].setPose(T);
          if (!fcl.collides(per_shape[k])) break;
        }
      }
      poses.push_back(T);
    }
    s.poses.push_back(std::move(poses));
  }
  return s;
}

/// The tree with every leaf occupied: what a callback that ignores occupancy would collide with.
std::unique_ptr<octomap::OcTree> everyLeafOccupied(const octomap::OcTree& tree) {
  auto known = std::make_unique<octomap::OcTree>(tree);
  for (auto it = known->begin_leafs(); it != known->end_leafs(); ++it)
    it->setLogOdds(std::max(it->getLogOdds(), known->getClampingThresMaxLog()));
  known->updateInnerOccupancy();
  return known;
}

/// Whether an occupied leaf of the tree meets the box [min, max].
bool occupiedLeafIn(const octomap::OcTree& tree, const fcl::AABBd& box) {
  const octomap::point3d lo(box.min_.x(), box.min_.y(), box.min_.z());
  const octomap::point3d hi(box.max_.x(), box.max_.y(), box.max_.z());
  for (auto it = tree.begin_leafs_bbx(lo, hi); it != tree.end_leafs_bbx(); ++it)
    if (tree.isNodeOccupied(*it)) return true;
  return false;
}

struct Counts {
  std::size_t collide = 0, free = 0;
  std::vector<std::size_t> only;              ///< per shape: states where it alone collides
  std::size_t free_near_occupied = 0;         ///< free, a shape's world AABB meets an occupied leaf
  std::size_t free_touching_free_leaves = 0;  ///< free, collides with every leaf occupied
};

void checkBroadphase(const char* name, const octomap::OcTree& tree, const States& s) {
  const FclOctree fcl(tree);
  const auto known_tree = everyLeafOccupied(tree);
  const FclOctree known(*known_tree);
  const OctreeCollider ours(tree);
  std::vector<FclShape> per_shape(s.shapes.begin(), s.shapes.end());
  FclShapeSet set(s.shapes);
  ASSERT_EQ(set.size(), s.shapes.size());
  Counts c;
  c.only.assign(s.shapes.size(), 0);
  std::size_t disagreements = 0;
  std::string first;
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    std::vector<bool> hit(s.shapes.size());
    std::vector<Shape> placed;
    bool reference = false, on_known = false, near_occupied = false;
    for (std::size_t k = 0; k < s.shapes.size(); ++k) {
      per_shape[k].setPose(s.poses[i][k]);
      hit[k] = fcl.collides(per_shape[k]);
      reference = reference || hit[k];
      on_known = on_known || known.collides(per_shape[k]);
      per_shape[k].object().computeAABB();  // the AABB FCL's broadphase sees
      near_occupied = near_occupied || occupiedLeafIn(tree, per_shape[k].object().getAABB());
      placed.push_back({s.shapes[k].geometry, s.poses[i][k]});
    }
    set.setPoses(s.poses[i]);
    const bool broadphase = fcl.collides(set);
    const bool ours_verdict = ours.collides(placed).collides;
    if ((broadphase != reference || ours_verdict != reference) && disagreements++ == 0)
      first = "state " + std::to_string(i) + ": FCL per shape " + std::to_string(reference) +
              ", FCL broadphase " + std::to_string(broadphase) + ", ours " +
              std::to_string(ours_verdict);
    if (reference) {
      ++c.collide;
      const auto n = static_cast<std::size_t>(std::count(hit.begin(), hit.end(), true));
      if (n == 1)
        ++c.only[static_cast<std::size_t>(std::find(hit.begin(), hit.end(), true) - hit.begin())];
    } else {
      ++c.free;
      c.free_near_occupied += near_occupied;
      c.free_touching_free_leaves += on_known;
    }
  }
  EXPECT_EQ(disagreements, 0u) << name << ": " << first;
  std::printf(
      "%s, %zu nodes: %zu states collide, %zu free (%zu with an occupied leaf in a shape's AABB, "
      "%zu touching free leaves); states where shape k alone collides:",
      name, tree.size(), c.collide, c.free, c.free_near_occupied, c.free_touching_free_leaves);
  for (std::size_t k = 0; k < c.only.size(); ++k) {
    std::printf(" %zu", c.only[k]);
    EXPECT_GT(c.only[k], 0u) << name << ": shape " << k;
  }
  std::printf("\n");
  EXPECT_GT(c.collide, s.poses.size() / 10) << name;
  EXPECT_GT(c.free_near_occupied, s.poses.size() / 50) << name;
  EXPECT_GT(c.free_touching_free_leaves, s.poses.size() / 50) << name;
}

TEST(FclBroadphase, SameVerdictsAsFclPerShapeAndOursOnBoxOnPalletAndMultimap1) {
  // The box and the top of the pallet under it, as in test_collision_maps.
  const auto source =
      test::boxOnPalletMap(cellmap::test::sourceDir(), Eigen::Vector3d(-0.25, -0.28, 0.0),
                           Eigen::Vector3d(0.33, 0.22, 0.5));
  std::mt19937 rng(cellmap::test::kSeed);
  checkBroadphase("box_on_pallet", *source, randomStates(rng, *source, 3000));

  multimap::MultimapConfig m1;
  m1.radii_m = {0.07, 0.14, 0.25};
  m1.min_voxel_m = 0.04;
  m1.max_voxel_m = 0.30;
  const multimap::Multimap mm =
      multimap::build(*source, test::boxOnPalletCase1(cellmap::test::sourceDir()), m1);
  checkBroadphase("its Multimap 1", *mm.tree, randomStates(rng, *mm.tree, 3000));
}

}  // namespace
}  // namespace cellmap::collision
