// `cellmap render ... --robot` as a user runs it: cellmap_arm drawn at a joint vector or along a
// path over a small map, and bad input (a missing robot file, a wrong joint count, a value that
// is not an angle, options that need each other) refused with a message naming the option.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cstdio>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/cli_run.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;

const fs::path kArm = test::sourceDir() / "datasets/robots/cellmap_arm/robot.yaml";

using test::CliRun;
const auto cellmap = test::cellmapCli;

/// Pixels that are neither the white background nor a pure grey: the voxels' palette colours.
/// The robot's link and tool colours are bluish greys; counted apart.
struct Ink {
  std::size_t any = 0, robot = 0;
};
Ink inkOf(const fs::path& png) {
  const cv::Mat image = cv::imread(png.string(), cv::IMREAD_COLOR);
  Ink ink;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b bgr = image.at<cv::Vec3b>(y, x);
      if (bgr == cv::Vec3b(255, 255, 255)) continue;
      ++ink.any;
      // Shaded link grey {176, 182, 194} or tool {82, 86, 98}: blue > green > red, close.
      const int b = bgr[0], g = bgr[1], r = bgr[2];
      ink.robot += b > g && g > r && b - r <= 24 && b - r >= 4;
    }
  return ink;
}

class RenderCli : public ::testing::Test {
 protected:
  void SetUp() override {
    // A slab of 2 cm voxels on the floor in front of the robot, like a table top.
    octomap::OcTree tree(0.02);
    for (double x = -0.4; x <= 0.4; x += 0.02)
      for (double y = -0.5; y <= 0.3; y += 0.02)
        tree.updateNode(octomap::point3d(static_cast<float>(x), static_cast<float>(y), 0.3f), true);
    tree.updateInnerOccupancy();
    map_ = (dir_ / "map.bt").string();
    ASSERT_TRUE(tree.writeBinary(map_));
    png_ = dir_ / "out.png";
    base_ = "render " + map_ + " -o " + png_.string() + " --width 400 --height 300";
  }
  test::TempDir dir_;
  std::string map_, base_;
  fs::path png_;
};

TEST_F(RenderCli, TheRobotAtAStateIsDrawnOverTheMap) {
  const CliRun without = cellmap(base_);
  ASSERT_EQ(without.code, 0) << without.out;
  const Ink map_only = inkOf(png_);
  EXPECT_EQ(map_only.robot, 0u);
  const CliRun with = cellmap(base_ + " --robot " + kArm.string() + " --joints 0,0,0,0,90,0");
  ASSERT_EQ(with.code, 0) << with.out;
  EXPECT_NE(with.out.find("robot shapes"), std::string::npos) << with.out;
  const Ink robot = inkOf(png_);
  EXPECT_GT(robot.robot, 1000u);
  EXPECT_GT(robot.any - robot.robot, 1000u) << "the map is still drawn (smaller: the robot joins "
                                               "the fit)";
}

TEST_F(RenderCli, AlongAPathSomePosesAndTheUnreachableOnesAreNamed) {
  const fs::path case1 = test::sourceDir() / "datasets/box_on_pallet/paths/case1_edge_world.yaml";
  const CliRun along = cellmap(base_ + " --robot " + kArm.string() + " --path " + case1.string() +
                               " --robot-poses 3");
  ASSERT_EQ(along.code, 0) << along.out;
  EXPECT_NE(along.out.find("robot pose 3 of 3 (tool pose 340 of 341"), std::string::npos)
      << along.out;
  EXPECT_NE(along.out.find("drawn at 3 of 3 poses along the path (0 out of reach)"),
            std::string::npos)
      << along.out;
  EXPECT_GT(inkOf(png_).robot, 1000u);

  test::writeFile(dir_ / "far.yaml",
                  "frame: world\nunits: m\nwaypoints:\n  - {position: [0, -0.8, 0.5]}\n"
                  "  - {position: [0, 1.5, 0.5]}\n");
  const CliRun far = cellmap(base_ + " --robot " + kArm.string() + " --path " +
                             (dir_ / "far.yaml").string() + " --robot-poses 2");
  EXPECT_EQ(far.code, 0) << far.out;
  EXPECT_NE(far.out.find("robot pose 2 of 2"), std::string::npos) << far.out;
  EXPECT_NE(far.out.find("out of cellmap_arm's reach, not drawn"), std::string::npos) << far.out;
  EXPECT_NE(far.out.find("drawn at 1 of 2 poses along the path (1 out of reach)"),
            std::string::npos)
      << far.out;
}

TEST_F(RenderCli, BadInputIsOneMessageNamingTheOptionOrFile) {
  const auto expectError = [&](const std::string& args, const std::string& text) {
    fs::remove(png_);
    const CliRun r = cellmap(base_ + " " + args);
    EXPECT_NE(r.code, 0) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(text), std::string::npos) << args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(png_)) << args << ": no picture";
  };
  expectError("--robot " + (dir_ / "none.yaml").string() + " --joints 0,0,0,0,0,0", "none.yaml");
  expectError("--robot " + kArm.string() + " --joints 0,0,0", "expected 6 joint values");
  expectError("--robot " + kArm.string() + " --joints 0,0,0", "--joints");
  expectError("--robot " + kArm.string() + " --joints 0,0,nan,0,0,0", "joint 3: expected an angle");
  expectError("--robot " + kArm.string() + " --joints 0,0,0,0,x,0", "'x'");
  expectError("--joints 0,0,0,0,0,0", "--joints needs --robot");
  expectError("--robot " + kArm.string(), "--robot needs --joints");
  expectError(
      "--robot " + kArm.string() + " --joints 0,0,0,0,0,0 --path " +
          (test::sourceDir() / "datasets/box_on_pallet/paths/case1_edge_world.yaml").string(),
      "not both");
  expectError(
      "--robot " + kArm.string() + " --robot-poses 0 --path " +
          (test::sourceDir() / "datasets/box_on_pallet/paths/case1_edge_world.yaml").string(),
      "--robot-poses");
}

TEST(RenderCliUnits, LookAtIsInWorldLengthsWhateverTheScanUnits) {
  // A scan in mm: a 40 mm block of points about (0, 0, 500) mm and one far point at x = 2 m, so
  // that the default fit makes the block small and off centre.
  const test::TempDir dir;
  std::string ply;
  std::size_t n = 0;
  std::string body;
  for (int i = -20; i <= 20; i += 2)
    for (int j = -20; j <= 20; j += 2) {
      body += std::to_string(i) + " " + std::to_string(j) + " 500\n";
      ++n;
    }
  body += "2000 0 500\n";
  ++n;
  ply = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(n) +
        "\nproperty float x\nproperty float y\nproperty float z\nend_header\n" + body;
  test::writeFile(dir.path() / "scan.ply", ply);
  const fs::path png = dir.path() / "scan.png";
  const std::string base = "render " + (dir.path() / "scan.ply").string() +
                           " --cloud-units mm --cloud-voxel 4 mm --width 400 --height 300 -o " +
                           png.string();
  const auto centreInk = [&]() {
    const cv::Mat image = cv::imread(png.string(), cv::IMREAD_COLOR);
    std::size_t ink = 0;
    for (int y = 140; y < 160; ++y)
      for (int x = 190; x < 210; ++x) ink += image.at<cv::Vec3b>(y, x) != cv::Vec3b(255, 255, 255);
    return ink;
  };
  // Looking at the block's centre, given in mm or in m, magnified: it fills the middle.
  for (const char* at : {"0 0 500 mm", "0m 0m 0.5m"}) {
    const CliRun run = cellmap(base + " --look-at " + std::string(at) + " --zoom 8");
    ASSERT_EQ(run.code, 0) << run.out;
    EXPECT_NE(run.out.find("centred at --look-at"), std::string::npos) << run.out;
    EXPECT_GT(centreInk(), 300u) << at;
  }
  // 500 m away (what a bare 500 read as metres would be): nothing there.
  const CliRun far = cellmap(base + " --look-at 0 0 500 m --zoom 8");
  ASSERT_EQ(far.code, 0) << far.out;
  EXPECT_EQ(centreInk(), 0u);
  // A bare --look-at is refused naming the option and the way to write it.
  const CliRun bare = cellmap(base + " --look-at 0 0 500");
  EXPECT_EQ(bare.code, 2) << bare.out;
  EXPECT_NE(bare.out.find("--look-at"), std::string::npos) << bare.out;
  EXPECT_NE(bare.out.find("has no unit"), std::string::npos) << bare.out;
}

/// The box of the part's dots (magenta) in a picture, as the larger of its shares of the width
/// and the height.
double partShare(const fs::path& png) {
  const cv::Mat image = cv::imread(png.string(), cv::IMREAD_COLOR);
  int x_lo = image.cols, x_hi = -1, y_lo = image.rows, y_hi = -1;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x)
      if (image.at<cv::Vec3b>(y, x) == cv::Vec3b(214, 0, 214)) {
        x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
        y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
      }
  if (x_hi < 0) return 0.0;
  return std::max(double(x_hi - x_lo + 1) / image.cols, double(y_hi - y_lo + 1) / image.rows);
}

TEST(RenderCliSick, TheHousingIsFramedByFramePartAndTheCommandSaysSo) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "sick_pointcloud_matching");
  const test::TempDir dir;
  // The pose config/localize_sick_housing.yaml finds (config/README.md).
  test::writeFile(dir.path() / "pose.yaml",
                  "T_world_part: {position: [0.02648, -0.061215, 0.45974], orientation: "
                  "[-0.2158104, 0.6744151, 0.2397394, 0.6641650]}\n");
  const fs::path png = dir.path() / "sick.png";
  const std::string base = "render " + (data / "data.ply").string() + " --cloud-units mm --model " +
                           (data / "V2D63xModel.ply").string() + " --model-units mm --pose " +
                           (dir.path() / "pose.yaml").string() + " --width 800 --height 600 -o " +
                           png.string();
  // By default the whole scene: the housing is a few per cent of it, and the command says how to
  // frame it. Its dots are 1/80 of its 138 mm diagonal apart (at 12 mm it was 41 dots).
  const CliRun all = cellmap(base);
  ASSERT_EQ(all.code, 0) << all.out;
  EXPECT_NE(all.out.find("--frame part fits it"), std::string::npos) << all.out;
  EXPECT_NE(all.out.find("1.72 mm apart"), std::string::npos) << all.out;
  const double speck = partShare(png);
  EXPECT_GT(speck, 0.0);
  EXPECT_LT(speck, 0.1);
  const CliRun part = cellmap(base + " --frame part");
  ASSERT_EQ(part.code, 0) << part.out;
  EXPECT_EQ(part.out.find("--frame part fits it"), std::string::npos) << part.out;
  EXPECT_NE(part.out.find("framed: the part's dots"), std::string::npos) << part.out;
  const double framed = partShare(png);
  EXPECT_GT(framed, 0.4);
  std::cout << "the housing spans " << 100 * speck << " % of the picture by default, "
            << 100 * framed << " % with --frame part\n";
}

}  // namespace
}  // namespace cellmap
