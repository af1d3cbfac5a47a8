// importCloud(): world-frame clouds -> a dataset folder of cloud passes that profiles.load reads
// back; the origins each kind of option gives, raw/ and the README, and the refusals that leave
// nothing behind.
#include "stages/import/cloud_import.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/profiles/load.hpp"
#include "tests/stages/import/import_test_support.hpp"

namespace cellmap::import {
namespace {

using test::errorOf;
using test::has;
using test::TempDir;
using test::writeFile;
namespace fs = std::filesystem;

/// An ascii PLY of vertices with the given properties (all double) and rows.
std::string asciiPly(const std::vector<std::string>& properties,
                     const std::vector<std::string>& rows) {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex " << rows.size() << "\n";
  for (const auto& p : properties) s << "property double " << p << "\n";
  s << "end_header\n";
  for (const auto& r : rows) s << r << "\n";
  return s.str();
}

CloudImportRequest requestFor(std::vector<fs::path> inputs, fs::path output) {
  CloudImportRequest r;
  r.inputs = std::move(inputs);
  r.output = std::move(output);
  r.folder.command_line = "cellmap import cloud (test)";
  return r;
}

TEST(ImportCloud, WithoutOriginsTheDatasetSaysSoAndReadsBack) {
  TempDir dir;
  const fs::path in =
      writeFile(dir / "scan.ply", asciiPly({"x", "y", "z"}, {"0 0 0", "0.5 0.2 0.1"}));
  const CloudImportSummary s = importCloud(requestFor({in}, dir / "ds"));
  ASSERT_EQ(s.passes.size(), 1u);
  EXPECT_EQ(s.passes[0].origins, CloudOrigins::None);
  EXPECT_TRUE(s.passes[0].origins_implied);
  EXPECT_EQ(cellmap::test::readFile(dir / "ds" / "raw" / "scan.ply"), cellmap::test::readFile(in));
  const std::string yaml = cellmap::test::readFile(dir / "ds" / "dataset.yaml");
  EXPECT_TRUE(has(yaml, "cloud: raw/scan.ply")) << yaml;
  EXPECT_TRUE(has(yaml, "origins: none")) << yaml;
  EXPECT_TRUE(
      has(cellmap::test::readFile(dir / "ds" / "README.md"), "only map.endpoints maps this data"));
  const LoadResult r = loadDataset(readDataset(dir / "ds"));
  EXPECT_EQ(r.cloud.origins, RayOrigins::None);
  EXPECT_EQ(r.cloud.size(), 2u);
}

TEST(ImportCloud, FileOriginsTrajectoryAndFixedOriginEachBecomeTheirKind) {
  TempDir dir;
  const fs::path vp = writeFile(dir / "vp.ply", asciiPly({"vp_z", "x", "y", "z", "vp_x", "vp_y"},
                                                         {"1 0 0 0 0 0", "1 0.1 0 0 0 0"}));
  CloudImportRequest r = requestFor({vp}, dir / "a");
  EXPECT_EQ(importCloud(r).passes[0].origins, CloudOrigins::PerPoint);
  EXPECT_EQ(loadDataset(readDataset(dir / "a")).cloud.origin(1), Eigen::Vector3d(0, 0, 1));

  const fs::path timed = writeFile(
      dir / "timed.ply", asciiPly({"x", "y", "z", "timestamp"}, {"0 0 0 1", "0 0 0 1", "0 0 0 2"}));
  const fs::path traj = writeFile(dir / "sensor.tum", "0 0 0 1 0 0 0 1\n3 0 0 2 0 0 0 1\n");
  r = requestFor({timed}, dir / "b");
  r.trajectory = traj;
  r.time_field = "timestamp";
  const CloudImportSummary s = importCloud(r);
  EXPECT_EQ(s.passes[0].origins, CloudOrigins::Trajectory);
  EXPECT_EQ(s.passes[0].profiles, 2u);
  EXPECT_TRUE(fs::exists(dir / "b" / "raw" / "sensor.tum"));
  const LoadResult b = loadDataset(readDataset(dir / "b"));
  EXPECT_LT((b.cloud.origin(2) - Eigen::Vector3d(0, 0, 2.0 * 2 / 3 + 1.0 / 3)).norm(), 1e-12);

  r = requestFor({vp}, dir / "c");  // an option overrides the file's own origins
  r.origin_m = Eigen::Vector3d(0, 0, 1.5);
  r.units = "m";
  importCloud(r);
  const LoadResult c = loadDataset(readDataset(dir / "c"));
  EXPECT_EQ(c.cloud.origin(0), Eigen::Vector3d(0, 0, 1.5));
  EXPECT_EQ(c.cloud.origins, RayOrigins::OriginsOnly);

  r = requestFor({vp}, dir / "d");
  r.no_origins = true;
  const CloudImportSummary d = importCloud(r);
  EXPECT_EQ(d.passes[0].origins, CloudOrigins::None);
  EXPECT_FALSE(d.passes[0].origins_implied);
}

TEST(ImportCloud, RefusalsNameTheFileOrOptionAndWriteNothing) {
  TempDir dir;
  const fs::path in = writeFile(dir / "scan.ply", asciiPly({"x", "y", "z"}, {"0 0 0", "1 0 0"}));
  const auto refuses = [&](CloudImportRequest r, const std::vector<std::string>& parts) {
    const std::string e = errorOf([&] { (void)importCloud(r); });
    for (const auto& p : parts) EXPECT_TRUE(has(e, p)) << e << " lacks " << p;
    EXPECT_FALSE(fs::exists(r.output)) << e;
  };
  CloudImportRequest r = requestFor({in}, dir / "ds");
  r.origin_m = Eigen::Vector3d(0, 0, 1);
  r.no_origins = true;
  refuses(r, {"--no-origins", "at most one of --trajectory, --origin and --no-origins"});
  r = requestFor({in}, dir / "ds");
  r.units = "inch";
  refuses(r, {"--units", "expected m or mm, got 'inch'"});
  r = requestFor({in}, dir / "ds");
  r.trajectory = writeFile(dir / "t.tum", "0 0 0 1 0 0 0 1\n1 0 0 1 0 0 0 1\n");
  refuses(r, {"scan.ply", "no vertex property 'time'", "--time-field"});
  r = requestFor({in}, dir / "ds");
  r.origin_m = Eigen::Vector3d(0, 0, 20);  // 20 m from every point
  refuses(r, {"scan.ply", "outside its range", "--range"});
  r.range = RangeWindow{0.0, 30.0};
  EXPECT_NO_THROW((void)importCloud(r));
  r = requestFor({writeFile(dir / "mm.ply", asciiPly({"x", "y", "z"}, {"0 0 0", "2500 0 0"}))},
                 dir / "mm");
  refuses(r, {"mm.ply", "spans 2500 m", "--units"});
  r = requestFor({in}, dir / "few");
  r.max_points = 1;
  refuses(r, {"scan.ply", "more than --max-points 1"});
}

}  // namespace
}  // namespace cellmap::import
