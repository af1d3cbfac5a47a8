#include <gtest/gtest.h>

#include <sstream>

#include <octomap/ColorOcTree.h>

#include <fstream>

#include "pipeline/core/error.hpp"
#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/mapping/octree_stats.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

constexpr double kRes = 0.01;

/// One profile seen from (0.005, 0.005, 1.005): a line of points across the plane z = 0.005, one
/// per voxel centre, x in [-0.195, 0.195].
SensorCloud planeProfile() {
  SensorCloud cloud;
  cloud.passes = {"p"};
  ProfileInfo info;
  info.T_world_sensor.translation() = Eigen::Vector3d(0.005, 0.005, 1.005);
  cloud.profiles.push_back(info);
  for (int i = -20; i < 20; ++i)
    cloud.push(Eigen::Vector3f(0.005f + 0.01f * static_cast<float>(i), 0.005f, 0.005f), 0);
  return cloud;
}

OctomapOptions options() {
  OctomapOptions o;
  o.resolution_m = kRes;
  return o;
}

TEST(BuildOctree, SingleProfileOverAPlane) {
  const SensorCloud cloud = planeProfile();
  const OctomapResult result = buildOctree(cloud, options());
  const octomap::OcTree& tree = *result.tree;
  EXPECT_DOUBLE_EQ(tree.getResolution(), kRes);
  EXPECT_EQ(result.stats.profiles_inserted, 1u);
  EXPECT_EQ(result.stats.points_inserted, cloud.size());
  EXPECT_EQ(result.stats.points_beyond_range, 0u);
  const Eigen::Vector3d origin = cloud.origin(0);
  for (const auto& p : cloud.points) {
    const auto* hit = tree.search(p.x(), p.y(), p.z());
    ASSERT_NE(hit, nullptr);
    EXPECT_TRUE(tree.isNodeOccupied(hit)) << p.transpose();
    // Along the ray: free.
    for (const double s : {0.1, 0.3, 0.5, 0.7, 0.9}) {
      const Eigen::Vector3d q = origin + s * (p.cast<double>() - origin);
      const auto* node = tree.search(q.x(), q.y(), q.z());
      ASSERT_NE(node, nullptr) << q.transpose();
      EXPECT_FALSE(tree.isNodeOccupied(node)) << q.transpose();
    }
    // Behind the surface: unknown.
    EXPECT_EQ(tree.search(p.x(), p.y(), p.z() - 0.05), nullptr);
  }
  // Beside the fan: unknown.
  EXPECT_EQ(tree.search(0.005, 0.2, 0.5), nullptr);
}

TEST(BuildOctree, GroupsPointsByProfileWhereverTheyAre) {
  SensorCloud cloud;
  cloud.passes = {"p"};
  cloud.profiles.resize(3);
  cloud.profiles[0].T_world_sensor.translation() = Eigen::Vector3d(-0.3, 0.0, 0.8);
  cloud.profiles[1].T_world_sensor.translation() = Eigen::Vector3d(0.3, 0.1, 0.7);
  cloud.profiles[2].T_world_sensor.translation() = Eigen::Vector3d(0.0, 0.0, 2.0);  // no points
  octomap::Pointcloud scans[2];
  for (int i = 0; i < 60; ++i) {
    const std::uint32_t p = (i * 7) % 3 == 0 ? 0u : 1u;  // interleaved, not contiguous
    const Eigen::Vector3f q(-0.3f + 0.01f * static_cast<float>(i),
                            0.02f * static_cast<float>(i % 5), 0.0f);
    cloud.push(q, p);
    scans[p].push_back(q.x(), q.y(), q.z());
  }
  const OctomapResult result = buildOctree(cloud, options());
  EXPECT_EQ(result.stats.profiles_inserted, 2u);
  EXPECT_EQ(result.stats.profiles_empty, 1u);

  octomap::OcTree reference(kRes);
  for (int p = 0; p < 2; ++p) {
    const Eigen::Vector3d o = cloud.profiles[p].origin();
    reference.insertPointCloud(
        scans[p], octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                   static_cast<float>(o.z())));
  }
  reference.updateInnerOccupancy();
  EXPECT_EQ(result.tree->size(), reference.size());
  for (auto it = reference.begin_leafs(), end = reference.end_leafs(); it != end; ++it) {
    const auto* node = result.tree->search(it.getKey(), static_cast<unsigned>(it.getDepth()));
    ASSERT_NE(node, nullptr);
    EXPECT_FLOAT_EQ(node->getLogOdds(), it->getLogOdds());
  }
}

TEST(BuildOctree, MaxRangeCutsRaysAndCounts) {
  const SensorCloud cloud = planeProfile();
  OctomapOptions o = options();
  o.max_range_m = 0.5;
  const OctomapResult result = buildOctree(cloud, o);
  EXPECT_EQ(result.stats.points_beyond_range, cloud.size());
  for (const auto& p : cloud.points) EXPECT_EQ(result.tree->search(p.x(), p.y(), p.z()), nullptr);
  const auto* near_sensor = result.tree->search(0.005, 0.005, 0.8);
  ASSERT_NE(near_sensor, nullptr);
  EXPECT_FALSE(result.tree->isNodeOccupied(near_sensor));
}

/// Profiles from a sweeping sensor over a floor with a step, overlapping in many voxels, so that
/// hits and misses of different profiles meet in the same voxels (and clamp and prune).
SensorCloud sweepOverStep() {
  SensorCloud cloud;
  cloud.passes = {"p"};
  for (int k = 0; k < 30; ++k) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(k);
    info.T_world_sensor.translation() = Eigen::Vector3d(-0.15 + 0.01 * k, 0.003, 0.6);
    cloud.profiles.push_back(info);
    for (int i = -40; i <= 40; ++i) {
      const float x = static_cast<float>(-0.15 + 0.01 * k + 0.004 * i);
      const float z = x > 0.02f ? 0.081f : 0.001f;
      cloud.push(Eigen::Vector3f(x, 0.003f + 0.002f * static_cast<float>(i % 3), z),
                 static_cast<std::uint32_t>(k));
    }
  }
  return cloud;
}

TEST(BuildOctree, LazyEvaluationBuildsTheSameTree) {
  const SensorCloud cloud = sweepOverStep();
  OctomapOptions o = options();
  o.lazy_eval = false;
  const OctomapResult eager = buildOctree(cloud, o);
  o.lazy_eval = true;
  std::size_t last = 0;
  const OctomapResult lazy = buildOctree(cloud, o, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 30u);
    last = done;
  });
  EXPECT_EQ(last, 30u);
  ASSERT_EQ(lazy.tree->size(), eager.tree->size());
  std::size_t leaves = 0;
  for (auto it = lazy.tree->begin_leafs(), end = lazy.tree->end_leafs(); it != end;
       ++it, ++leaves) {
    const auto* node = eager.tree->search(it.getKey(), static_cast<unsigned>(it.getDepth()));
    ASSERT_NE(node, nullptr);
    EXPECT_FLOAT_EQ(node->getLogOdds(), it->getLogOdds());
  }
  EXPECT_GT(leaves, 1000u);
  // The files are the same bytes, too.
  std::ostringstream a, b;
  eager.tree->writeBinaryConst(a);
  lazy.tree->writeBinaryConst(b);
  EXPECT_EQ(a.str(), b.str());
}

TEST(BuildOctree, RejectsBadOptions) {
  const SensorCloud cloud = planeProfile();
  const auto keyOf = [&](OctomapOptions o) -> std::string {
    try {
      (void)buildOctree(cloud, o);
    } catch (const ConfigError& e) {
      return e.where().key;
    }
    return "no error";
  };
  OctomapOptions o = options();
  o.resolution_m = 0.0;
  EXPECT_EQ(keyOf(o), "resolution");
  o = options();
  o.prob_hit = 0.4;
  EXPECT_EQ(keyOf(o), "prob_hit");
  o = options();
  o.prob_miss = 0.6;
  EXPECT_EQ(keyOf(o), "prob_miss");
  o = options();
  o.clamping_max = 0.05;
  EXPECT_EQ(keyOf(o), "clamping_max");
}

/// A realistic profile geometry at the paper's resolution: 640 points per profile, 0.3 m range,
/// 3.2 mm voxels; prints the insertion rate.
TEST(BuildOctree, InsertionThroughput) {
  SensorCloud cloud;
  cloud.passes = {"p"};
  const int profiles = 60;
  for (int p = 0; p < profiles; ++p) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(p);
    info.T_world_sensor.translation() = Eigen::Vector3d(0.0, 0.002 * p, 0.3);
    cloud.profiles.push_back(info);
    for (int c = 0; c < 640; ++c)
      cloud.push(Eigen::Vector3f(-0.1f + 0.2f * static_cast<float>(c) / 640.0f,
                                 0.002f * static_cast<float>(p),
                                 0.002f * std::sin(0.05f * static_cast<float>(c))),
                 static_cast<std::uint32_t>(p));
  }
  const OctomapResult result = buildOctree(cloud, OctomapOptions{});
  EXPECT_EQ(result.stats.points_inserted, cloud.size());
  std::cout << "[          ] inserted " << result.stats.points_inserted << " points (" << profiles
            << " profiles, 0.3 m rays, 3.2 mm) in " << result.stats.seconds
            << " s = " << result.stats.points_per_second << " points/s\n";
}

TEST(OctreeStats, CountsSumToTheTree) {
  const OctomapResult result = buildOctree(planeProfile(), options());
  const octomap::OcTree& tree = *result.tree;
  const OctreeStats s = octreeStats(tree);
  EXPECT_DOUBLE_EQ(s.resolution_m, kRes);
  EXPECT_EQ(s.tree_depth, 16u);
  ASSERT_EQ(s.per_depth.size(), 17u);
  std::size_t nodes = 0, leaves = 0;
  for (const auto& d : s.per_depth) {
    nodes += d.nodes;
    leaves += d.leaves;
    EXPECT_EQ(d.leaves, d.occupied_leaves + d.free_leaves);
    EXPECT_DOUBLE_EQ(d.voxel_size_m, kRes * std::pow(2.0, 16 - static_cast<int>(d.depth)));
  }
  EXPECT_EQ(s.per_depth[0].nodes, 1u);
  EXPECT_EQ(nodes, tree.size());
  EXPECT_EQ(s.nodes, tree.size());
  EXPECT_EQ(leaves, tree.getNumLeafNodes());
  EXPECT_EQ(s.leaves, leaves);
  EXPECT_EQ(s.occupied_leaves, 40u);  // one per point, at full depth
  EXPECT_EQ(s.per_depth[16].occupied_leaves, 40u);
  EXPECT_EQ(s.memory_bytes, tree.memoryUsage());
  EXPECT_FALSE(s.empty);
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  EXPECT_NEAR(s.bbox_min.x(), x0, 1e-9);
  EXPECT_NEAR(s.bbox_min.z(), z0, 1e-9);
  EXPECT_NEAR(s.bbox_max.y(), y1, 1e-9);
  EXPECT_NEAR(s.bbox_max.z(), z1, 1e-9);
  EXPECT_LE(s.bbox_min.z(), 0.0 + 1e-9);
  EXPECT_GE(s.bbox_max.z(), 1.0);

  const nlohmann::json j = toJson(s);
  EXPECT_EQ(j["nodes"].get<std::size_t>(), tree.size());
  EXPECT_EQ(j["per_depth"].size(), 17u);
  EXPECT_EQ(j["per_depth"][16]["occupied_leaves"].get<std::size_t>(), 40u);
  EXPECT_TRUE(j.contains("bbox_m"));
  const std::string table = formatStatsTable(s);
  EXPECT_NE(table.find("depth"), std::string::npos);
  EXPECT_NE(table.find("10.0 mm"), std::string::npos) << table;
  EXPECT_NE(table.find(std::to_string(tree.size())), std::string::npos);
}

TEST(OctreeStats, EmptyTree) {
  const octomap::OcTree tree(0.05);
  const OctreeStats s = octreeStats(tree);
  EXPECT_TRUE(s.empty);
  EXPECT_EQ(s.nodes, 0u);
  EXPECT_EQ(s.per_depth.size(), 17u);
  EXPECT_FALSE(toJson(s).contains("bbox_m"));
  EXPECT_NE(formatStatsTable(s).find("none"), std::string::npos);
}

TEST(ReadOctree, ReadsBothFormats) {
  test::TempDir dir;
  const OctomapResult built = buildOctree(planeProfile(), options());
  {
    std::ofstream bt(dir / "m.bt", std::ios::binary);
    ASSERT_TRUE(built.tree->writeBinaryConst(bt));
    std::ofstream ot(dir / "m.ot", std::ios::binary);
    ASSERT_TRUE(built.tree->write(ot));
  }
  for (const char* name : {"m.bt", "m.ot"}) {
    const auto tree = readOctree(dir / name);
    ASSERT_NE(tree, nullptr);
    EXPECT_EQ(tree->size(), built.tree->size()) << name;
    EXPECT_DOUBLE_EQ(tree->getResolution(), kRes);
  }
}

TEST(ReadOctree, EmptyTrees) {
  test::TempDir dir;
  const octomap::OcTree empty(0.25);
  {
    std::ofstream bt(dir / "e.bt", std::ios::binary);
    ASSERT_TRUE(empty.writeBinaryConst(bt));
    std::ofstream ot(dir / "e.ot", std::ios::binary);
    ASSERT_TRUE(empty.write(ot));
  }
  for (const char* name : {"e.bt", "e.ot"}) {
    const auto tree = readOctree(dir / name);
    EXPECT_EQ(tree->size(), 0u) << name;
    EXPECT_DOUBLE_EQ(tree->getResolution(), 0.25) << name;
  }
}

TEST(ReadOctree, ClearErrors) {
  test::TempDir dir;
  const auto expectError = [](const std::filesystem::path& file, const std::string& what) {
    try {
      (void)readOctree(file);
      ADD_FAILURE() << "no error for " << file;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().file, file.string());
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expectError(dir / "missing.bt", "does not exist");
  test::writeFile(dir / "map.txt", "x");
  expectError(dir / "map.txt", ".bt (binary) or .ot");
  test::writeFile(dir / "garbage.bt", "this is not an octree\n");
  expectError(dir / "garbage.bt", "not a valid OctoMap binary");
  test::writeFile(dir / "garbage.ot", "this is not an octree\n");
  expectError(dir / "garbage.ot", "not a valid OctoMap file");

  // Truncated files of a real tree.
  const OctomapResult built = buildOctree(planeProfile(), options());
  std::ostringstream bt, ot;
  built.tree->writeBinaryConst(bt);
  built.tree->write(ot);
  for (const double keep : {0.2, 0.5, 0.9, 0.999}) {
    test::writeFile(dir / "cut.bt",
                    bt.str().substr(0, static_cast<std::size_t>(bt.str().size() * keep)));
    expectError(dir / "cut.bt", "truncated");
    test::writeFile(dir / "cut.ot",
                    ot.str().substr(0, static_cast<std::size_t>(ot.str().size() * keep)));
    expectError(dir / "cut.ot", "truncated");
  }
  // Corrupt data after a good header: every byte 0xff (all children inner, no end).
  const std::string ot_text = ot.str();
  const auto data_at = ot_text.find("\ndata\n") + 6;
  test::writeFile(dir / "ff.ot",
                  ot_text.substr(0, data_at) + std::string(ot_text.size() - data_at, '\xff'));
  expectError(dir / "ff.ot", "corrupt");
  const std::string bt_text = bt.str();
  const auto bt_data_at = bt_text.find("\ndata\n") + 6;
  test::writeFile(dir / "ff.bt",
                  bt_text.substr(0, bt_data_at) + std::string(bt_text.size() - bt_data_at, '\xff'));
  expectError(dir / "ff.bt", "corrupt");

  // An .ot of another tree type.
  octomap::ColorOcTree color(0.1);
  color.updateNode(octomap::point3d(0.1f, 0.2f, 0.3f), true);
  ASSERT_TRUE(color.write((dir / "color.ot").string()));
  expectError(dir / "color.ot", "ColorOcTree, not an OcTree");
}

TEST(OctreeOnRealData, Geb079Stats) {
  CELLMAP_REQUIRE_SHARED_DATA(dir, "octomaps");
  const auto tree = readOctree(dir / "geb079.bt");
  const OctreeStats s = octreeStats(*tree);
  EXPECT_DOUBLE_EQ(s.resolution_m, 0.08);
  EXPECT_EQ(s.nodes, 532566u);
  EXPECT_EQ(s.nodes, tree->size());
  std::size_t nodes = 0, leaves = 0;
  for (const auto& d : s.per_depth) {
    nodes += d.nodes;
    leaves += d.leaves;
  }
  EXPECT_EQ(nodes, tree->size());
  EXPECT_EQ(leaves, tree->getNumLeafNodes());
  EXPECT_EQ(s.occupied_leaves + s.free_leaves, s.leaves);
  EXPECT_GT(s.occupied_leaves, 0u);
  // Pruned: coarse free leaves exist.
  std::size_t coarse = 0;
  for (unsigned d = 0; d < 16; ++d) coarse += s.per_depth[d].leaves;
  EXPECT_GT(coarse, 0u);
  std::cout << formatStatsTable(s);
}

}  // namespace
}  // namespace cellmap
