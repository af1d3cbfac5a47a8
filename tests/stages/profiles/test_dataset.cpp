#include <gtest/gtest.h>

#include <algorithm>

#include "pipeline/core/error.hpp"
#include "stages/profiles/dataset.hpp"
#include "tests/stages/profiles/tiny_dataset.hpp"

namespace cellmap {
namespace {

using test::TempDir;
using test::throwsWith;
using test::TinyDataset;
using test::writeFile;

TEST(ReadDataset, ParsesEveryKeyAndResolvesPaths) {
  TempDir dir;
  TinyDataset tiny;
  tiny.time_offset = 0.25;
  tiny.extra_yaml =
      "part:\n  mesh: part/part.stl\n  units: mm\n  nominal_pose: part/nominal_pose.yaml\n"
      "process_path: process_path.yaml\nground_truth: ground_truth.yaml\n";
  writeFile(dir / "part/part.stl", "solid x\nendsolid x\n");
  writeFile(dir / "part/nominal_pose.yaml",
            "T_world_part: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n");
  writeFile(dir / "process_path.yaml", "frame: part\n");
  writeFile(dir / "ground_truth.yaml",
            "T_world_part: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n");
  const auto yaml = tiny.write(dir.path());

  for (const auto& where : {dir.path(), yaml}) {
    const Dataset d = readDataset(where);
    EXPECT_EQ(d.format, "cellmap-dataset/1");
    EXPECT_EQ(d.name, "tiny");
    EXPECT_EQ(d.sensor.vendor, "test");
    EXPECT_EQ(d.sensor.points_per_profile, 4u);
    EXPECT_DOUBLE_EQ(d.sensor.scale_to_m, 1.0);
    EXPECT_EQ(d.calibration.poses, PoseFrame::Flange);
    ASSERT_TRUE(d.calibration.T_flange_sensor.has_value());
    EXPECT_TRUE(test::poseNear(*d.calibration.T_flange_sensor, tiny.T_flange_sensor, 1e-12, 1e-12));
    EXPECT_DOUBLE_EQ(d.calibration.time_offset_s, 0.25);
    ASSERT_EQ(d.passes.size(), 1u);
    EXPECT_EQ(d.passes[0].name, "pass_0");
    EXPECT_EQ(d.passes[0].profiles, dir.path() / "pass_0/profiles.pcd");
    EXPECT_EQ(d.passes[0].stamps, dir.path() / "pass_0/stamps.csv");
    ASSERT_TRUE(d.part.has_value());
    EXPECT_EQ(d.part->mesh, dir.path() / "part/part.stl");
    EXPECT_DOUBLE_EQ(d.part->scale_to_m, 0.001);
    ASSERT_TRUE(d.part->nominal_pose.has_value());
    EXPECT_EQ(*d.process_path, dir.path() / "process_path.yaml");
    EXPECT_EQ(*d.ground_truth, dir.path() / "ground_truth.yaml");
    EXPECT_EQ(d.findPass("pass_0"), std::optional<std::size_t>(0));
    EXPECT_FALSE(d.findPass("nope").has_value());
  }
}

TEST(ReadDataset, SensorRangeNeedsTwoLengthsWithUnits) {
  TempDir dir;
  TinyDataset tiny;
  const auto expectBad = [&](const std::string& range, const std::string& what) {
    tiny.sensor_yaml = "  range: " + range + "\n";
    const auto yaml = tiny.write(dir.path());
    EXPECT_TRUE(throwsWith<InputError>([&] { (void)readDataset(yaml); },
                                       {yaml.string() + ":", "sensor.range", what}))
        << range;
  };
  expectBad("[50, 450]", "50 has no unit: write 50 mm or 50 m");
  expectBad("[50 mm]", "[min, max]");
  expectBad("50 mm", "[min, max]");
  expectBad("[1 m, 50 mm]", "0 <= min < max");
  expectBad("[-1 m, 1 m]", "0 <= min < max");
  expectBad("[50 mm, 2 parsecs]", "length");
  expectBad("[[1 m], 2 m]", "length");
  tiny.sensor_yaml = "  range: [0 mm, 3.5 m]\n";
  const Dataset d = readDataset(tiny.write(dir.path()));
  ASSERT_TRUE(d.sensor.range.has_value());
  EXPECT_DOUBLE_EQ(d.sensor.range->min_m, 0.0);
  EXPECT_DOUBLE_EQ(d.sensor.range->max_m, 3.5);
}

TEST(ReadDataset, OptionalPartsMayBeAbsent) {
  TempDir dir;
  TinyDataset tiny;
  tiny.poses = "sensor";
  const Dataset d = readDataset(tiny.write(dir.path()));
  EXPECT_EQ(d.calibration.poses, PoseFrame::Sensor);
  EXPECT_FALSE(d.part.has_value());
  EXPECT_FALSE(d.process_path.has_value());
  EXPECT_FALSE(d.ground_truth.has_value());
}

TEST(ReadDataset, UnknownTopLevelKeyNamesFileLineAndKey) {
  TempDir dir;
  TinyDataset tiny;
  tiny.extra_yaml = "colour: blue\n";
  const auto yaml = tiny.write(dir.path());
  const std::string text = tiny.yaml();
  const int line = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] { (void)readDataset(yaml); },
      {"colour", "unknown key", yaml.string() + ":" + std::to_string(line)}));
}

TEST(ReadDataset, UnknownNestedKeyNamesDottedKey) {
  TempDir dir;
  TinyDataset tiny;
  const auto yaml = tiny.write(dir.path());
  std::string text = test::readFile(yaml);
  text.replace(text.find("  units: m"), 10, "  unit: m");
  writeFile(yaml, text);
  // sensor.unit is on line 7 of the file.
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)readDataset(yaml); },
                                     {"sensor.unit", yaml.string() + ":7"}));
}

TEST(ReadDataset, MissingReferencedFileIsNamed) {
  TempDir dir;
  TinyDataset tiny;
  const auto yaml = tiny.write(dir.path());
  std::filesystem::remove(dir / "pass_0/stamps.csv");
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)readDataset(yaml); },
                                     {"passes[0].stamps", "does not exist",
                                      (dir / "pass_0/stamps.csv").string(), yaml.string() + ":"}));
}

TEST(ReadDataset, MissingKeysAndBadValues) {
  TempDir dir;
  TinyDataset tiny;
  const auto yaml = tiny.write(dir.path());
  const std::string good = test::readFile(yaml);
  const auto expectError = [&](const std::string& from, const std::string& to,
                               const std::vector<std::string>& parts) {
    std::string text = good;
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    writeFile(yaml, text);
    EXPECT_TRUE(throwsWith<InputError>([&] { (void)readDataset(yaml); }, parts))
        << from << " -> " << to;
  };
  expectError("format: cellmap-dataset/1", "format: cellmap-dataset/2", {"format", "unsupported"});
  expectError("  points_per_profile: 4\n", "", {"sensor", "points_per_profile"});
  expectError("points_per_profile: 4", "points_per_profile: -4",
              {"sensor.points_per_profile", "> 0"});
  expectError("units: m", "units: inch", {"sensor.units", "m or mm"});
  expectError("poses: flange", "poses: elbow", {"calibration.poses", "flange or sensor"});
  expectError("time_offset: 0", "time_offset: soon", {"calibration.time_offset"});
  expectError("name: pass_0", "name: ../x", {"passes[0].name", "folder name"});
  // T_flange_sensor is needed for flange poses.
  const auto b = good.find("  T_flange_sensor");
  const auto e = good.find('\n', b);
  expectError(good.substr(b, e - b + 1), "", {"calibration", "T_flange_sensor"});
}

TEST(ReadDataset, DuplicatePassNames) {
  TempDir dir;
  TinyDataset tiny;
  tiny.passes.push_back(tiny.passes.front());
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)readDataset(tiny.write(dir.path())); },
                                     {"passes[1].name", "duplicate"}));
}

TEST(ReadDataset, FolderWithoutYaml) {
  TempDir dir;
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)readDataset(dir.path()); }, {"dataset.yaml"}));
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)readDataset(dir / "nope.yaml"); },
                                     {"nope.yaml", "does not exist"}));
}

}  // namespace
}  // namespace cellmap
