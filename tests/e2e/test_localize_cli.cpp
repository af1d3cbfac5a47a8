// `cellmap localize` run as a user runs it: --viewpoint makes visible_only sample only the model
// faces seen from there (a cube seen from above: its top), without it every face is sampled;
// `cellmap render` of a scan with the part on top.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <string>

#include "tests/support/cli_run.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

// The 0.1 m cube [-0.05, 0.05]^3 as an ASCII PLY, triangles counter-clockwise seen from outside;
// without its top (z = 0.05) if asked.
void writeCube(const std::filesystem::path& file, bool with_top = true) {
  std::ofstream out(file);
  out << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
         "property float z\nelement face "
      << (with_top ? 12 : 10) << "\nproperty list uchar int vertex_index\nend_header\n";
  for (int i = 0; i < 8; ++i)
    out << (i & 1 ? 0.05 : -0.05) << " " << (i & 2 ? 0.05 : -0.05) << " " << (i & 4 ? 0.05 : -0.05)
        << "\n";
  for (const char* f : {"0 2 3", "0 3 1", "4 5 7", "4 7 6", "0 1 5", "0 5 4", "2 6 7", "2 7 3",
                        "0 4 6", "0 6 2", "1 3 7", "1 7 5"})
    if (with_top || (std::string(f) != "4 5 7" && std::string(f) != "4 7 6"))
      out << "3 " << f << "\n";
}

// The scan: the cube's top face every 2.5 mm.
void writeTopScan(const std::filesystem::path& file) {
  std::ofstream out(file);
  out << "ply\nformat ascii 1.0\nelement vertex 1681\nproperty float x\nproperty float y\n"
         "property float z\nend_header\n";
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j)
      out << -0.05 + 0.0025 * i << " " << -0.05 + 0.0025 * j << " 0.05\n";
}

long modelSamples(const std::string& out) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("\"model_samples\": ([0-9]+)"))) return -1;
  return std::stol(m[1]);
}

TEST(LocalizeCli, AViewpointLimitsTheModelToTheFacesSeenFromIt) {
  const test::TempDir dir;
  writeCube(dir.path() / "cube.ply");
  writeTopScan(dir.path() / "scan.ply");
  test::writeFile(dir.path() / "start.yaml",
                  "T_world_part: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n");
  test::writeFile(dir.path() / "config.yaml", "on_failure: warn\nremove_plane: false\n");
  const std::string common = (dir.path() / "scan.ply").string() + " " +
                             (dir.path() / "cube.ply").string() + " --initial " +
                             (dir.path() / "start.yaml").string() + " --config " +
                             (dir.path() / "config.yaml").string() + " --json -o ";
  const test::CliRun all =
      test::cellmapCli("localize " + common + (dir.path() / "a.yaml").string());
  const test::CliRun above =
      test::runCli(CELLMAP_EXE, "localize " + common + (dir.path() / "b.yaml").string() +
                                    " --viewpoint 0 0 1 m");
  ASSERT_EQ(all.code, 0) << all.out;
  ASSERT_EQ(above.code, 0) << above.out;
  const long n_all = modelSamples(all.out), n_above = modelSamples(above.out);
  ASSERT_GT(n_all, 0) << all.out;
  ASSERT_GT(n_above, 0) << above.out;
  // One face of six seen (sampling is random: about a sixth, well under a third).
  EXPECT_LT(n_above * 3, n_all) << n_above << " of " << n_all;
  EXPECT_GT(n_above * 12, n_all) << n_above << " of " << n_all;
}

long partDots(const std::string& out) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("drew ([0-9]+) of the part's ([0-9]+) surface dots")))
    return -1;
  return std::stol(m[2]);
}

TEST(RenderCli, AScanIsDrawnAsTheVoxelsItsPointsHitWithTheModelOnTop) {
  const test::TempDir dir;
  writeCube(dir.path() / "cube.ply", /*with_top=*/false);
  writeTopScan(dir.path() / "scan.ply");
  test::writeFile(dir.path() / "pose.yaml",
                  "T_world_part: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n");
  // Looking down on the cube without its top: the filled top faces the camera.
  const std::string args = "render " + (dir.path() / "scan.ply").string() + " --model " +
                           (dir.path() / "cube.ply").string() + " --pose " +
                           (dir.path() / "pose.yaml").string() +
                           " --elevation 90 deg --model-spacing 5 mm -o ";
  const auto picture = dir.path() / "scan.png";
  const test::CliRun run = test::cellmapCli(args + picture.string() + " --fill-openings");
  ASSERT_EQ(run.code, 0) << run.out;
  // 41 x 41 points 2.5 mm apart: one 2 mm voxel each.
  EXPECT_NE(run.out.find("drew 1681 of 1681 occupied leaves"), std::string::npos) << run.out;
  EXPECT_GT(std::filesystem::file_size(picture), 1000U);
  // The filled top: 0.01 m^2 at one dot per 25 mm^2 (the sampler draws area / spacing^2 dots).
  const test::CliRun open = test::cellmapCli(args + (dir.path() / "open.png").string());
  ASSERT_EQ(open.code, 0) << open.out;
  ASSERT_GE(partDots(open.out), 0) << open.out;
  EXPECT_NEAR(partDots(run.out) - partDots(open.out), 400, 2) << run.out << open.out;

  const auto not_written = dir.path() / "bad.png";
  const test::CliRun bad = test::cellmapCli(args + not_written.string() + " --cloud-voxel 0 mm");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.out.find("--cloud-voxel"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(not_written));
}

}  // namespace
}  // namespace cellmap
