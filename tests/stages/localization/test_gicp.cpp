#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/localization/gicp.hpp"
#include "stages/localization/model.hpp"
#include "tests/stages/localization/localization_test_meshes.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using test::bunnyTruth;
using test::perturbed;
using test::report;

constexpr double kDeg = M_PI / 180.0;

TEST(Gicp, SyntheticPartFrom20mmAnd10DegreesOff) {
  const test::TempDir dir;
  const test::SyntheticScan synthetic = test::syntheticLShapeScan(dir.path());
  const SampledModel& model = synthetic.model;
  const std::vector<Eigen::Vector3d>& scene = synthetic.scene;
  const Pose& T_world_part = synthetic.T_world_part;

  const Localization result = alignGicp(scene, model, perturbed(T_world_part), GicpOptions{});
  report("GICP synthetic L-shape", result, T_world_part);
  EXPECT_TRUE(test::poseNear(result.T_world_part, T_world_part, 0.0005, 0.1 * kDeg));
  EXPECT_TRUE(result.converged);
  EXPECT_GT(result.fitness, 0.9);
  EXPECT_GT(result.overlap, 0.2);
}

TEST(Gicp, BadOptionsNameTheKey) {
  const auto expectKey = [](const GicpOptions& options, const std::string& key) {
    try {
      options.validate();
      ADD_FAILURE() << "expected a ConfigError for " << key;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.where().key, key) << e.what();
    }
  };
  GicpOptions options;
  options.max_iterations = 0;
  expectKey(options, "gicp.max_iterations");
  options = {};
  options.covariance_neighbours = 2;
  expectKey(options, "gicp.covariance_neighbours");
  options = {};
  options.epsilon = 0.0;
  expectKey(options, "gicp.epsilon");
  options = {};
  options.schedule[2].max_correspondence_m = 0.0;
  expectKey(options, "gicp.schedule[2].max_correspondence_m");
  options = {};
  options.schedule.clear();
  expectKey(options, "gicp.schedule");
}

TEST(Gicp, EmptySceneIsAnInputError) {
  const SampledModel model{{Eigen::Vector3d::Zero()}, {Eigen::Vector3d::UnitZ()}};
  EXPECT_THROW((void)alignGicp({}, model, Pose::Identity(), GicpOptions{}), InputError);
}

TEST(Gicp, BunnyScanFrom20mmAnd10DegreesOff) {
  CELLMAP_REQUIRE_SHARED_DATA(bunny, "stanford_bunny");
  const SampledModel model = sampleSurface(loadModel(bunny / "reconstruction" / "bun_zipper.ply"),
                                           {0.001, test::kSeed, std::nullopt});
  const std::vector<Eigen::Vector3d> scene =
      stanford::readAsciiPlyVertices(bunny / "data" / "bun045.ply");
  ASSERT_GT(scene.size(), 30000U);
  const Pose T_world_part = bunnyTruth(bunny / "data" / "bun.conf", "bun045.ply");

  const Localization result = alignGicp(scene, model, perturbed(T_world_part), GicpOptions{});
  report("GICP bun045", result, T_world_part);
  EXPECT_TRUE(test::poseNear(result.T_world_part, T_world_part, 0.0003, 0.1 * kDeg));
  EXPECT_TRUE(result.converged);
}

}  // namespace
}  // namespace cellmap
