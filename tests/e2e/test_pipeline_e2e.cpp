// End to end: a tiny simulated box-on-pallet recording through the whole pipeline, checked on the
// octree itself — the box's rim and floor occupied, the air above and inside it free, the inside
// of the closed pallet blocks unknown — and on the files every OctoMap and PCL tool opens.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "pipeline/runner.hpp"
#include "stages/all_stages.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/multimap/guarantees.hpp"
#include "stages/multimap/multimap.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/test_support.hpp"
#include "tools/simulator/mesh_gen.hpp"
#include "tools/simulator/simulate.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kResolution = 0.008;

/// The box on the pallet, as in datasets/box_on_pallet, with a sparse sensor and no outliers (an
/// outlier ray may legitimately carve through a solid, which would blur the unknown check).
fs::path writeScene(const fs::path& dir) {
  sim::writeStl(dir / "floor.stl", sim::makeFloor(3.0));
  sim::writeStl(dir / "pallet.stl", sim::makeEurPallet());
  sim::writeStl(dir / "box.stl", sim::makeOpenBox());
  return test::writeFile(dir / "scene.yaml", R"(
name: tiny_box_on_pallet
seed: 7
meshes:
  floor: {file: floor.stl, units: m, T_world_floor: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}}
  pallet: {file: pallet.stl, units: m, T_world_pallet: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}}
  box: {file: box.stl, units: m, T_world_box: {position: [0.04, -0.03, 0.144], orientation: [0, 0, 0.0697565, 0.9975641]}}
part:
  mesh: box
sensor:
  points_per_profile: 200
  field_width: 500 mm
  standoff: 550 mm
  measuring_range: 500 mm
  triangulation_angle: 25 deg
  profile_rate_hz: 500
  range_noise: 0.15 mm
  outlier_rate: 0
robot:
  T_flange_sensor: {position: [0.0, 0.05, 0.15], orientation: [0, 0, 0.7071068, 0.7071068]}
  pose_rate_hz: 250
  time_offset: 0.0137
passes:
  - name: down
    sweep: line
    start: [-0.65, -0.03, 0.75]
    end: [0.65, -0.03, 0.75]
    speed_mm_s: 2500
    sensor_z: [0, 0, -1]
    sensor_x: [0, 1, 0]
  - name: ahead
    sweep: line
    start: [-0.75, -0.03, 0.75]
    end: [0.10, -0.03, 0.75]
    speed_mm_s: 2500
    sensor_z: [0.5, 0, -0.8660254]
    sensor_x: [0, -1, 0]
)");
}

std::string configText(const fs::path& dataset) {
  return "dataset: " + dataset.string() +
         "\noutput: out\nstages:\n"
         "  - stage: profiles.load\n"
         "  - stage: filter.crop_box\n"
         "    min: [-0.9 m, -0.7 m, -0.05 m]\n"
         "    max: [0.9 m, 0.7 m, 1.0 m]\n"
         "  - stage: filter.voxel_grid\n"
         "    leaf_size: 2 mm\n"
         "  - stage: map.octomap\n"
         "    resolution: 8 mm\n"
         "    lazy_eval: true\n"
         "  - stage: export.cloud\n"
         "    files: [cloud.pcd, cloud.ply]\n"
         "  - stage: export.octree\n";
}

enum class Voxel { Unknown, Free, Occupied };

Voxel voxelAt(const octomap::OcTree& tree, const Eigen::Vector3d& p) {
  const auto* node = tree.search(p.x(), p.y(), p.z());
  if (!node) return Voxel::Unknown;
  return tree.isNodeOccupied(node) ? Voxel::Occupied : Voxel::Free;
}

/// Occupied within one voxel of p (a surface point may sit on a voxel boundary).
bool occupiedNear(const octomap::OcTree& tree, const Eigen::Vector3d& p) {
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz)
        if (voxelAt(tree, p + kResolution * Eigen::Vector3d(dx, dy, dz)) == Voxel::Occupied)
          return true;
  return false;
}

class TinyBoxOnPallet : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    const fs::path scene = writeScene(dir_->path() / "scene");
    (void)sim::simulate(scene, dir_->path() / "dataset");
    test::writeFile(dir_->path() / "pipeline.yaml", configText(dir_->path() / "dataset"));
    Registry registry;
    registerAllStages(registry);
    Plan plan = loadPlan(registry, dir_->path() / "pipeline.yaml");
    report_ = new nlohmann::json(runPlan(plan, RunOptions{false}).report);
    tree_ = readOctree(dir_->path() / "out" / "map.bt").release();
  }
  static void TearDownTestSuite() {
    delete tree_;
    delete report_;
    delete dir_;
  }
  /// A point of the box's own frame in the world.
  static Eigen::Vector3d box(double x, double y, double z) {
    const Eigen::Isometry3d T_world_box =
        makePose({0.04, -0.03, 0.144}, {0, 0, 0.0697565, 0.9975641});
    return T_world_box * Eigen::Vector3d(x, y, z);
  }
  static test::TempDir* dir_;
  static nlohmann::json* report_;
  static octomap::OcTree* tree_;
};
test::TempDir* TinyBoxOnPallet::dir_ = nullptr;
nlohmann::json* TinyBoxOnPallet::report_ = nullptr;
octomap::OcTree* TinyBoxOnPallet::tree_ = nullptr;

TEST_F(TinyBoxOnPallet, BoxRimAndFloorAreOccupied) {
  const octomap::OcTree& tree = *tree_;
  // The rim (top surface of the 10 mm walls, z = 250 mm in the box frame) of every wall.
  EXPECT_TRUE(occupiedNear(tree, box(0.0, -0.145, 0.25))) << "-y wall rim";
  EXPECT_TRUE(occupiedNear(tree, box(0.0, 0.145, 0.25))) << "+y wall rim";
  EXPECT_TRUE(occupiedNear(tree, box(-0.195, 0.0, 0.25))) << "-x wall rim";
  EXPECT_TRUE(occupiedNear(tree, box(0.195, -0.05, 0.25))) << "+x wall rim";
  // The inner floor, seen from above through the open top.
  EXPECT_TRUE(occupiedNear(tree, box(0.0, 0.0, 0.01))) << "inner floor";
  EXPECT_TRUE(occupiedNear(tree, box(0.1, 0.05, 0.01))) << "inner floor";
}

TEST_F(TinyBoxOnPallet, AirAboveAndInsideTheBoxIsFree) {
  const octomap::OcTree& tree = *tree_;
  for (const auto& p : {box(0.0, 0.0, 0.40), box(0.1, 0.05, 0.33), box(-0.1, -0.05, 0.45),
                        box(0.0, 0.0, 0.15), box(0.05, -0.05, 0.08)})
    EXPECT_EQ(voxelAt(tree, p), Voxel::Free) << p.transpose();
  // Above the pallet's deck, beside the box.
  EXPECT_EQ(voxelAt(tree, Eigen::Vector3d(-0.45, 0.0, 0.30)), Voxel::Free);
}

TEST_F(TinyBoxOnPallet, InsideOfClosedPalletBlocksIsUnknown) {
  const octomap::OcTree& tree = *tree_;
  // The nine blocks: 145 mm along x, 100 mm (outer rows) or 145 mm (middle row) along y,
  // z from 22 to 100 mm. Every voxel well inside a block (1.5 voxels from its faces) is unknown.
  const double xs[3] = {-0.5275, 0.0, 0.5275};
  const double ys[3] = {-0.35, 0.0, 0.35};
  const double half_y[3] = {0.05, 0.0725, 0.05};
  int checked = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double m = 1.5 * kResolution;
      for (double x = xs[i] - 0.0725 + m; x <= xs[i] + 0.0725 - m; x += kResolution)
        for (double y = ys[j] - half_y[j] + m; y <= ys[j] + half_y[j] - m; y += kResolution)
          for (double z = 0.022 + m; z <= 0.100 - m; z += kResolution, ++checked)
            ASSERT_EQ(voxelAt(tree, {x, y, z}), Voxel::Unknown)
                << "block " << i << "," << j << " at " << x << " " << y << " " << z;
    }
  }
  EXPECT_GT(checked, 500);
  // ... while the blocks' exposed faces were seen: the map knows the space around them.
  EXPECT_NE(voxelAt(tree, Eigen::Vector3d(-0.5275, 0.0, 0.20)), Voxel::Unknown);
}

TEST_F(TinyBoxOnPallet, WrittenMapReadsBackWithTheSameTree) {
  const auto& stages = (*report_)["stages"];
  ASSERT_EQ(stages.size(), 6u);
  EXPECT_EQ(stages[3]["name"], "map.octomap");
  EXPECT_EQ(tree_->size(), stages[3]["outputs"]["octree"].get<std::size_t>());
  EXPECT_DOUBLE_EQ(tree_->getResolution(), kResolution);
  const auto ot = readOctree(dir_->path() / "out" / "map.ot");
  EXPECT_EQ(ot->size(), tree_->size());
  EXPECT_DOUBLE_EQ(ot->getResolution(), kResolution);
  for (const char* f : {"cloud.pcd", "cloud.ply", "map.bt", "map.ot", "report.json"})
    EXPECT_TRUE(fs::exists(dir_->path() / "out" / f)) << f;
}

TEST_F(TinyBoxOnPallet, ReportCountsEveryStage) {
  const auto& r = *report_;
  EXPECT_EQ(r["status"], "ok");
  const auto& stages = r["stages"];
  const std::size_t loaded = stages[0]["outputs"]["cloud"];
  EXPECT_GT(loaded, 10000u);
  EXPECT_EQ(stages[0]["stats"]["points_kept"].get<std::size_t>(), loaded);
  EXPECT_EQ(stages[1]["inputs"]["cloud"].get<std::size_t>(), loaded);
  EXPECT_LT(stages[2]["outputs"]["cloud"].get<std::size_t>(),
            stages[2]["inputs"]["cloud"].get<std::size_t>());
  EXPECT_EQ(stages[3]["stats"]["points_inserted"], stages[3]["inputs"]["cloud"]);
  EXPECT_DOUBLE_EQ(stages[3]["config"]["resolution"].get<double>(), kResolution);
  for (const auto& s : stages) EXPECT_GE(s["seconds"].get<double>(), 0.0) << s["name"];
}

// The Multimap's guarantees on the simulated recording's map, for the paper's three
// parametrizations around both of its test cases, in both area tests and unknown policies.
TEST_F(TinyBoxOnPallet, MultimapGuaranteesHoldOnTheSimulatedMap) {
  using namespace multimap;
  const octomap::OcTree& tree = *tree_;
  const std::vector<std::vector<Eigen::Vector3d>> paths = {
      {box(-0.17, -0.145, 0.27), box(0.17, -0.145, 0.27)},  // along the top edge
      {box(0.0, 0.0, 0.32), box(0.0, 0.0, 0.08)}};          // down into the box
  struct Params {
    std::vector<double> radii;
    double min, max;
  };
  const std::vector<Params> params = {
      {{0.07, 0.14, 0.25}, 0.04, 0.30}, {{0.14}, 0.04, 0.30}, {{0.10, 0.25}, 0.04, 0.15}};
  for (const auto& points : paths) {
    ProcessPath path;
    for (const auto& p : points) path.waypoints.push_back(Waypoint{p, std::nullopt, 0.002});
    for (const auto& p : params) {
      for (const auto test : {AreaTest::Intersects, AreaTest::Center}) {
        for (const auto unknown : {UnknownPolicy::Keep, UnknownPolicy::Occupied}) {
          MultimapConfig config;
          config.radii_m = p.radii;
          config.min_voxel_m = p.min;
          config.max_voxel_m = p.max;
          config.area_test = test;
          config.unknown = unknown;
          const Multimap m = build(tree, path, config);
          const auto report =
              checkGuarantees(tree, *m.tree, pathAreas(path, p.radii, m.plan), m.plan.d_out, test);
          EXPECT_EQ(report.lost_occupied, 0u) << report.summary();
          EXPECT_EQ(report.invented_nodes, 0u) << report.summary();
          EXPECT_EQ(report.unjustified_nodes, 0u) << report.summary();
          if (test == AreaTest::Intersects) {
            EXPECT_EQ(report.tube_coarser, 0u) << report.summary();
          }
          EXPECT_GT(report.tube_leaves, 0u);
          EXPECT_LT(m.tree->size(), tree.size());
        }
      }
    }
  }
}

TEST(DefaultConfig, IsValid) {
  Registry registry;
  registerAllStages(registry);
  const Plan plan = loadPlan(registry, test::sourceDir() / "config" / "default.yaml");
  ASSERT_EQ(plan.stages.size(), 12u);
  EXPECT_TRUE(fs::exists(plan.dataset / "dataset.yaml")) << plan.dataset;
  EXPECT_EQ(plan.output, (test::sourceDir() / "out" / "default").lexically_normal());
}

// config/planning.yaml on the shipped recording: the stray returns filtered and the Multimap
// at full resolution along the path, the shipped arm can follow case 1 (every pose reachable,
// nothing colliding with the Multimap), which the default config's Multimap does not allow.
TEST(PlanningConfig, FindsThePathFeasibleForTheShippedArm) {
  Registry registry;
  registerAllStages(registry);
  Plan plan = loadPlan(registry, test::sourceDir() / "config" / "planning.yaml");
  const test::TempDir dir;
  plan.output = dir.path() / "out";
  (void)runPlan(plan, RunOptions{false});
  const nlohmann::json check =
      nlohmann::json::parse(test::readFile(dir.path() / "out" / "path_check.json"));
  EXPECT_EQ(check.at("poses").get<int>(), 341);
  EXPECT_EQ(check.at("unreachable").get<int>(), 0);
  EXPECT_EQ(check.at("colliding").get<int>(), 0) << check.dump(1).substr(0, 2000);
  EXPECT_EQ(check.at("self_colliding").get<int>(), 0);
  EXPECT_TRUE(check.at("ok").get<bool>());
  EXPECT_GT(check.at("min_clearance_m").get<double>(), 0.0);

  // What config/README.md and README.md state about this run.
  const nlohmann::json multimap =
      nlohmann::json::parse(test::readFile(dir.path() / "out" / "multimap_stats.json"));
  const double clearance_mm = check.at("min_clearance_m").get<double>() * 1e3;
  const test::Doc configs("config/README.md");
  configs.expect("within 70 mm of the path \\(([0-9]+) k nodes\\)",
                 multimap.at("multimap_nodes").get<double>() / 1e3);
  configs.expect(
      "feasible for `cellmap_arm` \\(([0-9]+) poses, none colliding, clearance ([0-9]+) mm\\)",
      check.at("poses"));
  configs.expect(
      "feasible for `cellmap_arm` \\(([0-9]+) poses, none colliding, clearance ([0-9]+) mm\\)",
      clearance_mm, 2);
  configs.expect("along the path: all ([0-9]+) poses free \\(clearance ([0-9]+) mm",
                 check.at("poses"));
  configs.expect("along the path: all ([0-9]+) poses free \\(clearance ([0-9]+) mm", clearance_mm,
                 2);
  test::Doc("README.md")
      .expect("keeps the map's 3.2 mm along the path: ([0-9]+) mm to spare", clearance_mm);
}

/// The error loadPlan() stops a config with ("no error" if none), and the 1-based line of `at`.
std::string planError(const fs::path& config) {
  Registry registry;
  registerAllStages(registry);
  try {
    (void)loadPlan(registry, config);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}
int lineOf(const std::string& text, std::size_t at) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

// Preflight: a file a stage reads that is missing stops the config before the first stage runs,
// with the key and the line that named it (it used to surface at stage 12, after the work).
TEST(DefaultConfig, AMissingRobotStopsThePlanBeforeAnythingRuns) {
  test::TempDir dir;
  std::string text = test::readFile(test::sourceDir() / "config" / "default.yaml");
  const std::string datasets = (test::sourceDir() / "datasets").string();
  for (auto at = text.find("../datasets"); at != std::string::npos; at = text.find("../datasets"))
    text.replace(at, 11, datasets);
  const auto at = text.find("robots/cellmap_arm/robot.yaml");
  ASSERT_NE(at, std::string::npos);
  std::string missing = text;
  missing.replace(at, 29, "robots/cellmap_arm/no_robot.yaml");
  const fs::path config = test::writeFile(dir / "config" / "default.yaml", missing);
  const std::string error = planError(config);
  EXPECT_THAT(error, HasSubstr("(plan.check_path).robot: file does not exist: " + datasets +
                               "/robots/cellmap_arm/no_robot.yaml"));
  EXPECT_THAT(error, HasSubstr(config.string() + ":" + std::to_string(lineOf(text, at))));
  // A folder is not a file either.
  std::string folder = text;
  folder.replace(at, 29, "robots/cellmap_arm");
  EXPECT_THAT(planError(test::writeFile(dir / "config" / "folder.yaml", folder)),
              HasSubstr("(plan.check_path).robot: is a folder, expected a file"));
}

TEST(DefaultConfig, MisspeltKeyNamesFileLineAndKeyAndWritesNothing) {
  test::TempDir dir;
  std::string text = test::readFile(test::sourceDir() / "config" / "default.yaml");
  const std::string dataset = (test::sourceDir() / "datasets" / "box_on_pallet").string();
  text.replace(text.find("../datasets/box_on_pallet"), 25, dataset);
  const auto at = text.find("leaf_size:");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 10, "leaf_sise:");
  const fs::path config = test::writeFile(dir / "config" / "default.yaml", text);
  const std::string error = planError(config);
  EXPECT_THAT(error, HasSubstr("(filter.voxel_grid).leaf_sise: unknown key"));
  EXPECT_THAT(error, HasSubstr(config.string() + ":" + std::to_string(lineOf(text, at))));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace cellmap
