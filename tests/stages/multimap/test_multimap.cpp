// The builder against the plain reference on random trees, the guarantees on every map built
// here, the OctoMap round trips, the unknown policy and the path checks.
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/mapping/octree_stats.hpp"
#include "stages/multimap/guarantees.hpp"
#include "stages/multimap/multimap.hpp"
#include "stages/multimap/reference.hpp"
#include "tests/stages/multimap/multimap_test_trees.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::multimap {
namespace {

using multimap::test::firstDifference;
using multimap::test::randomPath;
using multimap::test::randomTree;

ProcessPath pathOf(std::initializer_list<Eigen::Vector3d> points) {
  ProcessPath path;
  for (const auto& p : points) {
    Waypoint w;
    w.position = p;
    path.waypoints.push_back(w);
  }
  return path;
}

// The .ot written by OctoMap and read back is the same tree, log-odds included; the .bt (written
// without pruning) reads back as the maximum-likelihood tree.
void expectRoundTrips(const octomap::OcTree& tree) {
  std::stringstream ot;
  ASSERT_TRUE(tree.write(ot));
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read(ot));
  ASSERT_TRUE(read);
  EXPECT_EQ(read->getTreeType(), "OcTree");
  const auto* read_tree = dynamic_cast<const octomap::OcTree*>(read.get());
  ASSERT_TRUE(read_tree);
  EXPECT_EQ(firstDifference(tree, *read_tree), "");
  EXPECT_EQ(read_tree->getResolution(), tree.getResolution());
  EXPECT_EQ(read_tree->getOccupancyThres(), tree.getOccupancyThres());

  std::stringstream bt;
  ASSERT_TRUE(tree.writeBinaryConst(bt));
  octomap::OcTree from_bt(tree.getResolution());
  ASSERT_TRUE(from_bt.readBinary(bt));
  octomap::OcTree ml(tree);
  ml.toMaxLikelihood();
  EXPECT_EQ(firstDifference(ml, from_bt), "");
}

// Per-depth counts of the Multimap against the mapping library's statistics of any tree.
void expectStatsAgree(const MultimapStats& stats, const octomap::OcTree& source,
                      const octomap::OcTree& multimap) {
  const OctreeStats s = octreeStats(source), m = octreeStats(multimap);
  ASSERT_EQ(stats.per_depth.size(), 17u);
  EXPECT_EQ(stats.source_nodes, s.nodes);
  EXPECT_EQ(stats.multimap_nodes, m.nodes);
  for (std::size_t d = 0; d < 17 && d < s.per_depth.size(); ++d) {
    EXPECT_EQ(stats.per_depth[d].source_nodes, s.per_depth[d].nodes) << d;
    EXPECT_EQ(stats.per_depth[d].multimap_nodes, m.per_depth[d].nodes) << d;
    EXPECT_EQ(stats.per_depth[d].multimap_leaves, m.per_depth[d].leaves) << d;
  }
}

TEST(Multimap, MatchesTheReferenceOnRandomTreesAndPaths) {
  std::mt19937 rng(cellmap::test::kSeed);
  std::size_t compared_nodes = 0, cut_leaves = 0, occupied_cuts = 0;
  for (int trial = 0; trial < 48; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const auto tree = randomTree(rng, trial % 6 == 0);
    const double res = tree->getResolution();
    MultimapConfig config;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    config.radii_m = {res * (0.5 + 8.0 * u(rng))};
    const int areas = std::uniform_int_distribution<int>(1, 3)(rng);
    for (int i = 1; i < areas; ++i)
      config.radii_m.push_back(config.radii_m.back() * (1.3 + u(rng)));
    config.min_voxel_m = res * std::exp2(-1.0 + 5.0 * u(rng));
    config.max_voxel_m = config.min_voxel_m * std::exp2(6.0 * u(rng));
    config.area_test = trial % 2 ? AreaTest::Center : AreaTest::Intersects;
    config.unknown = (trial / 2) % 2 ? UnknownPolicy::Occupied : UnknownPolicy::Keep;
    config.allow_path_outside_map = true;
    const ProcessPath path = randomPath(rng, *tree);

    Multimap mm = build(*tree, path, config);
    const auto ref =
        buildReference(*tree, mm.areas, mm.plan.d_out, config.area_test, config.unknown);
    ASSERT_EQ(firstDifference(*mm.tree, *ref), "");
    EXPECT_EQ(mm.stats.stale_subtrees, 0u);
    const GuaranteeReport g =
        checkGuarantees(*tree, *mm.tree, mm.areas, mm.plan.d_out, config.area_test);
    EXPECT_TRUE(g.ok(config.area_test)) << g.summary();
    addSourceStats(mm.stats, *tree, *mm.tree);
    expectStatsAgree(mm.stats, *tree, *mm.tree);
    compared_nodes += mm.tree->size();
    cut_leaves += mm.stats.cut_leaves;
    occupied_cuts += mm.stats.unknown_occupied_leaves;
    if (trial % 8 == 0) expectRoundTrips(*mm.tree);
  }
  // The random cases really exercise cutting and the unknown policy.
  EXPECT_GT(compared_nodes, 10000u);
  EXPECT_GT(cut_leaves, 500u);
  EXPECT_GT(occupied_cuts, 50u);
}

TEST(Multimap, MixedShapesMatchTheReference) {
  std::mt19937 rng(cellmap::test::kSeed + 7);
  for (int trial = 0; trial < 24; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const auto tree = randomTree(rng, false);
    const double res = tree->getResolution();
    const ProcessPath path = randomPath(rng, *tree);
    const Eigen::Vector3d p = path.waypoints.front().position;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.rotate(Eigen::AngleAxisd(6.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized()));
    T.pretranslate(p);
    const std::vector<Area> areas{
        {std::make_shared<Sphere>(p, res * 4 * u(rng)), 16},
        {std::make_shared<OrientedBox>(T, res * Eigen::Vector3d(8 * u(rng), 2, 4 * u(rng))), 15},
        {std::make_shared<Capsule>(p, path.waypoints.back().position, res * 6 * u(rng)), 14}};
    const int d_out = std::uniform_int_distribution<int>(8, 14)(rng);
    for (const AreaTest test : {AreaTest::Intersects, AreaTest::Center}) {
      for (const UnknownPolicy unknown : {UnknownPolicy::Keep, UnknownPolicy::Occupied}) {
        const Multimap mm = build(*tree, areas, d_out, test, unknown);
        const auto ref = buildReference(*tree, areas, d_out, test, unknown);
        ASSERT_EQ(firstDifference(*mm.tree, *ref), "");
        const GuaranteeReport g = checkGuarantees(*tree, *mm.tree, areas, d_out, test);
        EXPECT_TRUE(g.ok(test)) << g.summary();
      }
    }
  }
}

TEST(Multimap, TheGuaranteeChecksSeeViolations) {
  // The checks are only worth something if they fail on a wrong Multimap.
  std::mt19937 rng(cellmap::test::kSeed + 3);
  const auto tree = randomTree(rng, true);
  double x, y, z;
  tree->getMetricMin(x, y, z);
  const std::vector<Area> areas{
      {std::make_shared<Sphere>(Eigen::Vector3d(x, y, z), 4 * tree->getResolution()), 16}};
  const Multimap cut_everywhere = build(*tree, {}, 8);
  const GuaranteeReport tube =
      checkGuarantees(*tree, *cut_everywhere.tree, areas, 8, AreaTest::Intersects);
  EXPECT_GT(tube.tube_coarser, 0u);
  // A Multimap with every free leaf where the source is occupied loses occupied leaves.
  octomap::OcTree emptied(*cut_everywhere.tree);
  for (auto it = emptied.begin_tree(), end = emptied.end_tree(); it != end; ++it)
    it->setLogOdds(-2.0f);
  EXPECT_GT(checkGuarantees(*tree, emptied, areas, 8, AreaTest::Intersects).lost_occupied, 0u);
  // Kept too deep without an area: unjustified.
  EXPECT_GT(checkGuarantees(*tree, *tree, {}, 8, AreaTest::Intersects).unjustified_nodes, 0u);
  // A node the source does not have: invented.
  octomap::OcTree other(tree->getResolution());
  other.updateNode(octomap::point3d(50, 50, 50), true);
  EXPECT_GT(checkGuarantees(*tree, other, {}, 16, AreaTest::Intersects).invented_nodes, 0u);
}

// A 4 m cube at depth 14 (resolution 1 m, lower corner at the origin), filled with free voxels
// but one.
std::unique_ptr<octomap::OcTree> cubeWithHole(bool hole) {
  auto tree = std::make_unique<octomap::OcTree>(1.0);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 4; ++y)
      for (int z = 0; z < 4; ++z) {
        if (hole && x == 3 && y == 3 && z == 3) continue;
        tree->updateNode(octomap::point3d(x + 0.5f, y + 0.5f, z + 0.5f), false);
      }
  // A second update of one voxel: different log-odds, so OctoMap cannot prune the cube away.
  tree->updateNode(octomap::point3d(0.5f, 0.5f, 0.5f), false);
  return tree;
}

TEST(Multimap, UnknownOccupiedMarksCutLeavesOverHoles) {
  for (const bool hole : {true, false}) {
    SCOPED_TRACE(hole ? "with a hole" : "fully known");
    const auto tree = cubeWithHole(hole);
    const octomap::OcTreeKey key = tree->coordToKey(octomap::point3d(1, 1, 1));
    const Multimap keep = build(*tree, {}, 14, AreaTest::Intersects, UnknownPolicy::Keep);
    const Multimap occ = build(*tree, {}, 14, AreaTest::Intersects, UnknownPolicy::Occupied);
    const octomap::OcTreeNode* k = keep.tree->search(key);
    const octomap::OcTreeNode* o = occ.tree->search(key);
    ASSERT_TRUE(k && o);
    EXPECT_FALSE(keep.tree->nodeHasChildren(k));  // the cube is one leaf at depth 14
    EXPECT_FALSE(keep.tree->isNodeOccupied(k));   // the free voxels' maximum
    EXPECT_EQ(occ.tree->isNodeOccupied(o), hole);
    if (hole) {
      EXPECT_EQ(o->getLogOdds(), tree->getClampingThresMaxLog());
      EXPECT_EQ(occ.stats.unknown_occupied_leaves, 1u);
    }
    // Inside an area at full depth the hole simply stays absent space.
    const std::vector<Area> inner{{std::make_shared<Sphere>(Eigen::Vector3d(2, 2, 2), 0.1), 16}};
    const Multimap fine = build(*tree, inner, 14, AreaTest::Intersects, UnknownPolicy::Occupied);
    EXPECT_EQ(fine.stats.unknown_occupied_leaves, 0u);
    EXPECT_EQ(fine.tree->search(tree->coordToKey(octomap::point3d(3.5, 3.5, 3.5))) == nullptr,
              hole);
  }
}

TEST(Multimap, StaleInnerNodesAreRecomputedAtTheCut) {
  octomap::OcTree tree(0.1);
  for (int i = 0; i < 50; ++i)
    tree.updateNode(octomap::point3d(0.05f + 0.1f * static_cast<float>(i % 7), 0.05f,
                                     0.05f + 0.1f * static_cast<float>(i / 7)),
                    true, /*lazy_eval=*/true);
  const Multimap mm = build(tree, {}, 15);
  EXPECT_GT(mm.stats.stale_subtrees, 0u);
  EXPECT_EQ(checkGuarantees(tree, *mm.tree, {}, 15, AreaTest::Intersects).lost_occupied, 0u);
}

TEST(Multimap, PathChecks) {
  const auto tree = cubeWithHole(false);
  MultimapConfig config;
  config.radii_m = {0.5};
  config.min_voxel_m = 1.0;
  config.max_voxel_m = 4.0;
  auto key_of = [&](const ProcessPath& path, const MultimapConfig& c) -> std::string {
    try {
      (void)build(*tree, path, c);
    } catch (const ConfigError& e) {
      return e.where().key;
    }
    return "";
  };
  EXPECT_EQ(key_of(ProcessPath{}, config), "path");
  EXPECT_EQ(key_of(pathOf({{1, 1, 1}, {std::nan(""), 1, 1}}), config), "path");
  EXPECT_EQ(key_of(pathOf({{1, 1, 1}, {2, 2, 2}}), config), "");
  EXPECT_EQ(key_of(pathOf({{-5, 1, 1}, {9, 1, 1}}), config), "");  // crosses the map
  EXPECT_EQ(key_of(pathOf({{10, 10, 10}, {12, 10, 10}}), config), "path");
  // Outside the known box but within the outermost radius (0.5) of it: its areas reach the map,
  // the path is inside (a seam 1 mm above a part's top); beyond the radius it is outside. Both
  // within the coarse tolerance, so the exact box decides.
  EXPECT_EQ(key_of(pathOf({{4.001, 1, 1}, {6, 1, 1}}), config), "");
  EXPECT_EQ(key_of(pathOf({{4.499, 1, 1}, {6, 1, 1}}), config), "");
  EXPECT_EQ(key_of(pathOf({{4.501, 1, 1}, {6, 1, 1}}), config), "path");
  EXPECT_EQ(key_of(pathOf({{4, 1, 1}, {6, 1, 1}}), config), "");
  {
    const Multimap above = build(*tree, pathOf({{1, 1, 4.001}, {3, 1, 4.001}}), config);
    // The cube is all free: the only warning says that the areas hold no occupied voxel.
    ASSERT_EQ(above.warnings.size(), 1u);
    EXPECT_NE(above.warnings[0].find("no occupied voxel lies within"), std::string::npos);
    ASSERT_EQ(above.areas.size(), 1u);
  }
  // The refusal says why and names the switch as the caller calls it.
  const auto message_of = [&](const MultimapConfig& c) -> std::string {
    try {
      (void)build(*tree, pathOf({{10, 10, 10}, {12, 10, 10}}), c);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message_of(config).find("no point of it comes within its outermost radius (0.5 m)"),
            std::string::npos)
      << message_of(config);
  EXPECT_NE(message_of(config).find("; set allow_path_outside_map to build"), std::string::npos);
  MultimapConfig cli = config;
  cli.allow_path_outside_map_name = "--allow-outside";
  EXPECT_NE(message_of(cli).find("; give --allow-outside to build"), std::string::npos)
      << message_of(cli);
  config.min_voxel_m = -1.0;
  EXPECT_EQ(key_of(pathOf({{1, 1, 1}}), config), "min_voxel");

  // Allowed: a warning, and the map at d_out.
  config.min_voxel_m = 1.0;
  config.allow_path_outside_map = true;
  const Multimap outside = build(*tree, pathOf({{10, 10, 10}, {12, 10, 10}}), config);
  ASSERT_EQ(outside.warnings.size(), 1u);
  EXPECT_NE(outside.warnings[0].find("outside"), std::string::npos);
  EXPECT_TRUE(outside.areas.empty());
  EXPECT_EQ(firstDifference(*outside.tree, *build(*tree, {}, outside.plan.d_out).tree), "");
}

// README "Units": a path in the wrong unit is 1000x off; the Multimap says what it sees.
TEST(Multimap, APathThatHoldsNothingOrShrankIntoAVoxelIsNamed) {
  octomap::OcTree tree(0.01);
  for (int i = 0; i < 20; ++i)
    tree.updateNode(octomap::point3d(0.1f + 0.01f * static_cast<float>(i), 0.1f, 0.1f), true);
  MultimapConfig config;
  config.radii_m = {0.05, 0.1};
  config.min_voxel_m = 0.02;
  config.max_voxel_m = 0.16;
  const auto warned = [](const Multimap& m, const std::string& what) {
    for (const auto& w : m.warnings)
      if (w.find(what) != std::string::npos) return true;
    return false;
  };
  // Along the occupied row: no warning.
  const Multimap near = build(tree, pathOf({{0.1, 0.1, 0.12}, {0.3, 0.1, 0.12}}), config);
  EXPECT_TRUE(near.warnings.empty()) << near.warnings.front();
  // 0.3 m above it: inside the known box (the path's areas reach it) but nothing to collide with.
  tree.updateNode(octomap::point3d(0.1f, 0.1f, 0.45f), false);
  const Multimap far = build(tree, pathOf({{0.1, 0.1, 0.45}, {0.3, 0.1, 0.45}}), config);
  EXPECT_TRUE(warned(far, "no occupied voxel lies within 100 mm (the outermost radius)"));
  // A 0.2 m path read as mm: 0.2 mm long, inside one 10 mm voxel.
  const Multimap speck = build(tree, pathOf({{0.1, 0.1, 0.1}, {0.1002, 0.1, 0.1}}), config);
  EXPECT_TRUE(warned(speck, "the path is 0.2 mm long, shorter than one voxel (10 mm)"));
}

TEST(Multimap, SingleWaypointGivesSpheresAndFineRequestsAreClamped) {
  const auto tree = cubeWithHole(false);
  MultimapConfig config;
  config.radii_m = {0.5, 1.0};
  config.min_voxel_m = 0.25;  // finer than the 1 m resolution
  config.max_voxel_m = 4.0;
  const Multimap mm = build(*tree, pathOf({{1, 1, 1}}), config);
  ASSERT_EQ(mm.areas.size(), 2u);
  EXPECT_TRUE(dynamic_cast<const Sphere*>(mm.areas[0].shape.get()));
  EXPECT_EQ(mm.plan.d_min, 16);
  EXPECT_EQ(mm.plan.d_out, 14);
  ASSERT_EQ(mm.warnings.size(), 2u);  // min_voxel clamped; the free cube holds nothing near
  EXPECT_NE(mm.warnings[0].find("min_voxel"), std::string::npos);
  // The leaf holding the waypoint is kept at full depth.
  const octomap::OcTreeNode* n = mm.tree->search(tree->coordToKey(octomap::point3d(1, 1, 1)));
  ASSERT_TRUE(n);
  EXPECT_FALSE(mm.tree->nodeHasChildren(n));
  unsigned depth = 0;
  for (auto it = mm.tree->begin_leafs(), end = mm.tree->end_leafs(); it != end; ++it)
    if (it.getKey() == tree->coordToKey(octomap::point3d(1, 1, 1))) depth = it.getDepth();
  EXPECT_EQ(depth, 16u);
}

TEST(Multimap, EmptySourceGivesAnEmptyTree) {
  const octomap::OcTree tree(0.1);
  const Multimap mm = build(tree, {}, 10);
  EXPECT_EQ(mm.tree->size(), 0u);
  EXPECT_TRUE(knownBoundingBox(tree).isEmpty());
  MultimapConfig config;
  EXPECT_THROW((void)build(tree, pathOf({{0, 0, 0}}), config), ConfigError);
}

TEST(Multimap, KnownBoundingBoxMatchesOctoMap) {
  std::mt19937 rng(cellmap::test::kSeed + 11);
  for (int trial = 0; trial < 10; ++trial) {
    auto tree = randomTree(rng, trial % 2 == 0);
    double x0, y0, z0, x1, y1, z1;
    tree->getMetricMin(x0, y0, z0);
    tree->getMetricMax(x1, y1, z1);
    const AlignedBox box = knownBoundingBox(*tree);
    const double eps = 1e-6;
    EXPECT_NEAR(box.min().x(), x0, eps);
    EXPECT_NEAR(box.min().y(), y0, eps);
    EXPECT_NEAR(box.min().z(), z0, eps);
    EXPECT_NEAR(box.max().x(), x1, eps);
    EXPECT_NEAR(box.max().y(), y1, eps);
    EXPECT_NEAR(box.max().z(), z1, eps);
    // Known to a tolerance: inside the exact box, and containing it when grown.
    const double tol = 3 * tree->getResolution();
    const AlignedBox rough = knownBoundingBox(*tree, tol);
    EXPECT_TRUE(box.contains(rough));
    EXPECT_TRUE(
        AlignedBox(rough.min().array() - tol - eps, rough.max().array() + tol + eps).contains(box));
  }
}

TEST(Multimap, TableListsEveryDepthWithNodes) {
  std::mt19937 rng(cellmap::test::kSeed + 5);
  const auto tree = randomTree(rng, false);
  Multimap mm = build(*tree, {}, 10);
  addSourceStats(mm.stats, *tree, *mm.tree);
  const std::string table = formatMultimapTable(mm.stats);
  EXPECT_NE(table.find("reduction"), std::string::npos);
  EXPECT_NE(table.find("source nodes"), std::string::npos);
  EXPECT_NE(table.find("Multimap leaves"), std::string::npos);
  EXPECT_NE(table.find("100.0 %"), std::string::npos);  // depths below the cut are gone
  EXPECT_EQ(mm.stats.per_depth[11].multimap_nodes, 0u);
  EXPECT_GT(mm.stats.source_memory_bytes, mm.stats.multimap_memory_bytes);
}

// Built straight from a .bt file's records, the Multimap is node for node and value for value the
// build of the tree OctoMap reads from that file: random trees (holes, pruned blocks), random
// paths, one to three radii, both area tests and both unknown policies; a path outside the map is
// refused the same way, and with allow_path_outside_map built the same way.
TEST(Multimap, FromTheBinaryFileIsTheBuildOfTheTreeItHolds) {
  std::mt19937 rng(cellmap::test::kSeed + 11);
  const cellmap::test::TempDir dir;
  std::size_t cut = 0, unknown_occupied = 0;
  for (int t = 0; t < 16; ++t) {
    const auto tree = randomTree(rng, t % 2 == 0);
    const auto file = dir.path() / ("tree" + std::to_string(t) + ".bt");
    ASSERT_TRUE(tree->writeBinaryConst(file.string()));
    const auto read = readOctree(file);
    const BinaryOctree binary = readBinaryOctree(file);
    ASSERT_EQ(binary.resolution_m, read->getResolution());
    for (int k = 0; k < 4; ++k) {
      MultimapConfig config;
      const double res = read->getResolution();
      config.radii_m.clear();
      for (int r = 0; r <= k % 3; ++r) config.radii_m.push_back(res * (3 + 4 * r));
      config.min_voxel_m = res * (k % 2 ? 1 : 2);
      config.max_voxel_m = res * 16;
      config.area_test = k % 2 ? AreaTest::Center : AreaTest::Intersects;
      config.unknown = (t + k) % 2 ? UnknownPolicy::Occupied : UnknownPolicy::Keep;
      config.allow_path_outside_map = true;  // a random path may miss the map: warned, no areas
      const ProcessPath path = randomPath(rng, *read);
      const Multimap expected = build(*read, path, config);
      const Multimap got = buildFromBinary(binary.data(), binary.resolution_m, path, config);
      ASSERT_EQ(firstDifference(*expected.tree, *got.tree), "") << "tree " << t << ", " << k;
      EXPECT_EQ(got.stats.multimap_nodes, expected.stats.multimap_nodes);
      EXPECT_EQ(got.stats.cut_leaves, expected.stats.cut_leaves);
      EXPECT_EQ(got.stats.unknown_occupied_leaves, expected.stats.unknown_occupied_leaves);
      for (std::size_t d = 0; d < expected.stats.per_depth.size(); ++d) {
        EXPECT_EQ(got.stats.per_depth[d].multimap_nodes,
                  expected.stats.per_depth[d].multimap_nodes);
        EXPECT_EQ(got.stats.per_depth[d].multimap_leaves,
                  expected.stats.per_depth[d].multimap_leaves);
      }
      EXPECT_EQ(got.plan.area_depths, expected.plan.area_depths);
      EXPECT_EQ(got.warnings, expected.warnings);
      // The source's columns counted from the records are the read tree's.
      MultimapStats from_tree = expected.stats, from_records = got.stats;
      addSourceStats(from_tree, *read, *expected.tree);
      addSourceStatsFromBinary(from_records, binary.data(), binary.resolution_m, binary.nodes,
                               *got.tree);
      EXPECT_EQ(from_records.source_nodes, read->size());
      EXPECT_EQ(from_records.source_leaves, from_tree.source_leaves);
      EXPECT_EQ(from_records.source_memory_bytes, read->memoryUsage());
      for (std::size_t d = 0; d < from_tree.per_depth.size(); ++d) {
        EXPECT_EQ(from_records.per_depth[d].source_nodes, from_tree.per_depth[d].source_nodes);
        EXPECT_EQ(from_records.per_depth[d].source_leaves, from_tree.per_depth[d].source_leaves);
        EXPECT_EQ(from_records.per_depth[d].reduction_percent,
                  from_tree.per_depth[d].reduction_percent);
      }
      cut += got.stats.cut_leaves;
      unknown_occupied += got.stats.unknown_occupied_leaves;
    }
    // A path far outside: refused by both; allowed, the same map at the outside depth.
    MultimapConfig config;
    const ProcessPath far = pathOf({{1e3, 1e3, 1e3}, {1e3 + 1, 1e3, 1e3}});
    EXPECT_THROW((void)buildFromBinary(binary.data(), binary.resolution_m, far, config),
                 ConfigError);
    config.allow_path_outside_map = true;
    const Multimap expected = build(*read, far, config);
    const Multimap got = buildFromBinary(binary.data(), binary.resolution_m, far, config);
    EXPECT_EQ(firstDifference(*expected.tree, *got.tree), "");
    // (The warning's extent of known space is exact here, build()'s to a tolerance.)
    ASSERT_EQ(got.warnings.size(), expected.warnings.size());
    EXPECT_NE(got.warnings.back().find("lies entirely outside the map"), std::string::npos);
  }
  EXPECT_GT(cut, 100u);
  EXPECT_GT(unknown_occupied, 10u);
  // Records that end early are an input error, not a crash.
  const BinaryOctree whole = readBinaryOctree(dir.path() / "tree0.bt");
  const std::string_view cut_short = whole.data().substr(0, whole.data().size() / 2);
  MultimapConfig allow;
  allow.allow_path_outside_map = true;
  EXPECT_THROW((void)buildFromBinary(cut_short, whole.resolution_m,
                                     randomPath(rng, *readOctree(dir.path() / "tree0.bt")), allow),
               InputError);
}

}  // namespace
}  // namespace cellmap::multimap
