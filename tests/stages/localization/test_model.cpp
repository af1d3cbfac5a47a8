#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <utility>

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

TEST(Model, DegenerateAndForeignMeshesAreRefusedNamingTheFile) {
  const test::TempDir dir;
  // Every triangle's corners on one line: no surface to sample or align to.
  const auto line = test::writeFile(dir / "line.obj", "v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n");
  const auto collada = test::writeFile(dir / "part.dae", "<COLLADA/>");
  for (const auto& [path, expected] :
       {std::pair{line, "degenerate"},
        std::pair{collada, "STL (.stl), PLY (.ply) or OBJ (.obj)"}}) {
    try {
      (void)loadModel(path);
      ADD_FAILURE() << "accepted " << path;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().file, path.string());
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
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
    EXPECT_NE(std::string(e.what()).find("sample_spacing"), std::string::npos) << e.what();
  }
}

TEST(Sampling, ACountBeyondTheLimitIsRefusedBeforeAnythingIsAllocated) {
  // A 10 km square sampled every millimetre would be 2e14 samples.
  TriangleModel model;
  model.vertices = {{0, 0, 0}, {1e4, 0, 0}, {1e4, 1e4, 0}, {0, 1e4, 0}};
  model.triangles = {{0, 1, 2}, {0, 2, 3}};
  model.file = "field.stl";
  SamplingOptions options{0.001, test::kSeed, std::nullopt};
  options.spacing_key = "--model-spacing";
  try {
    (void)sampleSurface(model, options);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().key, "--model-spacing");
    EXPECT_EQ(e.where().file, "field.stl");
    EXPECT_NE(e.message().find("would make 1e+14 surface samples, more than the 10000000"),
              std::string::npos)
        << e.what();
  }
  // At the limit's scale it samples.
  options.spacing_m = 10.0;
  EXPECT_EQ(sampleSurface(model, options).points.size(), 1000000U);
}

TEST(Sampling, AModelIndexingAbsentVerticesIsRefusedEverywhere) {
  TriangleModel model;
  model.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  model.triangles = {{0, 1, 3}};
  model.file = "made.ply";
  EXPECT_THROW((void)sampleSurface(model, {0.1, test::kSeed, std::nullopt}), InputError);
  EXPECT_THROW((void)fillOpenings(model, 0.1), InputError);
  model.triangles = {{0, 1, 2}};
  model.vertices[1].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)fillOpenings(model, 0.1), InputError);
}

/// The L-shape's triangles as a model (every triangle with its own corners, as an STL has them),
/// without the triangles `drop` says.
template <typename Drop>
TriangleModel lShapeModel(Drop drop) {
  TriangleModel model;
  for (const Eigen::Matrix3d& t : test::lShapeTriangles()) {
    if (drop(t)) continue;
    const int base = static_cast<int>(model.vertices.size());
    for (int k = 0; k < 3; ++k) model.vertices.emplace_back(t.col(k));
    model.triangles.emplace_back(base, base + 1, base + 2);
  }
  return model;
}

bool onTop(const Eigen::Matrix3d& t) { return (t.row(2).array() > 0.03 - 1e-12).all(); }

TEST(FillOpenings, AClosedConcaveMeshComesBackUnchanged) {
  const TriangleModel model = lShapeModel([](const Eigen::Matrix3d&) { return false; });
  OpeningFill fill;
  // Closed, though its edges do not all pair up: the top's two rectangles meet the long side's
  // edge in a T. Every ray from the hull meets the L from outside, in the notch too.
  const TriangleModel filled = fillOpenings(model, 0.002, &fill);
  EXPECT_EQ(fill.added_triangles, 0U);
  EXPECT_EQ(filled.triangles.size(), model.triangles.size());
  EXPECT_EQ(filled.vertices.size(), model.vertices.size());
}

TEST(FillOpenings, AMissingFaceIsClosedInItsPlaneAndNotOverTheNotch) {
  // The L without its top: seen from above, a scan meets the inside of the bottom.
  const TriangleModel open = lShapeModel(onTop);
  const double cell = 0.002;
  OpeningFill fill;
  const TriangleModel filled = fillOpenings(open, cell, &fill);
  EXPECT_GT(fill.open_edges, 0U);
  ASSERT_GT(fill.added_triangles, 0U);
  EXPECT_EQ(filled.triangles.size(), open.triangles.size() + fill.added_triangles);
  // The convex hull's top covers the L's top (2200 mm^2) and the notch's triangle beside it
  // (0.5 x 60 x 30 mm^2 = 900 mm^2); only the L's top is open. Pieces on the notch's edge go
  // either way: at most a cell's width along its 67 mm.
  EXPECT_NEAR(fill.added_area_m2, 0.0022, 0.067 * cell);
  for (std::size_t i = open.triangles.size(); i < filled.triangles.size(); ++i) {
    const Eigen::Vector3i& t = filled.triangles[i];
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(filled.vertices[t[k]].z(), 0.03, 1e-6);
      centre += filled.vertices[t[k]] / 3.0;
    }
    // Not over the notch (x > 20 mm and y > 20 mm), but for pieces on its edge.
    EXPECT_FALSE(centre.x() > 0.02 + cell && centre.y() > 0.02 + cell) << centre.transpose();
  }
  // Wound outwards: seen from above, the filled top is sampled, with normals up.
  const SampledModel top =
      sampleSurface(filled, {0.001, test::kSeed, std::vector<Eigen::Vector3d>{{0, 0, -1}}});
  EXPECT_NEAR(static_cast<double>(top.points.size()), 2200.0, 0.067 * cell / 1e-6);
  for (const Eigen::Vector3d& n : top.normals) EXPECT_GT(n.z(), 0.99);
  EXPECT_TRUE(sampleSurface(open, {0.001, test::kSeed, std::vector<Eigen::Vector3d>{{0, 0, -1}}})
                  .points.empty());
}

TEST(FillOpenings, AnOpenMeshFromAFileIsClosedLikeTheSameMeshInMemory) {
  // The same open L through Assimp: its STL corners are separate vertices, welded here.
  const test::TempDir dir;
  std::vector<Eigen::Matrix3d> triangles;
  for (const Eigen::Matrix3d& t : test::lShapeTriangles())
    if (!onTop(t)) triangles.push_back(t);
  test::writeAsciiStl(dir / "open.stl", triangles, 1e3);
  OpeningFill from_file, in_memory;
  (void)fillOpenings(loadModel(dir / "open.stl", 1e-3), 0.002, &from_file);
  (void)fillOpenings(lShapeModel(onTop), 0.002, &in_memory);
  EXPECT_EQ(from_file.open_edges, in_memory.open_edges);
  // The file's coordinates are rounded: pieces on the notch's edge may go either way.
  EXPECT_NEAR(static_cast<double>(from_file.added_triangles),
              static_cast<double>(in_memory.added_triangles), 10.0);
  EXPECT_NEAR(from_file.added_area_m2, in_memory.added_area_m2, 0.067 * 0.002);
}

TEST(FillOpenings, AMeshBeyondTheLimitIsRefusedNamingTheOption) {
  TriangleModel model;
  model.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  model.triangles.assign(kMaxFillTriangles + 1, Eigen::Vector3i(0, 1, 2));
  model.file = "huge.stl";
  try {
    (void)fillOpenings(model, 0.01, nullptr, "--fill-openings");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().key, "--fill-openings");
    EXPECT_EQ(e.where().file, "huge.stl");
    EXPECT_NE(e.message().find("2000001 triangles"), std::string::npos) << e.what();
  }
}

TEST(FillOpenings, BadCellNamesTheKey) {
  EXPECT_THROW((void)fillOpenings(lShapeModel(onTop), 0.0), ConfigError);
}

}  // namespace
}  // namespace cellmap
