#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pipeline/config.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

struct Example {
  double leaf_size_m = 0.001;
  int count = 3;
  bool flag = false;
  std::string mode = "fast";
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Ones();
  double angle_rad = 0.1;
  std::filesystem::path file = "a.txt";

  void visit(FieldVisitor& v) {
    v.length("leaf_size", leaf_size_m, "edge of a voxel", Range::positive());
    v.integer("count", count, "how many", Range::atLeast(1));
    v.flag("flag", flag, "a switch");
    v.choice("mode", mode, {"fast", "exact"}, "how");
    v.point("min", min, "lower corner");
    v.point("max", max, "upper corner");
    v.angle("angle", angle_rad, "an angle", Range::closed(0, M_PI));
    v.path("file", file, "a file");
  }
  void check(ConfigCheck& c) const {
    c.require((min.array() < max.array()).all(), "max", "must be above min in every axis");
  }
};

Example read(const std::string& yaml, const ConfigSource& source = ConfigSource("cfg.yaml")) {
  ConfigReader reader(YamlNode(YAML::Load(yaml), "cfg.yaml"), source, "stages[1] (x.y)",
                      "stages[1]", "/base");
  return readConfig<Example>(reader);
}

std::string errorOf(const std::string& yaml) {
  try {
    (void)read(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Config, ReadsValuesWithUnitsAndDefaults) {
  const Example e = read(
      "leaf_size: 2 mm\ncount: 5\nflag: true\nmode: exact\nmin: [0, 0, 0]\n"
      "max: [1 m, 200 mm, 3 m]\nangle: 10 deg\nfile: sub/b.txt\n");
  EXPECT_DOUBLE_EQ(e.leaf_size_m, 0.002);
  EXPECT_EQ(e.count, 5);
  EXPECT_TRUE(e.flag);
  EXPECT_EQ(e.mode, "exact");
  EXPECT_DOUBLE_EQ(e.max.y(), 0.2);
  EXPECT_NEAR(e.angle_rad, 10 * M_PI / 180, 1e-12);
  EXPECT_EQ(e.file, std::filesystem::path("/base/sub/b.txt"));
  const Example d = read("{}");
  EXPECT_DOUBLE_EQ(d.leaf_size_m, 0.001);
  EXPECT_EQ(d.file, std::filesystem::path("a.txt"));
}

using ::testing::HasSubstr;

// README "Units": a bare non-zero length or angle is refused with a hint; zero needs no unit.
TEST(Config, ABareLengthOrAngleIsRefusedWithTheKeyAndAHint) {
  EXPECT_THAT(errorOf("leaf_size: 0.5\n"),
              HasSubstr("stages[1] (x.y).leaf_size: 0.5 has no unit: write 0.5 mm or 0.5 m "
                        "(cfg.yaml:1)"));
  EXPECT_THAT(errorOf("angle: 30\n"), HasSubstr("angle: 30 has no unit: write 30 deg or 30 rad"));
  EXPECT_THAT(errorOf("max: [1 m, 2, 3 m]\n"),
              HasSubstr("max: element 1: 2 has no unit: write 2 mm or 2 m"));
  EXPECT_THAT(errorOf("leaf_size: -2e-3\n"), HasSubstr("-2e-3 has no unit"));
  const Example zero = read("angle: 0\nmin: [0, 0, 0]\nmax: [1 m, 1 mm, 1 m]\n");
  EXPECT_EQ(zero.angle_rad, 0.0);
  EXPECT_DOUBLE_EQ(zero.max.y(), 0.001);
}

TEST(Config, UnknownKeyNamesKeyAndLine) {
  const auto msg = errorOf("count: 2\nleaf_sise: 1 mm\n");
  EXPECT_THAT(msg, HasSubstr("stages[1] (x.y).leaf_sise: unknown key"));
  EXPECT_THAT(msg, HasSubstr("leaf_size"));  // lists the keys that exist
  EXPECT_THAT(msg, HasSubstr("(cfg.yaml:2)"));
}

TEST(Config, WrongTypeNamesKeyAndLine) {
  EXPECT_THAT(errorOf("count: many\n"),
              HasSubstr("stages[1] (x.y).count: expected an integer, got 'many' (cfg.yaml:1)"));
  EXPECT_THAT(errorOf("a: 1\nflag: 3\n"), HasSubstr("flag: expected true or false"));
  EXPECT_THAT(errorOf("\n\nmin: [1, 2]\n"), HasSubstr("min: expected three lengths"));
  EXPECT_THAT(errorOf("\n\nmin: [1, 2]\n"), HasSubstr("cfg.yaml:3"));
  EXPECT_THAT(errorOf("leaf_size: 1 parsec\n"), HasSubstr("expected a length"));
  EXPECT_THAT(errorOf("leaf_size: [1]\n"), HasSubstr("expected a length, got a list"));
  EXPECT_THAT(errorOf("mode: slow\n"), HasSubstr("mode: expected one of fast, exact, got 'slow'"));
  EXPECT_THAT(errorOf("angle: 1 mm\n"), HasSubstr("expected an angle"));
}

TEST(Config, OutOfRangeValuesNameTheRule) {
  EXPECT_THAT(errorOf("leaf_size: -1 mm\n"),
              HasSubstr("stages[1] (x.y).leaf_size: must be > 0 mm, got -1 mm (cfg.yaml:1)"));
  EXPECT_THAT(errorOf("count: 0\n"), HasSubstr("count: must be >= 1, got 0"));
  EXPECT_THAT(errorOf("angle: 200 deg\n"), HasSubstr("angle: must be [0, 180] deg"));
  EXPECT_THAT(errorOf("leaf_size: .nan\n"), HasSubstr("leaf_size: expected a length"));
}

TEST(Config, EmptyValueAndDuplicateKeyAreErrorsNotDefaults) {
  EXPECT_THAT(errorOf("count: 2\nleaf_size:\n"),
              HasSubstr("stages[1] (x.y).leaf_size: has no value; give one, or remove the key"));
  EXPECT_THAT(errorOf("leaf_size: 1 mm\ncount: 2\nleaf_size: -2 mm\n"),
              HasSubstr("leaf_size: appears twice (first on line 1); say it once (cfg.yaml:3)"));
  EXPECT_THAT(errorOf("? [a, b]\n: 3\n"), HasSubstr("a key must be a plain name"));
}

TEST(Config, NumbersAreDecimalOnly) {
  EXPECT_THAT(errorOf("leaf_size: 0x10\n"), HasSubstr("expected a length"));
  EXPECT_THAT(errorOf("leaf_size: inf\n"), HasSubstr("expected a length"));
  EXPECT_THAT(errorOf("leaf_size: 1e\n"), HasSubstr("expected a length"));
  EXPECT_DOUBLE_EQ(read("leaf_size: 2e-3 m\n").leaf_size_m, 0.002);
  EXPECT_DOUBLE_EQ(read("leaf_size: .5 mm\n").leaf_size_m, 0.0005);
}

TEST(Config, CrossFieldCheckNamesTheKey) {
  EXPECT_THAT(errorOf("min: [0, 0, 0]\nmax: [1 m, -1 m, 1 m]\n"),
              HasSubstr("stages[1] (x.y).max: must be above min in every axis (cfg.yaml:2)"));
}

TEST(Config, OverriddenValueErrorNamesTheOverride) {
  ConfigSource source("cfg.yaml");
  source.addOverride("stages[1].count", "x.y.count=zero");
  try {
    (void)read("count: zero\n", source);
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("(--set x.y.count=zero)"));
  }
}

TEST(Config, DescribeListsEveryKeyWithDefaults) {
  const auto fields = describeConfig<Example>();
  ASSERT_EQ(fields.size(), 8u);
  EXPECT_EQ(fields[0].key, "leaf_size");
  EXPECT_EQ(fields[0].type, "length");
  EXPECT_EQ(fields[0].default_value, "1 mm");
  EXPECT_EQ(fields[0].range, "> 0 mm");
  EXPECT_EQ(fields[0].doc, "edge of a voxel");
  EXPECT_EQ(fields[3].type, "choice fast|exact");
}

TEST(Config, DumpGivesSiValues) {
  Example e;
  e.leaf_size_m = 0.004;
  const auto j = dumpConfig(e);
  EXPECT_DOUBLE_EQ(j["leaf_size"].get<double>(), 0.004);
  EXPECT_EQ(j["mode"], "fast");
  EXPECT_EQ(j["max"].size(), 3u);
}

}  // namespace
}  // namespace cellmap
