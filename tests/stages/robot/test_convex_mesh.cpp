// Collision meshes as convex hulls: closed and convex accepted (inward faces turned out), open
// or dented refused naming the file; URDF cylinders as prisms that contain them.
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/core/error.hpp"
#include "stages/robot/convex_mesh.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::robot {
namespace {

using test::unitCube;

/// Every face's normal points away from the centroid of the vertices.
bool facesPointOut(const collision::ConvexHull& hull) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& v : hull.vertices) centroid += v;
  centroid /= static_cast<double>(hull.vertices.size());
  for (const auto& t : hull.triangles) {
    const Eigen::Vector3d& a = hull.vertices[t[0]];
    const Eigen::Vector3d n = (hull.vertices[t[1]] - a).cross(hull.vertices[t[2]] - a);
    if (n.dot(a - centroid) <= 0.0) return false;
  }
  return true;
}

TEST(ConvexMesh, ACubeFromStlIsItsOwnHullWithSharedVertices) {
  test::TempDir dir;
  const auto cube = unitCube();
  const auto hull = readConvexMesh(test::writeStl(dir / "cube.stl", cube.vertices, cube.triangles),
                                   Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(hull.vertices.size(), 8u);  // STL's 36 corners joined by position
  EXPECT_EQ(hull.triangles.size(), 12u);
  EXPECT_TRUE(facesPointOut(hull));
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  for (const auto& v : hull.vertices) hi = hi.cwiseMax(v);
  EXPECT_TRUE(hi.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3), 1e-7)) << "scaled per axis";
}

TEST(ConvexMesh, InwardWoundFacesAreTurnedOut) {
  test::TempDir dir;
  auto cube = unitCube();
  for (std::size_t i = 0; i < cube.triangles.size(); i += 3)
    std::swap(cube.triangles[i][1], cube.triangles[i][2]);
  ASSERT_FALSE(facesPointOut(cube));
  const auto hull =
      readConvexMesh(test::writeStl(dir / "mixed.stl", cube.vertices, cube.triangles));
  EXPECT_TRUE(facesPointOut(hull));
}

TEST(ConvexMesh, ADentedMeshIsRefusedNamingTheFile) {
  test::TempDir dir;
  auto cube = unitCube();
  cube.vertices[7] = Eigen::Vector3d(0.5, 0.5, 0.5);  // the (1, 1, 1) corner pushed in
  const auto path = test::writeStl(dir / "dented.stl", cube.vertices, cube.triangles);
  try {
    (void)readConvexMesh(path);
    FAIL() << "a non-convex mesh was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, path.string());
    EXPECT_NE(e.message().find("not convex"), std::string::npos) << e.what();
  }
}

TEST(ConvexMesh, AnOpenOrMissingMeshIsRefused) {
  test::TempDir dir;
  auto cube = unitCube();
  cube.triangles.pop_back();
  const auto open = test::writeStl(dir / "open.stl", cube.vertices, cube.triangles);
  try {
    (void)readConvexMesh(open);
    FAIL() << "an open mesh was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("not closed"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)readConvexMesh(dir / "absent.stl"), InputError);
}

TEST(ConvexMesh, AFlatMeshOrAZeroScaleEnclosesNoVolumeAndIsRefused) {
  test::TempDir dir;
  // A tetrahedron flattened into z = 0: closed, convex, and no volume.
  const std::vector<Eigen::Vector3d> flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.25, 0.25, 0}};
  const auto path =
      test::writeStl(dir / "flat.stl", flat, {{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {2, 3, 0}});
  try {
    (void)readConvexMesh(path);
    FAIL() << "a flat mesh was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("encloses no volume"), std::string::npos) << e.what();
  }
  const auto cube = unitCube();
  const auto cube_file = test::writeStl(dir / "cube.stl", cube.vertices, cube.triangles);
  EXPECT_THROW((void)readConvexMesh(cube_file, Eigen::Vector3d(1, 0, 1)), InputError);
  EXPECT_THROW((void)readConvexMesh(cube_file, Eigen::Vector3d(1, std::nan(""), 1)), InputError);
  EXPECT_EQ(readConvexMesh(cube_file, Eigen::Vector3d(-1, 1, 1)).triangles.size(), 12U)
      << "a mirroring scale is a mesh";
}

TEST(ConvexMesh, TheCylinderPrismContainsTheCylinderAndTouchesIt) {
  const double radius = 0.07, length = 0.3;
  auto prism = cylinderPrism(radius, length);
  const auto before = prism.triangles;
  EXPECT_EQ(makeOutwardConvex(prism, 1e-9), "");
  EXPECT_EQ(prism.triangles, before) << "already outward";
  EXPECT_TRUE(facesPointOut(prism));
  // Every point of the cylinder's rim is inside every face's plane; some face touches it.
  double closest = 1.0;
  for (int k = 0; k < 360; ++k) {
    const double a = k * M_PI / 180.0;
    for (const double z : {-0.5 * length, 0.5 * length}) {
      const Eigen::Vector3d p(radius * std::cos(a), radius * std::sin(a), z);
      for (const auto& t : prism.triangles) {
        const Eigen::Vector3d& v0 = prism.vertices[t[0]];
        const Eigen::Vector3d n =
            (prism.vertices[t[1]] - v0).cross(prism.vertices[t[2]] - v0).normalized();
        const double d = n.dot(p - v0);
        EXPECT_LE(d, 1e-12);
        closest = std::min(closest, -d);
      }
    }
  }
  EXPECT_LT(closest, 1e-12);
}

}  // namespace
}  // namespace cellmap::robot
