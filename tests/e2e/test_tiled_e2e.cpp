// map.octomap's tiled method on real clouds, through the stage: the shipped default pipeline's
// cloud (config/default.yaml up to map.octomap) and a real SICK laser-triangulation recording from
// ../shared/data (skipped where absent) give the tree of `method: stock`, node by node and byte by
// byte in .bt and .ot.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/runner.hpp"
#include "pipeline/stage.hpp"
#include "stages/all_stages.hpp"
#include "stages/import/import.hpp"
#include "stages/mapping/mapping_stages.hpp"
#include "stages/mapping/octree_compare.hpp"
#include "stages/profiles/load.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

/// The octree the map.octomap stage of `config` (with the overrides) builds from `cloud`.
std::shared_ptr<octomap::OcTree> stageTree(const std::filesystem::path& config,
                                           const std::vector<std::string>& overrides,
                                           const SensorCloud& cloud) {
  Registry registry;
  registerAllStages(registry);
  Plan plan = loadPlan(registry, config, overrides);
  const test::TempDir staging;
  for (auto& planned : plan.stages) {
    if (planned.name != "map.octomap") continue;
    Artifacts artifacts;
    artifacts.put("cloud", cloud);
    StageContext context(artifacts, plan.dataset, staging.path(), {});
    planned.stage->run(context);
    return artifacts.shared<octomap::OcTree>("octree");
  }
  ADD_FAILURE() << config << " has no map.octomap stage";
  return nullptr;
}

/// The cloud config/default.yaml gives map.octomap.
SensorCloud defaultCloud() {
  Registry registry;
  registerAllStages(registry);
  const auto config = test::sourceDir() / "config" / "default.yaml";
  Plan plan = loadPlan(registry, config, {});
  Artifacts artifacts;
  const test::TempDir staging;
  for (auto& planned : plan.stages) {
    if (planned.name == "map.octomap") break;
    StageContext context(artifacts, plan.dataset, staging.path(), {});
    planned.stage->run(context);
  }
  return artifacts.get<SensorCloud>("cloud");
}

TEST(TiledE2e, DefaultPipelineMapIsStocksByteForByte) {
  const auto config = test::sourceDir() / "config" / "default.yaml";
  const SensorCloud cloud = defaultCloud();
  const auto stock = stageTree(config, {"map.octomap.method=stock"}, cloud);
  const auto tiled = stageTree(config, {"map.octomap.method=tiled"}, cloud);
  ASSERT_TRUE(stock && tiled);
  EXPECT_GT(stock->size(), 8'000'000u);
  EXPECT_EQ(octreeDifference(*stock, *tiled), "");
}

TEST(TiledE2e, RealSickRecordingMapIsStocksByteForByte) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "sick_heightmaps");
  const test::TempDir dir;
  import::ImportRequest request;
  request.format = import::Format::SickJson;
  request.inputs = {data / "StripGroove_image_9.json"};
  request.output = dir.path() / "out";
  (void)import::importRecording(request);
  const SensorCloud cloud = loadDataset(readDataset(request.output), {}).cloud;
  const auto config = test::sourceDir() / "config" / "default.yaml";
  for (const char* lazy : {"true", "false"}) {
    const std::vector<std::string> common = {"map.octomap.resolution=1mm",
                                             std::string("map.octomap.lazy_eval=") + lazy};
    auto with = [&](const std::string& method) {
      std::vector<std::string> o = common;
      o.push_back("map.octomap.method=" + method);
      return o;
    };
    const auto stock = stageTree(config, with("stock"), cloud);
    const auto tiled = stageTree(config, with("tiled"), cloud);
    ASSERT_TRUE(stock && tiled);
    EXPECT_GT(stock->size(), 10'000u);
    EXPECT_EQ(octreeDifference(*stock, *tiled), "") << "lazy_eval " << lazy;
  }
}

}  // namespace
}  // namespace cellmap
