// cellmap's readers against the libraries they replace, on every mesh and PLY cloud the project
// and ../shared/data hold: the same vertices, triangles and bounds as Assimp read (as loadModel,
// the robot's meshes and the simulator read them before), the same points as PCL's PLY reader.
// Assimp and PCL are used here only; no command hands them a user's file.
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "pipeline/io/mesh.hpp"
#include "pipeline/io/ply.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::io {
namespace {

namespace fs = std::filesystem;

/// A mesh as counts, bounds and area, whoever read it.
struct Summary {
  std::size_t vertices = 0, triangles = 0;
  Eigen::AlignedBox3d bounds;
  double area = 0.0;
};

Summary assimpSummary(const fs::path& file) {
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_PreTransformVertices);
  Summary s;
  if (scene == nullptr) {
    ADD_FAILURE() << "Assimp cannot read " << file << ": " << importer.GetErrorString();
    return s;
  }
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh& mesh = *scene->mMeshes[m];
    s.vertices += mesh.mNumVertices;
    for (unsigned v = 0; v < mesh.mNumVertices; ++v)
      s.bounds.extend(
          Eigen::Vector3d(mesh.mVertices[v].x, mesh.mVertices[v].y, mesh.mVertices[v].z));
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;
      ++s.triangles;
      const auto corner = [&](int k) {
        const aiVector3D& p = mesh.mVertices[face.mIndices[k]];
        return Eigen::Vector3d(p.x, p.y, p.z);
      };
      s.area += 0.5 * (corner(1) - corner(0)).cross(corner(2) - corner(0)).norm();
    }
  }
  return s;
}

Summary ourSummary(const fs::path& file) {
  const Mesh mesh = readMesh(file);
  Summary s;
  s.vertices = mesh.vertices.size();
  s.triangles = mesh.triangles.size();
  for (const auto& v : mesh.vertices) s.bounds.extend(v);
  for (const auto& t : mesh.triangles)
    s.area += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                        .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                        .norm();
  return s;
}

void expectSameAsAssimp(const fs::path& file) {
  SCOPED_TRACE(file.string());
  const Summary ours = ourSummary(file), theirs = assimpSummary(file);
  EXPECT_EQ(ours.vertices, theirs.vertices);
  EXPECT_EQ(ours.triangles, theirs.triangles);
  const double size = theirs.bounds.diagonal().norm();
  // Assimp holds coordinates in float; ASCII files are parsed into double here.
  EXPECT_LT((ours.bounds.min() - theirs.bounds.min()).norm(), 1e-6 * size);
  EXPECT_LT((ours.bounds.max() - theirs.bounds.max()).norm(), 1e-6 * size);
  EXPECT_NEAR(ours.area, theirs.area, 1e-5 * theirs.area);
}

std::vector<fs::path> filesUnder(const fs::path& dir, const std::vector<std::string>& extensions) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (e.is_regular_file() &&
        std::find(extensions.begin(), extensions.end(), ext) != extensions.end())
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(MeshesAsAssimpReadThem, TheShippedDatasetMeshes) {
  const auto files = filesUnder(test::sourceDir() / "datasets", {".stl", ".ply", ".obj"});
  ASSERT_GE(files.size(), 4U);
  for (const auto& f : files) expectSameAsAssimp(f);
}

TEST(MeshesAsAssimpReadThem, TheRobotsCollisionMeshes) {
  CELLMAP_REQUIRE_SHARED_DATA(robots, "robots");
  const auto files = filesUnder(robots, {".stl"});
  ASSERT_GE(files.size(), 15U);
  for (const auto& f : files) expectSameAsAssimp(f);
}

TEST(MeshesAsAssimpReadThem, TheBunnySickHousingAndWeldTableMeshes) {
  CELLMAP_REQUIRE_SHARED_DATA(bunny, "stanford_bunny");
  CELLMAP_REQUIRE_SHARED_DATA(sick, "sick_pointcloud_matching");
  CELLMAP_REQUIRE_SHARED_DATA(tee, "weldtable_tee_scan");
  for (const auto& f : filesUnder(bunny / "reconstruction", {".ply"})) expectSameAsAssimp(f);
  expectSameAsAssimp(sick / "V2D63xModel.ply");
  expectSameAsAssimp(tee / "8in10in_tee_01.ply");
  expectSameAsAssimp(tee / "8in10in_tee_01_blndrB.ply");
}

TEST(MeshesAsAssimpReadThem, ObjPolygonsAndSharedVertices) {
  // Assimp's OBJ reader gives every face corner its own vertex: triangles and area compared.
  const test::TempDir dir;
  const auto file = test::writeFile(
      dir / "prism.obj",
      "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nv 0 0 3\nv 2 0 3\nv 2 1 3\nv 0 1 3\nvn 0 0 1\n"
      "f 1 4 3 2\nf 5//1 6//1 7//1 8//1\nf 1 2 6 5\nf -6 -2 -1 -5\nf 1 5 8 4\nf 2/1 3/1 7/1 6/1\n"
      "vt 0 0\n");
  const Summary ours = ourSummary(file), theirs = assimpSummary(file);
  EXPECT_EQ(ours.vertices, 8U);
  EXPECT_EQ(ours.triangles, theirs.triangles);
  EXPECT_NEAR(ours.area, theirs.area, 1e-9);
  EXPECT_NEAR(ours.area, 2 * (2 * 1 + 2 * 3 + 1 * 3), 1e-12);
}

/// PCL's x y z of a PLY's vertices, in float.
std::vector<Eigen::Vector3f> pclPoints(const fs::path& file) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // "property not handled", for each
  pcl::PCLPointCloud2 blob;
  EXPECT_EQ(pcl::io::loadPLYFile(file.string(), blob), 0) << file;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : cloud.points) out.emplace_back(p.x, p.y, p.z);
  return out;
}

/// Equal, NaN equal to NaN.
bool same(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  for (int k = 0; k < 3; ++k)
    if (!(a[k] == b[k] || (std::isnan(a[k]) && std::isnan(b[k])))) return false;
  return true;
}

/// The points with no NaN, in order.
std::vector<Eigen::Vector3f> withoutNaN(const std::vector<Eigen::Vector3f>& points) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : points)
    if (!p.hasNaN()) out.push_back(p);
  return out;
}

/// The same points as PCL reads, where either has one (PCL lays a Cyberware scan out on its
/// range_grid, NaN where the grid has no vertex: readPointFile drops NaN points either way).
void expectSameAsPcl(const fs::path& file) {
  SCOPED_TRACE(file.string());
  const std::vector<Eigen::Vector3f> theirs = withoutNaN(pclPoints(file));
  std::vector<Eigen::Vector3f> ours;
  for (const auto& p : readPlyCloud(file).points) ours.push_back(p.cast<float>());
  ours = withoutNaN(ours);
  ASSERT_EQ(ours.size(), theirs.size());
  for (std::size_t i = 0; i < theirs.size(); ++i) ASSERT_EQ(ours[i], theirs[i]) << "point " << i;
}

TEST(PlyCloudsAsPclReadThem, TheRealScansAndMeshes) {
  CELLMAP_REQUIRE_SHARED_DATA(bunny, "stanford_bunny");
  CELLMAP_REQUIRE_SHARED_DATA(sick, "sick_pointcloud_matching");
  for (const auto& f : filesUnder(bunny / "data", {".ply"})) expectSameAsPcl(f);
  expectSameAsPcl(sick / "data.ply");
  expectSameAsPcl(sick / "V2D63xModel.ply");
}

TEST(PlyCloudsAsPclReadThem, WhatPclWritesWithViewpointsInBothEncodings) {
  const test::TempDir dir;
  pcl::PointCloud<pcl::PointWithViewpoint> cloud;
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int i = 0; i < 500; ++i) {
    pcl::PointWithViewpoint p;
    p.x = u(rng), p.y = u(rng),
    p.z = i % 50 == 0 ? std::numeric_limits<float>::quiet_NaN() : u(rng);
    p.vp_x = u(rng), p.vp_y = u(rng), p.vp_z = 3.0f;
    cloud.push_back(p);
  }
  for (const bool binary : {false, true}) {
    const fs::path file = dir / (binary ? "binary.ply" : "ascii.ply");
    ASSERT_EQ(binary ? pcl::io::savePLYFileBinary(file.string(), cloud)
                     : pcl::io::savePLYFileASCII(file.string(), cloud),
              0);
    expectSameAsPcl(file);
    // The origins as PCL reads them (its ascii writer rounds them).
    pcl::PCLPointCloud2 blob;
    ASSERT_EQ(pcl::io::loadPLYFile(file.string(), blob), 0);
    pcl::PointCloud<pcl::PointWithViewpoint> theirs;
    pcl::fromPCLPointCloud2(blob, theirs);
    const PlyCloud ours = readPlyCloud(file);
    ASSERT_EQ(ours.origins.size(), theirs.size());
    for (std::size_t i = 0; i < theirs.size(); ++i) {
      const auto& p = theirs.points[i];
      EXPECT_TRUE(same(ours.origins[i].cast<float>(), Eigen::Vector3f(p.vp_x, p.vp_y, p.vp_z)))
          << i;
    }
  }
}

}  // namespace
}  // namespace cellmap::io
