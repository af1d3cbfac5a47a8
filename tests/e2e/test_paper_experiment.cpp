// config/paper_experiment.md, the seed paper's experiment on datasets/box_on_pallet: every node
// count, reduction and memory size it states is read from the document and compared with the run
// that makes it (issue 14, "no drift").
// - Table 1 and the sentences on it: config/multimap_case1.yaml and multimap_case2.yaml, run as
//   `cellmap run` runs them (their multimapN_stats.json and report.json).
// - Table 2's maps: the same configs with the radius outlier filter bench_planning
//   --remove-outliers applies after the voxel grid (5 mm, 3 neighbours), and the stray voxels the
//   default map's plans hit: occupied on the map without it, gone on the map with it.
// Each test runs its two configs once, in-process (about 15 s a test on the shared 2-core machine).
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "pipeline/process_path_io.hpp"
#include "pipeline/runner.hpp"
#include "stages/all_stages.hpp"
#include "stages/mapping/octree_io.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const char* const kDoc = "config/paper_experiment.md";

json readJson(const fs::path& file) { return json::parse(test::readFile(file)); }

/// One run of a multimap_caseN config: its three Multimaps' statistics and the map's.
struct CaseRun {
  std::vector<json> multimaps;  ///< multimap1..3_stats.json
  json octree;                  ///< report.json: map.octomap's `octree`
  json load;                    ///< report.json: profiles.load's stats
  fs::path map;                 ///< the exported map.bt

  /// The Multimap's `per_depth` entry of `depth` (of Multimap `n`, 1-based).
  [[nodiscard]] const json& depth(int n, int depth) const {
    for (const auto& d : multimaps.at(static_cast<std::size_t>(n - 1)).at("per_depth"))
      if (d.at("depth") == depth) return d;
    throw std::runtime_error("no depth " + std::to_string(depth));
  }
};

/// Runs `config` (a config file of the source tree, or a rewritten copy) into `out`.
CaseRun runCase(const fs::path& config, const fs::path& out) {
  Registry registry;
  registerAllStages(registry);
  Plan plan = loadPlan(registry, config, {}, out);
  (void)runPlan(plan, RunOptions{false});
  CaseRun run;
  for (int n = 1; n <= 3; ++n)
    run.multimaps.push_back(readJson(out / ("multimap" + std::to_string(n) + "_stats.json")));
  const json report = readJson(out / "report.json");
  for (const auto& stage : report.at("stages")) {
    if (stage.at("name") == "map.octomap") run.octree = stage.at("stats").at("octree");
    if (stage.at("name") == "profiles.load") run.load = stage.at("stats");
  }
  run.map = out / "map.bt";
  return run;
}

/// multimap_caseN.yaml with bench_planning --remove-outliers' filter after the voxel grid,
/// written to `dir` with its dataset paths made absolute.
fs::path withRadiusOutlierFilter(int test_case, const fs::path& dir) {
  const std::string name = "multimap_case" + std::to_string(test_case) + ".yaml";
  std::string text = test::readFile(test::sourceDir() / "config" / name);
  const std::string datasets = (test::sourceDir() / "datasets").string();
  for (auto at = text.find("../datasets"); at != std::string::npos; at = text.find("../datasets"))
    text.replace(at, 11, datasets);
  const std::string grid = "    leaf_size: 1 mm\n";
  const auto at = text.find(grid);
  if (at == std::string::npos) throw std::runtime_error(name + " has no 1 mm voxel grid");
  text.insert(at + grid.size(),
              "  - stage: filter.radius_outlier\n    radius: 5 mm\n    min_neighbours: 3\n");
  return test::writeFile(dir / name, text);
}

/// A cell "357 (53.9 %)": the count agrees with `nodes`, the bracket (if any) with `reduction`;
/// a cell without one states no reduction, so there is none (or nothing is left to reduce).
void expectCountCell(const std::string& where, const std::string& cell, const json& depth) {
  const double nodes = depth.at("multimap_nodes").get<double>();
  const double reduction = depth.at("reduction_percent").get<double>();
  EXPECT_TRUE(test::agrees(cell, nodes))
      << where << ": the doc states " << cell << ", the run " << nodes << " nodes";
  const auto open = cell.find('(');
  if (open == std::string::npos) {
    EXPECT_TRUE(reduction == 0.0 || nodes == 0.0)
        << where << ": the doc states no reduction, the run " << reduction << " %";
  } else {
    EXPECT_TRUE(test::agrees(cell.substr(open + 1), reduction))
        << where << ": the doc states " << cell << ", the run " << reduction << " %";
  }
}

/// "210.2 MB", "60.0 kB", "60 kB of 210 MB": its leading number agrees with `bytes` in the unit
/// that follows it.
void expectMemoryCell(const std::string& where, const std::string& cell, double bytes) {
  const auto kb = cell.find("kB");
  const auto mb = cell.find("MB");
  ASSERT_TRUE(kb != std::string::npos || mb != std::string::npos) << where << ": " << cell;
  const double unit = mb < kb ? 1e6 : 1e3;
  EXPECT_TRUE(test::agrees(cell, bytes / unit))
      << where << ": the doc states " << cell << ", the run " << bytes << " bytes";
}

/// Table 1's table for one test case, every cell against that case's run.
void expectTable1(const test::Doc& doc, const std::string& heading, const CaseRun& run) {
  const json& source = run.multimaps.at(0);
  for (int d = 7; d <= 16; ++d) {
    const std::string first = std::to_string(d) + " (" + std::to_string(d - 6) + ")";
    const auto cells = doc.row(heading, first);
    ASSERT_EQ(cells.size(), 6u) << heading << ": no row " << first;
    const std::string where = heading + " depth " + std::to_string(d);
    const json& depth = run.depth(1, d);
    EXPECT_TRUE(test::agrees(cells[1], depth.at("voxel_m").get<double>() * 1e3))
        << where << ": " << cells[1];
    EXPECT_TRUE(test::agrees(cells[2], depth.at("source_nodes").get<double>()))
        << where << ": the doc states " << cells[2] << ", the run " << depth.at("source_nodes");
    for (int n = 1; n <= 3; ++n)
      expectCountCell(where + " Multimap " + std::to_string(n), cells[2 + n], run.depth(n, d));
  }
  const auto all = doc.row(heading, "all");
  ASSERT_EQ(all.size(), 6u) << heading << ": no row all";
  EXPECT_TRUE(test::agrees(all[2], source.at("source_nodes").get<double>())) << all[2];
  for (int n = 1; n <= 3; ++n)
    EXPECT_TRUE(test::agrees(all[2 + n], run.multimaps[n - 1].at("multimap_nodes").get<double>()))
        << heading << " all, Multimap " << n << ": " << all[2 + n];
  const auto memory = doc.row(heading, "memory");
  ASSERT_EQ(memory.size(), 6u) << heading << ": no row memory";
  expectMemoryCell(heading + " memory", memory[2], source.at("source_memory_bytes"));
  for (int n = 1; n <= 3; ++n)
    expectMemoryCell(heading + " memory, Multimap " + std::to_string(n), memory[2 + n],
                     run.multimaps[n - 1].at("multimap_memory_bytes"));
}

/// The 25.6 mm depth's reduction of Multimap `n` (its finest kept depth, d_min).
double finestReduction(const CaseRun& run, int n) {
  const int d_min = run.multimaps.at(static_cast<std::size_t>(n - 1)).at("d_min");
  return run.depth(n, d_min).at("reduction_percent");
}

/// The 3.2 mm voxel of `map` that holds `point`, and whether it is occupied there.
struct Voxel {
  octomap::point3d centre;
  bool occupied = false;
};
Voxel voxelAt(const octomap::OcTree& map, const octomap::point3d& point) {
  const octomap::OcTreeKey key = map.coordToKey(point);
  const octomap::OcTreeNode* node = map.search(key);
  return {map.keyToCoord(key), node && map.isNodeOccupied(node)};
}

/// The point "(0.002, −0.194, 0.472) m" the doc states after `before` (the coordinates as
/// written, empty if it no longer does).
std::vector<std::string> coordinatesAfter(const test::Doc& doc, const std::string& before) {
  // The minus sign U+2212 is three bytes: "−?" would make only its last one optional.
  const std::string number = "((?:−)?[0-9.]+)";
  return doc.numbers(before + " \\(" + number + ", " + number + ", " + number + "\\) m");
}
octomap::point3d pointOf(const std::vector<std::string>& stated) {
  return {static_cast<float>(test::leadingNumber(stated.at(0))),
          static_cast<float>(test::leadingNumber(stated.at(1))),
          static_cast<float>(test::leadingNumber(stated.at(2)))};
}

/// The sentences of Table 2's preamble that name a stray voxel.
const char* const kStrayVoxels[] = {"case 1's torch meets an occupied 3.2 mm voxel at",
                                    "case 2's one at", "case 1's first was one at"};

TEST(PaperExperiment, Table1IsWhatTheTwoCaseConfigsMake) {
  const test::TempDir dir;
  const CaseRun case1 = runCase(test::sourceDir() / "config/multimap_case1.yaml", dir / "case1");
  const CaseRun case2 = runCase(test::sourceDir() / "config/multimap_case2.yaml", dir / "case2");
  const test::Doc doc(kDoc);

  // The dataset and the three depth plans.
  doc.expect("four line-laser passes, ([0-9]+) k points",
             case1.load.at("points_kept").get<double>() / 1e3);
  for (int n = 1; n <= 3; ++n) {
    const auto cells = doc.row("Three parametrizations", "Multimap " + std::to_string(n));
    ASSERT_EQ(cells.size(), 4u) << "Multimap " << n;
    const std::regex plan("→ ([0-9.]+) mm \\(([0-9]+)\\)");
    for (const CaseRun* run : {&case1, &case2}) {
      const json& s = run->multimaps[n - 1];
      std::smatch m;
      ASSERT_TRUE(std::regex_search(cells[2], m, plan)) << cells[2];
      EXPECT_TRUE(test::agrees(m[1], s.at("areas").at(0).at("voxel_m").get<double>() * 1e3))
          << cells[2];
      EXPECT_EQ(std::stoi(m[2]), s.at("d_min").get<int>()) << cells[2];
      ASSERT_TRUE(std::regex_search(cells[3], m, plan)) << cells[3];
      EXPECT_TRUE(test::agrees(m[1], s.at("voxel_out_m").get<double>() * 1e3)) << cells[3];
      EXPECT_EQ(std::stoi(m[2]), s.at("d_out").get<int>()) << cells[3];
    }
  }

  // Table 1, cell by cell.
  expectTable1(doc, "**Test case 1** (along the edge)", case1);
  expectTable1(doc, "**Test case 2** (into the box)", case2);
  const auto kept = doc.numbers("finest kept depth\\*\\* \\(([0-9.]+) mm");
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_TRUE(test::agrees(kept[0],
                           case1.multimaps[0].at("areas").at(0).at("voxel_m").get<double>() * 1e3));
  const std::string reduction = "The reduction at the finest kept depth";
  const std::pair<const char*, const CaseRun*> ours[] = {{"cellmap, case 1", &case1},
                                                         {"cellmap, case 2", &case2}};
  for (const auto& [row, run] : ours) {
    const auto cells = doc.row(reduction, row);
    ASSERT_EQ(cells.size(), 4u) << row;
    for (int n = 1; n <= 3; ++n)
      EXPECT_TRUE(test::agrees(cells[n], finestReduction(*run, n)))
          << row << ", Multimap " << n << ": the doc states " << cells[n] << ", the run "
          << finestReduction(*run, n);
  }

  // The sentences built on it.
  const int d_out3 = case1.multimaps[2].at("d_out");
  doc.expect("its `d_out` is ([0-9]+)", d_out3);
  for (const CaseRun* run : {&case1, &case2})
    EXPECT_EQ(run->depth(3, d_out3).at("multimap_nodes"), run->depth(3, d_out3).at("source_nodes"))
        << "Multimap 3 keeps every node of its d_out";
  double nodes_min = 1e18, nodes_max = 0, bytes_min = 1e18, bytes_max = 0;
  for (const CaseRun* run : {&case1, &case2})
    for (const json& s : run->multimaps) {
      nodes_min = std::min(nodes_min, s.at("multimap_nodes").get<double>());
      nodes_max = std::max(nodes_max, s.at("multimap_nodes").get<double>());
      bytes_min = std::min(bytes_min, s.at("multimap_memory_bytes").get<double>());
      bytes_max = std::max(bytes_max, s.at("multimap_memory_bytes").get<double>());
    }
  const std::string replace =
      "The Multimaps replace ([0-9.]+) M nodes \\(([0-9]+) MB\\) by ([0-9.]+)–([0-9.]+) k nodes "
      "\\(([0-9]+)–([0-9]+) kB\\)";
  const json& source = case1.multimaps[0];
  doc.expect(replace, source.at("source_nodes").get<double>() / 1e6, 1);
  doc.expect(replace, source.at("source_memory_bytes").get<double>() / 1e6, 2);
  doc.expect(replace, nodes_min / 1e3, 3);
  doc.expect(replace, nodes_max / 1e3, 4);
  doc.expect(replace, bytes_min / 1e3, 5);
  doc.expect(replace, bytes_max / 1e3, 6);
  doc.expect("Our OctoMap has ([0-9.]+) k nodes at 25.6 mm",
             case1.depth(1, 13).at("source_nodes").get<double>() / 1e3);
  doc.expect("\\(([0-9.]+) M free leaves\\)", case1.octree.at("free_leaves").get<double>() / 1e6);
  const std::string wider =
      "Multimap 2 reduces more than the paper's\\*\\* \\(([0-9.]+) / ([0-9.]+) %";
  doc.expect(wider, finestReduction(case1, 2), 1);
  doc.expect(wider, finestReduction(case2, 2), 2);
  // Multimap 1 against the paper's row of the same table: "agree within 0.6 %".
  double worst = 0;
  const std::pair<const char*, const CaseRun*> papers[] = {{"paper, case 1", &case1},
                                                           {"paper, case 2", &case2}};
  for (const auto& [row, run] : papers) {
    const auto paper = doc.row(reduction, row);
    ASSERT_EQ(paper.size(), 4u) << row;
    worst = std::max(worst, std::abs(finestReduction(*run, 1) - test::leadingNumber(paper[1])));
  }
  doc.expect("the numbers agree within ([0-9.]+) %", worst);

  // The bench_multimap table's Multimaps are case 1's, built from that run's map.
  const std::string bench = "Build times and memory";
  for (int n = 1; n <= 3; ++n) {
    const auto cells = doc.row(bench, "Multimap " + std::to_string(n));
    ASSERT_EQ(cells.size(), 7u) << bench << ": Multimap " << n;
    EXPECT_TRUE(test::agrees(cells[1], case1.multimaps[n - 1].at("multimap_nodes").get<double>()))
        << bench << ", Multimap " << n << ": " << cells[1];
    expectMemoryCell(bench + ", Multimap " + std::to_string(n), cells[6],
                     case1.multimaps[n - 1].at("multimap_memory_bytes"));
  }
  doc.expect("M nodes instead of ([0-9.]+) M", source.at("source_nodes").get<double>() / 1e6);
  doc.expect("on case 1's map of Table 1 \\(([0-9.]+) M nodes",
             source.at("source_nodes").get<double>() / 1e6);

  // The stray voxels the plans on this map hit (Table 2's preamble): occupied here.
  const auto map = readOctree(case1.map);
  // Case 1's path is level: "above the path" is above its first waypoint.
  const ProcessPath edge =
      readProcessPath(test::sourceDir() / "datasets/box_on_pallet/paths/case1_edge_world.yaml");
  const double path_z = edge.waypoints.at(0).position.z();
  doc.expect("−y wall, ([0-9]+) mm long",
             (edge.waypoints.at(1).position - edge.waypoints.at(0).position).norm() * 1e3);
  for (const char* before : kStrayVoxels) {
    const auto stated = coordinatesAfter(doc, before);
    ASSERT_EQ(stated.size(), 3u) << kDoc << " no longer states the voxel after '" << before << "'";
    const Voxel voxel = voxelAt(*map, pointOf(stated));
    EXPECT_TRUE(voxel.occupied) << before << " " << pointOf(stated);
    for (int k = 0; k < 3; ++k)
      EXPECT_TRUE(test::agrees(stated[k], voxel.centre(k)))
          << before << ": the doc states " << stated[k] << ", the voxel's centre is "
          << voxel.centre;
    if (before == kStrayVoxels[0])
      doc.expect("([0-9]+) mm above the path", (voxel.centre.z() - path_z) * 1e3);
  }
}

TEST(PaperExperiment, Table2sMapIsTheCaseConfigsWithTheRadiusOutlierFilter) {
  const test::TempDir dir;
  const CaseRun case1 = runCase(withRadiusOutlierFilter(1, dir.path()), dir / "case1");
  const CaseRun case2 = runCase(withRadiusOutlierFilter(2, dir.path()), dir / "case2");
  const test::Doc doc(kDoc);

  doc.expect("neighbours; ([0-9.]+) M nodes instead of",
             case1.octree.at("nodes").get<double>() / 1e6);
  const std::string table = "Times in s; \"vs full\"";
  const auto full = doc.row(table, "1");
  ASSERT_GE(full.size(), 2u);
  EXPECT_TRUE(test::agrees(full[1].substr(full[1].find('(') + 1),
                           case1.octree.at("nodes").get<double>() / 1e6))
      << full[1];
  const std::pair<int, const CaseRun*> cases[] = {{1, &case1}, {2, &case2}};
  for (const auto& [c, run] : cases) {
    for (int n = 1; n <= 3; ++n) {
      const std::string name = "Multimap " + std::to_string(n) + "-" + std::to_string(c);
      const auto numbers =
          doc.numbers("\\| " + std::to_string(c) + " \\| " + name + " \\(([0-9][0-9 ]*)\\)");
      ASSERT_EQ(numbers.size(), 1u) << kDoc << ": Table 2 has no row " << name;
      const double nodes = run->multimaps[n - 1].at("multimap_nodes");
      EXPECT_TRUE(test::agrees(numbers[0], nodes))
          << name << ": the doc states " << numbers[0] << " nodes, the run made " << nodes;
    }
  }

  // The stray voxels the default map's plans hit are gone from this map.
  const auto map = readOctree(case1.map);
  for (const char* before : kStrayVoxels) {
    const auto stated = coordinatesAfter(doc, before);
    ASSERT_EQ(stated.size(), 3u) << kDoc << " no longer states the voxel after '" << before << "'";
    EXPECT_FALSE(voxelAt(*map, pointOf(stated)).occupied) << before << " " << pointOf(stated);
  }
}

}  // namespace
}  // namespace cellmap
