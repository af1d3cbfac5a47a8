#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/localization/icp.hpp"
#include "stages/localization/model.hpp"
#include "tests/stages/localization/localization_test_meshes.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using test::bunnyTruth;
using test::perturbed;
using test::report;

constexpr double kDeg = M_PI / 180.0;

SampledModel lShapeModel(const test::TempDir& dir) {
  const auto path = dir / "l_shape.stl";
  test::writeAsciiStl(path, test::lShapeTriangles());
  return sampleSurface(loadModel(path), {0.001, test::kSeed, std::nullopt});
}

TEST(Icp, SyntheticPartFrom20mmAnd10DegreesOff) {
  const test::TempDir dir;
  const test::SyntheticScan synthetic = test::syntheticLShapeScan(dir.path());
  const SampledModel& model = synthetic.model;
  const std::vector<Eigen::Vector3d>& scene = synthetic.scene;
  const Pose& T_world_part = synthetic.T_world_part;

  const Localization result = align(scene, model, perturbed(T_world_part), IcpOptions{});
  report("synthetic L-shape", result, T_world_part);
  EXPECT_TRUE(test::poseNear(result.T_world_part, T_world_part, 0.0005, 0.1 * kDeg));
  EXPECT_TRUE(result.converged);
  EXPECT_GT(result.fitness, 0.9);
  EXPECT_LT(result.inlier_rmse_m, 0.0002);
  EXPECT_GT(result.overlap, 0.2);
}

TEST(Icp, NonFiniteScenePointIsAnInputError) {
  const test::TempDir dir;
  const SampledModel model = lShapeModel(dir);
  std::vector<Eigen::Vector3d> scene = model.points;
  scene[7].y() = std::numeric_limits<double>::quiet_NaN();
  try {
    (void)align(scene, model, Pose::Identity(), IcpOptions{});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene point 7"), std::string::npos) << e.what();
  }
}

TEST(Icp, BadOptionsNameTheKey) {
  const auto expectKey = [](const IcpOptions& options, const std::string& key) {
    try {
      options.validate();
      ADD_FAILURE() << "expected a ConfigError for " << key;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.where().key, key) << e.what();
    }
  };
  IcpOptions options;
  options.max_correspondence_m = 0.0;
  expectKey(options, "icp.max_correspondence_m");
  options = {};
  options.max_iterations = 0;
  expectKey(options, "icp.max_iterations");
  options = {};
  options.min_normal_cos = 1.5;
  expectKey(options, "icp.min_normal_cos");
  options = {};
  options.schedule[1].voxel_m = -0.001;
  expectKey(options, "icp.schedule[1].voxel_m");
  options = {};
  options.schedule.clear();
  expectKey(options, "icp.schedule");
}

class BunnyScan : public ::testing::TestWithParam<std::string> {};

TEST_P(BunnyScan, LocalizesTheMeshFrom20mmAnd10DegreesOff) {
  CELLMAP_REQUIRE_SHARED_DATA(bunny, "stanford_bunny");
  static const SampledModel model = sampleSurface(
      loadModel(bunny / "reconstruction" / "bun_zipper.ply"), {0.001, test::kSeed, std::nullopt});
  const std::vector<Eigen::Vector3d> scene =
      stanford::readAsciiPlyVertices(bunny / "data" / (GetParam() + ".ply"));
  ASSERT_GT(scene.size(), 30000U);
  const Pose T_world_part = bunnyTruth(bunny / "data" / "bun.conf", GetParam() + ".ply");

  const Localization result = align(scene, model, perturbed(T_world_part), IcpOptions{});
  report(GetParam(), result, T_world_part);
  EXPECT_TRUE(test::poseNear(result.T_world_part, T_world_part, 0.0003, 0.1 * kDeg));
  EXPECT_TRUE(result.converged);
}

INSTANTIATE_TEST_SUITE_P(Stanford, BunnyScan,
                         ::testing::Values("bun000", "bun045", "bun090", "bun315"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace cellmap
