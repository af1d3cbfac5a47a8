// Our engine against FCL on real maps: the box_on_pallet map built here from the shipped
// recording (cropped around the box), its Multimaps with the paper's three parametrizations, and
// the OctoMap sample maps beside the checkout. The Multimap's safety property as a test: every
// shape that collides in the source collides in every Multimap (zero misses); inside an innermost
// area at the source's resolution the verdicts are the source's; elsewhere the false collisions
// (coarse voxels) are counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "stages/mapping/octree_io.hpp"
#include "stages/multimap/multimap.hpp"
#include "stages/multimap/path_through_map.hpp"
#include "tests/stages/collision/collision_test_maps.hpp"
#include "tests/stages/collision/collision_test_shapes.hpp"
#include "tests/stages/collision/collision_verdicts.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::collision {
namespace {

multimap::MultimapConfig parametrization(
    std::vector<double> radii, double min_voxel, double max_voxel,
    multimap::UnknownPolicy unknown = multimap::UnknownPolicy::Keep) {
  multimap::MultimapConfig c;
  c.radii_m = std::move(radii);
  c.min_voxel_m = min_voxel;
  c.max_voxel_m = max_voxel;
  c.unknown = unknown;
  return c;
}

struct SafetyCounts {
  std::size_t misses = 0;            ///< collides in the source, not in the Multimap
  std::size_t false_collisions = 0;  ///< collides in the Multimap, not in the source
};

SafetyCounts safety(const std::vector<bool>& source, const std::vector<bool>& multimap) {
  SafetyCounts s;
  for (std::size_t i = 0; i < source.size(); ++i) {
    s.misses += source[i] && !multimap[i];
    s.false_collisions += multimap[i] && !source[i];
  }
  return s;
}

/// Shapes of every kind inside the innermost capsules of the path.
std::vector<Shape> shapesInInnermostArea(std::mt19937& rng, const ProcessPath& path, double radius,
                                         std::size_t per_segment, double size) {
  std::vector<Shape> shapes;
  for (std::size_t i = 0; i + 1 < path.waypoints.size(); ++i) {
    const auto more = test::shapesInsideCapsule(
        rng, path.waypoints[i].position, path.waypoints[i + 1].position, radius, per_segment, size);
    shapes.insert(shapes.end(), more.begin(), more.end());
  }
  return shapes;
}

/// Checks a Multimap of `source` against FCL and against the source's verdicts.
void checkMultimap(const char* name, const octomap::OcTree& source, const ProcessPath& path,
                   const multimap::MultimapConfig& config, const std::vector<Shape>& near,
                   const std::vector<bool>& near_source, const std::vector<Shape>& inner,
                   const std::vector<bool>& inner_source) {
  const multimap::Multimap mm = multimap::build(source, path, config);
  const test::VerdictComparison c = test::compareWithFcl(*mm.tree, near);
  EXPECT_EQ(c.disagreements, 0u) << name << ": " << c.first_disagreement;
  EXPECT_EQ(c.bad_voxels, 0u) << name;
  const SafetyCounts s = safety(near_source, c.verdicts);
  EXPECT_EQ(s.misses, 0u) << name;
  const test::VerdictComparison ci = test::compareWithFcl(*mm.tree, inner);
  EXPECT_EQ(ci.disagreements, 0u) << name << ": " << ci.first_disagreement;
  const SafetyCounts si = safety(inner_source, ci.verdicts);
  EXPECT_EQ(si.misses, 0u) << name;
  const bool full_resolution_tube = mm.plan.area_depths.front() >= 16;
  if (full_resolution_tube) {
    EXPECT_EQ(si.false_collisions, 0u) << name;
  }
  std::printf(
      "%-22s innermost depth %d, %zu nodes: near the surface %zu of %zu collide (source %zu), "
      "%zu false; inside the innermost area %zu of %zu (source %zu), %zu false; misses %zu\n",
      name, mm.plan.area_depths.front(), mm.tree->size(), c.collisions, c.queries,
      static_cast<std::size_t>(std::count(near_source.begin(), near_source.end(), true)),
      s.false_collisions, ci.collisions, ci.queries,
      static_cast<std::size_t>(std::count(inner_source.begin(), inner_source.end(), true)),
      si.false_collisions, s.misses + si.misses);
}

class BoxOnPallet : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The box and the top of the pallet under it (the box stands at (0.04, -0.03, 0.144)).
    source_ = test::boxOnPalletMap(cellmap::test::sourceDir(), Eigen::Vector3d(-0.25, -0.28, 0.0),
                                   Eigen::Vector3d(0.33, 0.22, 0.5))
                  .release();
    path_ = new ProcessPath(test::boxOnPalletCase1(cellmap::test::sourceDir()));
  }
  static void TearDownTestSuite() {
    delete source_;
    delete path_;
  }
  static octomap::OcTree* source_;
  static ProcessPath* path_;
};
octomap::OcTree* BoxOnPallet::source_ = nullptr;
ProcessPath* BoxOnPallet::path_ = nullptr;

TEST_F(BoxOnPallet, SameVerdictsAsFclOnTheMapAndItsMultimaps) {
  std::mt19937 rng(cellmap::test::kSeed);
  const auto anchors = test::occupiedCenters(*source_);
  ASSERT_GT(anchors.size(), 10000u);
  const auto near = test::shapesNear(rng, anchors, 3000, 0.02, 0.02);
  const test::VerdictComparison c = test::compareWithFcl(*source_, near);
  EXPECT_EQ(c.disagreements, 0u) << c.first_disagreement;
  EXPECT_EQ(c.bad_voxels, 0u);
  EXPECT_GT(c.collisions, c.queries / 5);
  EXPECT_LT(c.collisions, c.queries * 4 / 5);
  std::printf("box_on_pallet source, %zu nodes: %zu of %zu shapes collide\n", source_->size(),
              c.collisions, c.queries);

  const auto inner = shapesInInnermostArea(rng, *path_, 0.07, 1000, 0.02);
  const test::VerdictComparison ci = test::compareWithFcl(*source_, inner);
  EXPECT_EQ(ci.disagreements, 0u) << ci.first_disagreement;
  EXPECT_GT(ci.collisions, 0u);

  // The paper's three parametrizations, Multimap 1 also with unknown space occupied, and one with
  // a full-resolution innermost area (30 mm) where the verdicts must be the source's.
  using multimap::UnknownPolicy;
  checkMultimap("M1", *source_, *path_, parametrization({0.07, 0.14, 0.25}, 0.04, 0.30), near,
                c.verdicts, inner, ci.verdicts);
  checkMultimap("M2", *source_, *path_, parametrization({0.14}, 0.04, 0.30), near, c.verdicts,
                inner, ci.verdicts);
  checkMultimap("M3", *source_, *path_, parametrization({0.10, 0.25}, 0.04, 0.15), near, c.verdicts,
                inner, ci.verdicts);
  checkMultimap("M1 unknown:occupied", *source_, *path_,
                parametrization({0.07, 0.14, 0.25}, 0.04, 0.30, UnknownPolicy::Occupied), near,
                c.verdicts, inner, ci.verdicts);
  const auto tube = shapesInInnermostArea(rng, *path_, 0.03, 1000, 0.01);
  const test::VerdictComparison ct = test::compareWithFcl(*source_, tube);
  EXPECT_EQ(ct.disagreements, 0u) << ct.first_disagreement;
  EXPECT_GT(ct.collisions, 0u);
  checkMultimap("full-res tube 30 mm", *source_, *path_,
                parametrization({0.03, 0.07, 0.14}, 0.0032, 0.30), near, c.verdicts, tube,
                ct.verdicts);
}

class RealMap : public ::testing::TestWithParam<const char*> {};

TEST_P(RealMap, SameVerdictsAsFclAndNoMissesInItsMultimap) {
  CELLMAP_REQUIRE_SHARED_DATA(dir, "octomaps");
  const auto source = readOctree(dir / GetParam());
  const double res = source->getResolution();
  std::mt19937 rng(cellmap::test::kSeed);
  const auto near = test::shapesNear(rng, test::occupiedCenters(*source), 2000, 2 * res, 4 * res);
  const test::VerdictComparison c = test::compareWithFcl(*source, near);
  EXPECT_EQ(c.disagreements, 0u) << c.first_disagreement;
  EXPECT_EQ(c.bad_voxels, 0u);
  EXPECT_GT(c.collisions, c.queries / 5);
  EXPECT_LT(c.collisions, c.queries * 4 / 5);

  // The paper's Multimap 1 scaled to the map's resolution (depths 13/12/11, d_out 10).
  const double k = res / 0.0032;
  const ProcessPath path = multimap::pathThroughOccupiedSpace(*source, 4);
  const auto inner = shapesInInnermostArea(rng, path, 0.07 * k, 300, 3 * res);
  const test::VerdictComparison ci = test::compareWithFcl(*source, inner);
  EXPECT_EQ(ci.disagreements, 0u) << ci.first_disagreement;
  checkMultimap(GetParam(), *source, path,
                parametrization({0.07 * k, 0.14 * k, 0.25 * k}, 0.04 * k, 0.30 * k), near,
                c.verdicts, inner, ci.verdicts);
}

INSTANTIATE_TEST_SUITE_P(Octomaps, RealMap, ::testing::Values("geb079.bt", "fr_078_tidyup.bt"),
                         [](const auto& info) { return std::string(info.param).substr(0, 6); });

}  // namespace
}  // namespace cellmap::collision
