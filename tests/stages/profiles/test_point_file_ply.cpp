// readPointFile's .ply branch: cellmap's own PLY reader (io::readPlyCloud), on what export.cloud
// writes (points with their sensor origins) and on hostile files, which it refuses naming them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pipeline/core/error.hpp"
#include "stages/export/cloud_writer.hpp"
#include "stages/profiles/point_file.hpp"
#include "tests/stages/profiles/tiny_dataset.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

TEST(PointFilePly, ReadsWhatExportCloudWritesWithItsOriginsInTheGivenUnits) {
  const test::TempDir dir;
  SensorCloud cloud;
  cloud.passes = {"pass_0"};
  for (std::uint32_t p = 0; p < 3; ++p) {
    ProfileInfo info;
    info.index = p;
    info.T_world_sensor.translation() = Eigen::Vector3d(0.1 * p, 0.2, 1.5);
    cloud.profiles.push_back(info);
  }
  for (std::uint32_t i = 0; i < 30; ++i) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    cloud.push(Eigen::Vector3f(0.01f * static_cast<float>(i), i % 10 == 3 ? nan : -0.5f, 0.25f),
               i % 3);
    cloud.intensity.push_back(static_cast<float>(i));
  }
  writeCloud(cloud, dir / "cloud.ply");
  const PointFile file = readPointFile(dir / "cloud.ply", 1e-3);
  ASSERT_EQ(file.points.size(), 27U) << "the three NaN points dropped";
  ASSERT_EQ(file.origins.size(), 27U);
  std::size_t k = 0;
  for (std::uint32_t i = 0; i < 30; ++i) {
    if (i % 10 == 3) continue;
    EXPECT_EQ(file.points[k], 1e-3 * cloud.points[i].cast<double>()) << i;
    EXPECT_EQ(file.origins[k], 1e-3 * cloud.origin(i).cast<float>().cast<double>()) << i;
    ++k;
  }
}

TEST(PointFilePly, HostilePlysAreRefusedNamingTheFile) {
  const test::TempDir dir;
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty list uint float x\nproperty float y\n"
       "property float z\nend_header\n1 1 0 0\n",
       "must be a scalar, not a list"},
      {head + "nan 0 0\n0 nan 0\n", "holds no finite point"},
      {head + "0 0 0\n-inf 0 0\n", "point 1 has an infinite coordinate"},
      {"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
       "property float z\nproperty float vp_x\nproperty float vp_y\nproperty float vp_z\n"
       "end_header\nnan 0 0 nan 0 0\n1 0 0 0 inf 0\n",
       "point 1 has a non-finite sensor origin"},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
       "property float y\nproperty float z\nend_header\n",
       "declares 4000000000 vertices"},
  };
  for (const auto& [bytes, expected] : cases) {
    const auto path = test::writeFile(dir / "scan.ply", bytes);
    EXPECT_TRUE(test::throwsWith<InputError>([&] { (void)readPointFile(path); },
                                             {path.string(), expected}));
  }
}

}  // namespace
}  // namespace cellmap
