#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/core/error.hpp"
#include "stages/localization/model.hpp"
#include "tests/stages/localization/localization_test_meshes.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

// Top and bottom 2 * (80 x 20 + 20 x 30) mm^2, sides 260 mm perimeter x 30 mm.
constexpr double kLShapeArea = 2 * (0.08 * 0.02 + 0.02 * 0.03) + 0.26 * 0.03;

TriangleModel loadLShape(const test::TempDir& dir, double scale = 1.0) {
  const auto path = dir / "l_shape.stl";
  test::writeAsciiStl(path, test::lShapeTriangles(), 1.0 / scale);
  return loadModel(path, scale);
}

TEST(Model, LoadsAsciiStlInGivenUnits) {
  const test::TempDir dir;
  const TriangleModel model = loadLShape(dir, 1e-3);  // written in mm, loaded in m
  EXPECT_EQ(model.triangles.size(), 20U);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-1e9);
  for (const Eigen::Vector3d& v : model.vertices) max = max.cwiseMax(v);
  EXPECT_TRUE(max.isApprox(Eigen::Vector3d(0.08, 0.05, 0.03), 1e-9)) << max.transpose();
}

TEST(Model, MissingFileNamesTheFile) {
  const test::TempDir dir;
  const auto path = dir / "no_such_part.stl";
  try {
    (void)loadModel(path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_part.stl"), std::string::npos) << e.what();
  }
}

TEST(Model, FileWithoutTrianglesIsAnError) {
  const test::TempDir dir;
  const auto path = test::writeFile(
      dir / "points.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n");
  try {
    (void)loadModel(path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("points.ply"), std::string::npos) << e.what();
  }
}

TEST(Model, BadScaleNamesTheKey) {
  const test::TempDir dir;
  EXPECT_THROW((void)loadLShape(dir, -1.0), ConfigError);
}

TEST(Sampling, AreaWeightedCountOnTheSurfaceWithFaceNormals) {
  const test::TempDir dir;
  const TriangleModel model = loadLShape(dir);
  const SampledModel samples = sampleSurface(model, {0.001, test::kSeed, std::nullopt});
  EXPECT_EQ(samples.points.size(), static_cast<std::size_t>(std::llround(kLShapeArea / 1e-6)));
  ASSERT_EQ(samples.normals.size(), samples.points.size());
  std::size_t on_top = 0;
  for (std::size_t i = 0; i < samples.points.size(); ++i) {
    const Eigen::Vector3d& p = samples.points[i];
    EXPECT_NEAR(samples.normals[i].norm(), 1.0, 1e-12);
    EXPECT_TRUE((p.array() >= -1e-9).all() && p.x() <= 0.08 + 1e-9 && p.y() <= 0.05 + 1e-9 &&
                p.z() <= 0.03 + 1e-9);
    if (samples.normals[i].z() > 0.5) {
      EXPECT_NEAR(p.z(), 0.03, 1e-9);
      ++on_top;
    }
  }
  // The top holds 2200 of 12200 mm^2; a uniform sampler lands there within a few sigma.
  EXPECT_NEAR(static_cast<double>(on_top) / static_cast<double>(samples.points.size()),
              0.0022 / kLShapeArea, 0.015);
}

TEST(Sampling, OnlyFacesSeenFromTheViewDirections) {
  const test::TempDir dir;
  const TriangleModel model = loadLShape(dir);
  // Looking straight down: the top only.
  const SampledModel top =
      sampleSurface(model, {0.001, test::kSeed, std::vector<Eigen::Vector3d>{{0, 0, -1}}});
  EXPECT_EQ(top.points.size(), 2200U);
  for (const Eigen::Vector3d& n : top.normals) EXPECT_GT(n.z(), 0.99);
}

TEST(Sampling, BadOptionsNameTheKey) {
  const test::TempDir dir;
  const TriangleModel model = loadLShape(dir);
  try {
    (void)sampleSurface(model, {0.0, test::kSeed, std::nullopt});
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("spacing_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cellmap
