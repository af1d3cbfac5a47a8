#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "pipeline/yaml_io.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

std::string errorOf(const std::string& text) {
  try {
    (void)YamlNode::loadText(text, "t.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

std::string nested(int depth) {
  return "x: " + std::string(static_cast<std::size_t>(depth - 1), '[') +
         std::string(static_cast<std::size_t>(depth - 1), ']') + "\n";
}

// The checks before yaml-cpp must not refuse what cellmap itself ships: every YAML file of the
// source tree (configs, datasets, scenes, robots, paths) loads.
TEST(YamlIo, EveryShippedYamlFilePassesTheChecks) {
  std::size_t files = 0;
  for (const char* folder : {"config", "datasets", "tools", "tests"})
    for (const auto& e : fs::recursive_directory_iterator(test::sourceDir() / folder)) {
      const auto ext = e.path().extension();
      if (!e.is_regular_file() || (ext != ".yaml" && ext != ".yml")) continue;
      if (e.path().string().find("/corpus/") != std::string::npos) continue;  // hostile seeds
      SCOPED_TRACE(e.path().string());
      EXPECT_NO_THROW((void)YamlNode::loadFile(e.path()));
      ++files;
    }
  EXPECT_GT(files, 10u);
}

TEST(YamlIo, TextThatLooksNestedButIsNotIsRead) {
  EXPECT_EQ(errorOf("a: |\n  " + std::string(100, '[') + "\n  more\nb: 1\n"), "no error");
  EXPECT_EQ(errorOf("a: \"" + std::string(100, '[') + "\"\nb: '[[[['\n"), "no error");
  EXPECT_EQ(errorOf("a: 1 # " + std::string(100, '{') + "\n"), "no error");
  EXPECT_EQ(errorOf("a: it's [1, 2]\n"), "no error");
  EXPECT_EQ(errorOf(nested(64)), "no error");
}

TEST(YamlIo, RefusesBeforeYamlCppWithTheLine) {
  EXPECT_THAT(
      errorOf(nested(65)),
      HasSubstr("deeper than 64 levels; cellmap reads YAML nested at most that deep (t.yaml:1)"));
  EXPECT_THAT(errorOf("a: 1\nb: " + std::string(100000, '[')), HasSubstr("(t.yaml:2)"));
  EXPECT_THAT(errorOf(std::string("a: 1\nb: 2\0\n", 11)), HasSubstr("NUL"));
  EXPECT_THAT(errorOf(std::string("a: 1\nb: 2\0\n", 11)), HasSubstr("(t.yaml:2)"));
  EXPECT_THAT(errorOf("a: \x1b[31m\n"), HasSubstr("control character 0x1B"));
  EXPECT_THAT(errorOf("a: 1\n? [b, c]\n: 2\n"),
              HasSubstr("a key must be a plain name, not a list or a map (t.yaml:2)"));
  EXPECT_THAT(errorOf("a: {b: {[c]: 1}}\n"), HasSubstr("a key must be a plain name"));
  EXPECT_THAT(errorOf(std::string(kMaxYamlBytes + 1, '#')), HasSubstr("at most 8388608 bytes"));
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 7; ++i) {
    bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) bomb += (k ? ", *a" : "*a") + std::to_string(i - 1);
    bomb += "]\n";
  }
  EXPECT_THAT(errorOf(bomb), HasSubstr("YAML nodes"));
  // An alias inside its own anchor's list makes an endless tree (the path fuzzer's timeout,
  // tools/fuzz/corpus/path/timeout_alias_inside_its_own_anchor.yaml): refused at the depth bound.
  EXPECT_THAT(errorOf("a0: &a0 [x, *a0, *a0, *a0, *a0, *a0]\n"),
              HasSubstr("with the aliases expanded (an alias inside the list or map of its own"));
  EXPECT_THAT(errorOf("m: &m {a: 1, b: *m}\n"), HasSubstr("deeper than 256 levels"));
}

TEST(YamlIo, APartPoseFileHoldsOnlyTheTransform) {
  test::TempDir dir;
  const auto good = test::writeFile(
      dir / "good.yaml", "T_world_part: {position: [1, 2, 3], orientation: [0, 0, 0, 2]}\n");
  const Pose T = readPartPose(good, 1e-3);
  EXPECT_NEAR(T.translation().z(), 0.003, 1e-12);
  EXPECT_TRUE(T.linear().isIdentity(1e-12));
  const auto extra = test::writeFile(
      dir / "extra.yaml",
      "T_world_part: {position: [1, 2, 3], orientation: [0, 0, 0, 1]}\nfitness: 0.9\n");
  try {
    (void)readPartPose(extra);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("fitness: unknown key"));
  }
  // A file that declares its unit means it, whatever the caller assumed; elements may carry
  // their own.
  const auto in_mm = test::writeFile(
      dir / "mm.yaml",
      "units: mm\nT_world_part: {position: [1, 2, 3 m], orientation: [0, 0, 0, 1]}\n");
  const Pose M = readPartPose(in_mm, 1.0);
  EXPECT_NEAR(M.translation().x(), 0.001, 1e-12);
  EXPECT_NEAR(M.translation().z(), 3.0, 1e-12);
}

TEST(YamlIo, ALengthOrAngleWithoutUnitIsRefusedUnlessTheFileDeclaresOne) {
  const YamlNode root =
      YamlNode::loadText("a: 0.022\nb: 22 mm\nc: 0\nd: 90\ne: 90 deg\n", "t.yaml");
  EXPECT_DOUBLE_EQ(root["b"].asLength(), 0.022);
  EXPECT_DOUBLE_EQ(root["c"].asLength(), 0.0);
  EXPECT_DOUBLE_EQ(root["a"].asLength("m"), 0.022);
  EXPECT_NEAR(root["e"].asAngle(), M_PI / 2, 1e-12);
  try {
    (void)root["a"].asLength();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("a: 0.022 has no unit: write 0.022 mm or 0.022 m (t.yaml:1)"));
  }
  try {
    (void)root["d"].asAngle();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("d: 90 has no unit: write 90 deg or 90 rad"));
  }
}

}  // namespace
}  // namespace cellmap
