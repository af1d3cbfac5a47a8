#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pipeline/process_path_io.hpp"
#include "pipeline/yaml_io.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

std::string errorOf(const std::string& text) {
  test::TempDir dir;
  const auto file = test::writeFile(dir / "path.yaml", text);
  try {
    (void)readProcessPath(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(ProcessPath, ReadsUnitsOrientationsAndTolerances) {
  test::TempDir dir;
  const auto file = test::writeFile(dir / "p.yaml",
                                    "frame: world\nunits: mm\nwaypoints:\n"
                                    "  - {position: [100, 0, 300], orientation: [0, 0, 0, 2]}\n"
                                    "  - {position: [500, 0, 300], tolerance: 2}\n");
  const ProcessPath p = readProcessPath(file);
  EXPECT_EQ(p.frame, ProcessPath::Frame::World);
  ASSERT_EQ(p.waypoints.size(), 2u);
  EXPECT_DOUBLE_EQ(p.waypoints[1].position.x(), 0.5);
  EXPECT_DOUBLE_EQ(p.waypoints[1].tolerance_m, 0.002);
  ASSERT_TRUE(p.waypoints[0].orientation);
  EXPECT_DOUBLE_EQ(p.waypoints[0].orientation->w(), 1.0);
  EXPECT_EQ(p.segments(), 1u);
  writeProcessPath(p, dir / "back.yaml");
  const ProcessPath back = readProcessPath(dir / "back.yaml");
  EXPECT_TRUE(back.waypoints[1].position.isApprox(p.waypoints[1].position));
  EXPECT_DOUBLE_EQ(back.waypoints[1].tolerance_m, 0.002);
}

TEST(ProcessPath, BadFilesNameKeyAndLine) {
  EXPECT_THAT(errorOf("frame: tool\nwaypoints: [{position: [0, 0, 0]}]\n"),
              HasSubstr("frame: expected part or world, got 'tool'"));
  EXPECT_THAT(errorOf("frame: world\nunits: m\nwaypoints: []\n"),
              HasSubstr("non-empty list of waypoints"));
  EXPECT_THAT(errorOf("frame: world\nunits: m\nwaypoints:\n  - {position: [0, .nan, 0]}\n"),
              HasSubstr("waypoints[0].position[1]: expected a finite number"));
  EXPECT_THAT(
      errorOf("frame: world\nunits: m\nwaypoints:\n  - {position: [0, 0, 0], tolerence: 1}\n"),
      HasSubstr("waypoints[0].tolerence: unknown key"));
  EXPECT_THAT(
      errorOf("frame: world\nunits: m\nwaypoints:\n  - {position: [0, 0, 0], tolerance: -1}\n"),
      HasSubstr("tolerance: must be >= 0"));
  EXPECT_THAT(errorOf("frame: world\nwaypoints:\n  - {position: [0, 0, 0.4]}\n"),
              HasSubstr("add units: m or units: mm"));
  EXPECT_THAT(errorOf("frame: world\nunits: inch\nwaypoints:\n  - {position: [0, 0, 0]}\n"),
              HasSubstr("units: expected m or mm"));
  EXPECT_THAT(errorOf("frame: world\nunits: m\nwaypoints:\n  - {position: [0, 0, 0]}\n"),
              HasSubstr("no error"));
}

TEST(ProcessPath, TheDatasetsWorldPathsAreItsPartPathsAtTheTruePose) {
  const fs::path ds = test::sourceDir() / "datasets" / "box_on_pallet";
  const Pose T_world_part = YamlNode::loadFile(ds / "ground_truth.yaml")["T_world_part"].asPose();
  for (const std::string name : {"case1_edge", "case2_into_box"}) {
    const ProcessPath part = readProcessPath(ds / "paths" / (name + ".yaml"));
    const ProcessPath world = readProcessPath(ds / "paths" / (name + "_world.yaml"));
    EXPECT_EQ(part.frame, ProcessPath::Frame::Part);
    EXPECT_EQ(world.frame, ProcessPath::Frame::World);
    const ProcessPath moved = part.transformed(T_world_part);
    ASSERT_EQ(moved.waypoints.size(), world.waypoints.size());
    for (std::size_t i = 0; i < moved.waypoints.size(); ++i)
      EXPECT_LT((moved.waypoints[i].position - world.waypoints[i].position).norm(), 2e-6)
          << name << " " << i;
  }
}

}  // namespace
}  // namespace cellmap
