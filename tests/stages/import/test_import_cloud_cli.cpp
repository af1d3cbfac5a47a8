// `cellmap import cloud` end to end, as a user runs it: cellmap's own cloud.pcd of a default run
// imported again with its per-point origins maps to the same OctoMap, and the real openlmd cloud
// (no origins, metres) maps with map.endpoints while map.octomap refuses it.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "tests/support/cli_run.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;
using test::cellmapCli;
using test::TempDir;
using test::writeFile;

/// Of the occupied leaves of `a` (at their centres), the fraction occupied in `b`.
double occupiedAgreement(const octomap::OcTree& a, const octomap::OcTree& b) {
  std::size_t occupied = 0, agree = 0;
  for (auto it = a.begin_leafs(); it != a.end_leafs(); ++it) {
    if (!a.isNodeOccupied(*it)) continue;
    ++occupied;
    const octomap::OcTreeNode* n = b.search(it.getCoordinate());
    agree += n != nullptr && b.isNodeOccupied(n);
  }
  return occupied == 0 ? 0.0 : static_cast<double>(agree) / static_cast<double>(occupied);
}

nlohmann::json readJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

TEST(ImportCloudCli, DefaultRunsCloudImportedBackMapsToTheSameOctree) {
  TempDir dir;
  const fs::path first = dir / "default";
  const auto run = cellmapCli("-q run " + (test::sourceDir() / "config" / "default.yaml").string() +
                              " --output " + first.string());
  // The default run's verdict is not this test's business; its cloud and map are.
  ASSERT_TRUE(fs::exists(first / "cloud.pcd") && fs::exists(first / "map.bt")) << run.out;

  const auto imported =
      cellmapCli("import cloud " + (first / "cloud.pcd").string() + " -o " + (dir / "rt").string());
  ASSERT_EQ(imported.code, 0) << imported.out;
  EXPECT_NE(imported.out.find("origins: per_point"), std::string::npos) << imported.out;

  // The same map.octomap keys as the first run.
  nlohmann::json octomap_config;
  const nlohmann::json report = readJson(first / "report.json");  // a temporary's [] would dangle
  for (const auto& s : report["stages"])
    if (s["name"] == "map.octomap") octomap_config = s["config"];
  ASSERT_FALSE(octomap_config.is_null());
  std::string keys;
  for (const auto& [k, v] : octomap_config.items()) {
    if (k == "method" || k == "threads") continue;
    keys +=
        "    " + k + ": " +
        (v.is_number_float() && k == "resolution"  ? std::to_string(v.get<double>() * 1e3) + " mm"
         : v.is_number_float() && k == "max_range" ? std::to_string(v.get<double>()) + " m"
                                                   : v.dump()) +
        "\n";
  }
  const fs::path config = writeFile(
      dir / "rt.yaml", "dataset: rt\nstages:\n  - stage: profiles.load\n  - stage: map.octomap\n" +
                           keys + "  - stage: export.octree\n    files: [map.bt]\n");
  const auto second =
      cellmapCli("-q run " + config.string() + " --output " + (dir / "second").string());
  ASSERT_EQ(second.code, 0) << second.out << keys;

  const octomap::OcTree a((first / "map.bt").string());
  const octomap::OcTree b((dir / "second" / "map.bt").string());
  const double ab = occupiedAgreement(a, b), ba = occupiedAgreement(b, a);
  std::cout << "round trip: " << a.size() << " vs " << b.size() << " nodes; occupied leaves "
            << ab * 100 << " % of the first run's occupied in the second, " << ba * 100
            << " % the other way\n";
  // Measured: 100 % both ways (the same bytes: the groups of equal origins are the profiles).
  EXPECT_GE(ab, 0.999);
  EXPECT_GE(ba, 0.999);
}

TEST(ImportCloudCli, OriginLengthsTakeOneUnitForAllOrOneEach) {
  TempDir dir;
  const fs::path cloud =
      writeFile(dir / "scan.ply",
                "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n");
  const std::vector<std::string> origins = {"0 0 1.5 m", "0m 0mm 1500mm"};
  for (const auto& origin : origins) {
    const fs::path out = dir / ("ds" + std::to_string(origin.size()));
    const auto r = cellmapCli("import cloud " + cloud.string() + " -o " + out.string() +
                              " --origin " + origin + " --range 1cm 5m");
    ASSERT_EQ(r.code, 0) << r.out;
    const std::string yaml = test::readFile(out / "dataset.yaml");
    EXPECT_NE(yaml.find("origin: [0 m, 0 m, 1.5 m]"), std::string::npos) << origin << "\n" << yaml;
    EXPECT_NE(yaml.find("range: [0.01 m, 5 m]"), std::string::npos) << yaml;
    EXPECT_NE(yaml.find("origins: fixed"), std::string::npos) << yaml;
    EXPECT_NE(test::readFile(out / "README.md").find("--origin"), std::string::npos);
  }
}

TEST(ImportCloudCli, OpenlmdCloudWithoutOriginsMapsByEndpointsAndOctomapRefuses) {
  const fs::path shared = test::sharedData("openlmd_robot_linescan");
  if (shared.empty() || !fs::exists(shared / "downsampled.pcd"))
    GTEST_SKIP() << "../shared/data/openlmd_robot_linescan/downsampled.pcd is absent";
  TempDir dir;
  const auto imported = cellmapCli("import cloud " + (shared / "downsampled.pcd").string() +
                                   " -o " + (dir / "ds").string());
  ASSERT_EQ(imported.code, 0) << imported.out;
  EXPECT_NE(imported.out.find("74983 points (74983 valid), origins: none"), std::string::npos)
      << imported.out;
  EXPECT_NE(imported.out.find("map it with map.endpoints"), std::string::npos) << imported.out;

  const std::string stages = "dataset: ds\nstages:\n  - stage: profiles.load\n";
  const fs::path endpoints = writeFile(
      dir / "endpoints.yaml", stages +
                                  "  - stage: map.endpoints\n    resolution: 2 mm\n  - stage: "
                                  "export.cloud\n    files: [cloud.pcd]\n  - stage: "
                                  "export.octree\n    files: [map.bt]\n");
  const auto run = cellmapCli("run " + endpoints.string() + " --output " + (dir / "ep").string());
  ASSERT_EQ(run.code, 0) << run.out;
  const octomap::OcTree tree((dir / "ep" / "map.bt").string());
  std::size_t occupied = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
    occupied += tree.isNodeOccupied(*it);
  std::cout << "openlmd: " << occupied << " occupied leaves at 2 mm from 74983 points\n";
  EXPECT_GT(occupied, 1000u);
  // The exported cloud has no origins to invent: no vp fields.
  const std::string head = test::readFile(dir / "ep" / "cloud.pcd").substr(0, 200);
  EXPECT_EQ(head.find("vp_x"), std::string::npos) << head;

  const fs::path octomap =
      writeFile(dir / "octomap.yaml", stages + "  - stage: map.octomap\n    resolution: 2 mm\n");
  const auto refused = cellmapCli("run " + octomap.string() + " --output " + (dir / "oc").string());
  EXPECT_EQ(refused.code, 2) << refused.out;
  EXPECT_NE(refused.out.find("pass 'downsampled') has no sensor origins"), std::string::npos)
      << refused.out;
  EXPECT_NE(refused.out.find("map.endpoints"), std::string::npos) << refused.out;
  EXPECT_FALSE(fs::exists(dir / "oc" / "map.bt"));
}

}  // namespace
}  // namespace cellmap
