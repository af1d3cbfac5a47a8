// The generated meshes, mesh files through cellmap's mesh reader, and ray casting against a scene.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "tests/support/test_support.hpp"
#include "tests/tools/simulator/sim_fixtures.hpp"
#include "tools/simulator/mesh.hpp"
#include "tools/simulator/mesh_gen.hpp"
#include "tools/simulator/scene.hpp"

namespace cellmap::sim {
namespace {

using cellmap::test::TempDir;
using Eigen::Vector3d;

/// Volume enclosed by a closed, outward-oriented surface (divergence theorem); negative if the
/// triangles face inwards, wrong if the surface has holes.
double enclosedVolume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles)
    v += m.vertices[t[0]].cast<double>().dot(
             m.vertices[t[1]].cast<double>().cross(m.vertices[t[2]].cast<double>())) /
         6.0;
  return v;
}

double polygonArea(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& q = p[i];
    const auto& r = p[(i + 1) % p.size()];
    a += q.x() * r.y() - r.x() * q.y();
  }
  return a / 2;
}

TEST(MeshGen, EurPalletHasItsDimensionsAndTwentyPieces) {
  const TriangleMesh pallet = makeEurPallet();
  const auto [lo, hi] = pallet.bounds();
  EXPECT_NEAR(hi.x() - lo.x(), 1.200, 1e-6);
  EXPECT_NEAR(hi.y() - lo.y(), 0.800, 1e-6);
  EXPECT_NEAR(hi.z() - lo.z(), 0.144, 1e-6);
  EXPECT_NEAR(lo.z(), 0.0, 1e-9);
  // 3 bottom boards + 9 blocks + 3 stringer boards + 5 top boards, 12 triangles each.
  EXPECT_EQ(pallet.triangles.size(), 20u * 12u);
  const double boards = 1.2 * (0.1 + 0.145 + 0.1) * 0.022 + 3 * 0.8 * 0.145 * 0.022 +
                        1.2 * (3 * 0.145 + 2 * 0.1) * 0.022;
  const double blocks = 3 * 0.145 * (0.1 + 0.145 + 0.1) * 0.078;
  EXPECT_NEAR(enclosedVolume(pallet), boards + blocks, 1e-6);
}

TEST(MeshGen, OpenBoxIsClosedOutwardAndHasItsFeatures) {
  const OpenBoxSpec s;
  const TriangleMesh box = makeOpenBox(s);
  const auto [lo, hi] = box.bounds();
  EXPECT_NEAR(hi.x() - lo.x(), s.length, 1e-6);
  EXPECT_NEAR(hi.y() - lo.y(), s.width, 1e-6);
  EXPECT_NEAR(hi.z() - lo.z(), s.height, 1e-6);
  // The solid: chamfered outline × height, minus the chamfered cavity, minus the handle hole.
  const double hx = s.length / 2, hy = s.width / 2, c = s.chamfer, t = s.wall;
  const std::vector<Eigen::Vector2d> outer = {
      {-hx, -hy}, {hx, -hy}, {hx, hy - c}, {hx - c, hy}, {-hx, hy}};
  // The inner outline: every edge moved in by t; the chamfer edge's offset shortens it by
  // t·(√2 − 1) on each neighbouring edge.
  const double k = t * (std::sqrt(2.0) - 1.0);
  const std::vector<Eigen::Vector2d> inner = {{-hx + t, -hy + t},
                                              {hx - t, -hy + t},
                                              {hx - t, hy - c - k},
                                              {hx - c - k, hy - t},
                                              {-hx + t, hy - t}};
  const double expected = polygonArea(outer) * s.height -
                          polygonArea(inner) * (s.height - s.floor) -
                          s.handle_width * s.handle_height * s.wall;
  EXPECT_NEAR(enclosedVolume(box), expected, 1e-7);

  // The handle: a ray through the middle of the cut-out passes the -x wall, one beside it does not.
  Scene scene;
  scene.addMesh("box", box, Pose::Identity());
  scene.commit();
  const double z_hole = s.height - s.handle_top_below_rim - s.handle_height / 2;
  const auto through = scene.intersect(Vector3d(-0.5, 0.0, z_hole), Vector3d::UnitX(), 1.0);
  ASSERT_TRUE(through);
  EXPECT_NEAR(-0.5 + through->distance, hx - t, 1e-5)
      << "the ray should meet the inside of the +x wall";
  const auto beside =
      scene.intersect(Vector3d(-0.5, 0.0, z_hole - s.handle_height), Vector3d::UnitX(), 1.0);
  ASSERT_TRUE(beside);
  EXPECT_NEAR(-0.5 + beside->distance, -hx, 1e-5);
  // The chamfer: along the diagonal the corner is cut.
  const auto corner = scene.intersect(Vector3d(0.5, 0.5, 0.1), Vector3d(-1, -1, 0), 2.0);
  ASSERT_TRUE(corner);
  const Vector3d p = Vector3d(0.5, 0.5, 0.1) + Vector3d(-1, -1, 0).normalized() * corner->distance;
  EXPECT_NEAR(p.x() + p.y(), hx + hy - c, 1e-5);
  EXPECT_NEAR(corner->normal.dot(Vector3d(1, 1, 0).normalized()), 1.0, 1e-6);
}

TEST(MeshIo, StlRoundTripsWithUnits) {
  TempDir dir;
  const TriangleMesh box = makeOpenBox();
  writeStl(dir / "box.stl", box);
  const TriangleMesh m = loadMesh(dir / "box.stl");
  EXPECT_EQ(m.triangles.size(), box.triangles.size());
  EXPECT_NEAR(m.area(), box.area(), 1e-6);
  EXPECT_NEAR(enclosedVolume(m), enclosedVolume(box), 1e-7);
  const TriangleMesh mm = loadMesh(dir / "box.stl", 1000.0);
  EXPECT_NEAR(mm.bounds().second.x(), 1000.0 * box.bounds().second.x(), 1e-3);
}

TEST(MeshIo, ReadsObjAndPly) {
  TempDir dir;
  cellmap::test::writeFile(dir / "tri.obj",
                           "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n");
  cellmap::test::writeFile(
      dir / "tri.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(loadMesh(dir / "tri.obj").triangles.size(), 2u);
  EXPECT_EQ(loadMesh(dir / "tri.ply").triangles.size(), 1u);
}

TEST(MeshIo, MissingOrBrokenFileNamesIt) {
  TempDir dir;
  try {
    (void)loadMesh(dir / "nope.stl");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, (dir / "nope.stl").string());
  }
  cellmap::test::writeFile(dir / "junk.stl", "solid junk\nthis is not an stl\n");
  EXPECT_THROW((void)loadMesh(dir / "junk.stl"), InputError);
  writeStl(dir / "box.stl", makeOpenBox());
  EXPECT_THROW((void)loadMesh(dir / "box.stl", 0.0), InputError);
  EXPECT_THROW((void)loadMesh(dir / "box.stl", 1e300), InputError) << "beyond float";
}

TEST(Scene, IntersectReportsDistanceNormalAndMesh) {
  Scene scene;
  scene.addMesh("floor", makeFloor(2.0), Pose::Identity());
  Pose T = Pose::Identity();
  T.translation() = Vector3d(0.5, 0.0, 0.0);
  scene.addMesh("block", test::cuboid({-0.1, -0.1, 0.0}, {0.1, 0.1, 0.2}), T);
  scene.commit();
  EXPECT_EQ(scene.meshCount(), 2u);
  EXPECT_EQ(scene.find("block"), std::optional<std::size_t>(1));

  const auto floor_hit = scene.intersect(Vector3d(0, 0, 1), -Vector3d::UnitZ(), 5.0);
  ASSERT_TRUE(floor_hit);
  EXPECT_NEAR(floor_hit->distance, 1.0, 1e-6);
  EXPECT_EQ(floor_hit->mesh, 0u);
  EXPECT_NEAR(floor_hit->normal.z(), 1.0, 1e-9);

  const auto block_hit = scene.intersect(Vector3d(0.5, 0, 1), Vector3d(0, 0, -3), 5.0);
  ASSERT_TRUE(block_hit);
  EXPECT_NEAR(block_hit->distance, 0.8, 1e-6);
  EXPECT_EQ(scene.meshName(block_hit->mesh), "block");
  // The normal faces the ray even when it comes from below.
  const auto from_below = scene.intersect(Vector3d(0, 0, -1), Vector3d::UnitZ(), 5.0);
  ASSERT_TRUE(from_below);
  EXPECT_NEAR(from_below->normal.z(), -1.0, 1e-9);

  EXPECT_FALSE(scene.intersect(Vector3d(0, 0, 1), -Vector3d::UnitZ(), 0.5));  // tmax short of it
  EXPECT_TRUE(scene.occluded(Vector3d(0.2, 0, 0.1), Vector3d::UnitX(), 0.0, 1.0));
  EXPECT_FALSE(scene.occluded(Vector3d(0.2, 0, 0.1), Vector3d::UnitX(), 0.0, 0.15));
  EXPECT_THROW(scene.addMesh("late", makeFloor(1.0), Pose::Identity()), Error);
}

}  // namespace
}  // namespace cellmap::sim
