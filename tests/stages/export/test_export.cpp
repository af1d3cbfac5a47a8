#include <gtest/gtest.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <sys/resource.h>

#include <csignal>
#include <cstring>
#include <map>
#include <random>

#include "pipeline/core/error.hpp"
#include "stages/export/cloud_writer.hpp"
#include "stages/export/octree_writer.hpp"
#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/octree_io.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;

SensorCloud sampleCloud(bool intensity, std::size_t n = 500) {
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  SensorCloud cloud;
  cloud.passes = {"pass_0", "pass_1"};
  for (std::uint32_t p = 0; p < 6; ++p) {
    ProfileInfo info;
    info.pass = p / 3;
    info.index = p % 3;
    info.T_world_sensor.translation() = Eigen::Vector3d(0.1 * p, 0.2, 1.5);
    cloud.profiles.push_back(info);
  }
  for (std::size_t i = 0; i < n; ++i) {
    cloud.push({u(rng), u(rng), 0.1f * u(rng)}, static_cast<std::uint32_t>(i % 6));
    if (intensity) cloud.intensity.push_back(static_cast<float>(i));
  }
  return cloud;
}

/// Reads a written cloud back as PCLPointCloud2 and checks every documented field.
void expectCloudFile(const fs::path& file, const SensorCloud& cloud) {
  pcl::PCLPointCloud2 blob;
  const int rc = file.extension() == ".pcd" ? pcl::io::loadPCDFile(file.string(), blob)
                                            : pcl::io::loadPLYFile(file.string(), blob);
  ASSERT_EQ(rc, 0) << file;
  ASSERT_EQ(static_cast<std::size_t>(blob.width) * blob.height, cloud.size());
  std::vector<std::string> names;
  for (const auto& f : blob.fields) names.push_back(f.name);
  std::vector<std::string> expected = {"x", "y", "z"};
  if (cloud.hasIntensity()) expected.push_back("intensity");
  for (const char* n : {"vp_x", "vp_y", "vp_z", "pass", "profile"}) expected.push_back(n);
  ASSERT_EQ(names, expected) << file;
  const auto offsetOf = [&](const std::string& name) {
    for (const auto& f : blob.fields)
      if (f.name == name) return f.offset;
    return 0u;
  };
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint8_t* p = blob.data.data() + i * blob.point_step;
    float x, oz;
    std::uint32_t pass, profile;
    std::memcpy(&x, p + offsetOf("x"), 4);
    std::memcpy(&oz, p + offsetOf("vp_z"), 4);
    std::memcpy(&pass, p + offsetOf("pass"), 4);
    std::memcpy(&profile, p + offsetOf("profile"), 4);
    const ProfileInfo& info = cloud.profiles[cloud.profile[i]];
    EXPECT_EQ(x, cloud.points[i].x());
    EXPECT_EQ(oz, static_cast<float>(info.origin().z()));
    EXPECT_EQ(pass, info.pass);
    EXPECT_EQ(profile, info.index);
    if (cloud.hasIntensity()) {
      float v;
      std::memcpy(&v, p + offsetOf("intensity"), 4);
      EXPECT_EQ(v, cloud.intensity[i]);
    }
  }
}

TEST(WriteCloud, PcdAndPlyReadBackByPcl) {
  test::TempDir dir;
  for (const bool intensity : {true, false}) {
    const SensorCloud cloud = sampleCloud(intensity);
    for (const char* name : {"cloud.pcd", "cloud.ply"}) {
      const fs::path file = dir / (std::string(intensity ? "i_" : "") + name);
      writeCloud(cloud, file);
      expectCloudFile(file, cloud);
    }
  }
  // PCL's typed readers open the files as they are.
  const SensorCloud cloud = sampleCloud(true);
  pcl::PointCloud<pcl::PointXYZI> typed;
  ASSERT_EQ(pcl::io::loadPCDFile(dir / "i_cloud.pcd", typed), 0);
  ASSERT_EQ(typed.size(), cloud.size());
  EXPECT_EQ(typed[7].intensity, 7.0f);
  EXPECT_EQ(typed[7].y, cloud.points[7].y());
  pcl::PointCloud<pcl::PointXYZ> typed_ply;
  ASSERT_EQ(pcl::io::loadPLYFile(dir / "i_cloud.ply", typed_ply), 0);
  EXPECT_EQ(typed_ply.size(), cloud.size());
  // The .pcd is binary_compressed.
  EXPECT_NE(test::readFile(dir / "i_cloud.pcd").find("DATA binary_compressed"), std::string::npos);
  // No temporary is left beside the output.
  for (const auto& entry : fs::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST(WriteCloud, EmptyCloud) {
  test::TempDir dir;
  SensorCloud cloud;
  cloud.passes = {"p"};
  writeCloud(cloud, dir / "empty.ply");
  writeCloud(cloud, dir / "empty.pcd");
  pcl::PCLPointCloud2 blob;
  EXPECT_EQ(pcl::io::loadPCDFile((dir / "empty.pcd").string(), blob), 0);
  EXPECT_EQ(blob.width * blob.height, 0u);
}

TEST(WriteCloud, UnknownExtensionNamesFileAndAllowed) {
  test::TempDir dir;
  try {
    writeCloud(sampleCloud(false), dir / "cloud.xyz");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir / "cloud.xyz").string()), std::string::npos) << what;
    EXPECT_NE(what.find(".pcd, .ply"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir / "cloud.xyz"));
}

OctomapResult sampleTree() {
  OctomapOptions options;
  options.resolution_m = 0.02;
  return buildOctree(sampleCloud(false, 2000), options);
}

void expectSameTree(const octomap::OcTree& a, const octomap::OcTree& b, bool same_log_odds) {
  EXPECT_EQ(a.size(), b.size());
  EXPECT_DOUBLE_EQ(a.getResolution(), b.getResolution());
  std::size_t checked = 0;
  for (auto it = a.begin_leafs(), end = a.end_leafs(); it != end; ++it, ++checked) {
    const auto* node = b.search(it.getKey(), static_cast<unsigned>(it.getDepth()));
    ASSERT_NE(node, nullptr);
    ASSERT_EQ(a.isNodeOccupied(*it), b.isNodeOccupied(node));
    if (same_log_odds) {
      ASSERT_FLOAT_EQ(it->getLogOdds(), node->getLogOdds());
    }
  }
  EXPECT_GT(checked, 0u);
}

TEST(WriteOctree, BinaryAndFullRoundTrip) {
  test::TempDir dir;
  const OctomapResult built = sampleTree();
  const std::size_t size_before = built.tree->size();
  writeOctree(*built.tree, dir / "map.bt");
  writeOctree(*built.tree, dir / "map.ot");
  EXPECT_EQ(built.tree->size(), size_before);  // writing does not modify the tree
  expectSameTree(*built.tree, *readOctree(dir / "map.bt"), false);
  expectSameTree(*built.tree, *readOctree(dir / "map.ot"), true);
}

TEST(WriteOctree, UnknownExtensionAndFolderThatIsAFile) {
  test::TempDir dir;
  const OctomapResult built = sampleTree();
  try {
    writeOctree(*built.tree, dir / "map.oct");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(".bt (binary), .ot (full)"), std::string::npos)
        << e.what();
    EXPECT_EQ(e.where().file, (dir / "map.oct").string());
  }
  test::writeFile(dir / "not_a_folder", "x");
  EXPECT_THROW(writeOctree(*built.tree, dir / "not_a_folder/map.bt"), Error);
  EXPECT_THROW(writeCloud(sampleCloud(false), dir / "not_a_folder/cloud.pcd"), Error);
  EXPECT_EQ(test::readFile(dir / "not_a_folder"), "x");
}

/// A write that fails half way (the file size limit stands in for a full disk) leaves the good
/// file that was there before untouched and no temporary behind.
TEST(Writers, FailedWriteLeavesTheOldFileUntouched) {
  test::TempDir dir;
  OctomapOptions coarse;
  coarse.resolution_m = 0.05;
  const OctomapResult small_tree = buildOctree(sampleCloud(false, 20), coarse);
  const SensorCloud small = sampleCloud(true, 10);
  writeOctree(*small_tree.tree, dir / "map.bt");
  writeOctree(*small_tree.tree, dir / "map.ot");
  writeCloud(small, dir / "cloud.pcd");
  writeCloud(small, dir / "cloud.ply");
  std::map<std::string, std::string> before;
  for (const char* name : {"map.bt", "map.ot", "cloud.pcd", "cloud.ply"})
    before[name] = test::readFile(dir / name);

  // Bigger than the limit below.
  const OctomapResult big_tree = sampleTree();
  const SensorCloud big_cloud = sampleCloud(true, 20000);

  struct rlimit old_limit {};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit limit = old_limit;
  limit.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &limit), 0);
  bool threw[4] = {false, false, false, false};
  try {
    writeOctree(*big_tree.tree, dir / "map.bt");
  } catch (const Error&) {
    threw[0] = true;
  }
  try {
    writeOctree(*big_tree.tree, dir / "map.ot");
  } catch (const Error&) {
    threw[1] = true;
  }
  try {
    writeCloud(big_cloud, dir / "cloud.pcd");
  } catch (const Error&) {
    threw[2] = true;
  }
  try {
    writeCloud(big_cloud, dir / "cloud.ply");
  } catch (const Error&) {
    threw[3] = true;
  }
  setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);

  int n = 0;
  for (const char* name : {"map.bt", "map.ot", "cloud.pcd", "cloud.ply"}) {
    EXPECT_TRUE(threw[n++]) << name << ": the oversized write did not fail";
    EXPECT_TRUE(test::readFile(dir / name) == before[name]) << name << " was changed";
  }
  for (const auto& entry : fs::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST(WriteOctreeOnRealData, Geb079RoundTrip) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "octomaps");
  test::TempDir dir;
  const auto tree = readOctree(data / "geb079.bt");
  EXPECT_DOUBLE_EQ(tree->getResolution(), 0.08);
  writeOctree(*tree, dir / "geb079.bt");
  writeOctree(*tree, dir / "geb079.ot");
  expectSameTree(*tree, *readOctree(dir / "geb079.bt"), false);
  expectSameTree(*tree, *readOctree(dir / "geb079.ot"), true);
}

}  // namespace
}  // namespace cellmap
