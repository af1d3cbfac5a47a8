// Robot passes, clocks, pose errors, determinism, the written dataset, scene YAML errors, and the
// shipped default dataset.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "pipeline/yaml_io.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/test_support.hpp"
#include "tests/tools/simulator/sim_fixtures.hpp"
#include "tools/simulator/mesh_gen.hpp"
#include "tools/simulator/robot_pass.hpp"
#include "tools/simulator/scene_config.hpp"
#include "tools/simulator/simulate.hpp"

namespace cellmap::sim {
namespace {

namespace fs = std::filesystem;
using cellmap::test::poseNear;
using cellmap::test::readFile;
using cellmap::test::TempDir;
using cellmap::test::writeFile;
using Eigen::Vector3d;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::vector<std::string> lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<StampedPose> readTum(const fs::path& file) {
  std::vector<StampedPose> out;
  for (const auto& l : lines(file)) {
    if (l.empty() || l[0] == '#') continue;
    std::istringstream s(l);
    double t, x, y, z, qx, qy, qz, qw;
    s >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
    EXPECT_FALSE(s.fail()) << file << ": " << l;
    out.push_back({t, makePose({x, y, z}, {qx, qy, qz, qw})});
  }
  return out;
}

/// The PCD header's fields by name (WIDTH, HEIGHT, DATA, FIELDS ...).
std::map<std::string, std::string> pcdHeader(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::map<std::string, std::string> h;
  for (std::string l; std::getline(in, l);) {
    if (l.empty() || l[0] == '#') continue;
    const auto space = l.find(' ');
    h[l.substr(0, space)] = space == std::string::npos ? "" : l.substr(space + 1);
    if (l.rfind("DATA", 0) == 0) break;
  }
  return h;
}

struct DatasetCounts {
  std::size_t passes = 0, profiles = 0, valid = 0;
};

/// Checks a dataset folder against datasets/README.md and counts what it holds.
DatasetCounts checkDataset(const fs::path& dir) {
  DatasetCounts counts;
  const YamlNode root = YamlNode::loadFile(dir / "dataset.yaml");
  root.expectOnlyKeys({"format", "name", "sensor", "calibration", "passes", "part", "process_path",
                       "ground_truth"});
  EXPECT_EQ(root["format"].asString(), "cellmap-dataset/1");
  root["sensor"].expectOnlyKeys({"vendor", "model", "points_per_profile", "units"});
  const auto width = static_cast<std::size_t>(root["sensor"]["points_per_profile"].asInt());
  EXPECT_EQ(root["sensor"]["units"].asString(), "m");
  root["calibration"].expectOnlyKeys({"poses", "T_flange_sensor", "time_offset"});
  EXPECT_EQ(root["calibration"]["poses"].asString(), "flange");
  const Pose T_flange_sensor = root["calibration"]["T_flange_sensor"].asPose();
  const double time_offset = root["calibration"]["time_offset"].asDouble();

  const YamlNode gt = YamlNode::loadFile(dir / root["ground_truth"].asString());
  gt.expectOnlyKeys({"T_world_part", "sensor_poses"});
  (void)gt["T_world_part"].asPose();

  const YamlNode passes = root["passes"];
  for (std::size_t i = 0; i < passes.size(); ++i) {
    const YamlNode pass = passes[i];
    pass.expectOnlyKeys({"name", "profiles", "stamps", "poses"});
    const std::string name = pass["name"].asString();
    SCOPED_TRACE("pass " + name);
    const fs::path pcd = dir / pass["profiles"].asString();
    const auto header = pcdHeader(pcd);
    EXPECT_EQ(header.at("FIELDS"), "x y z");
    EXPECT_EQ(header.at("DATA"), "binary_compressed");
    EXPECT_EQ(std::stoul(header.at("WIDTH")), width);
    const std::size_t height = std::stoul(header.at("HEIGHT"));

    pcl::PointCloud<pcl::PointXYZ> cloud;
    EXPECT_EQ(pcl::io::loadPCDFile(pcd.string(), cloud), 0);
    EXPECT_EQ(cloud.width, width);
    EXPECT_EQ(cloud.height, height);
    for (const auto& p : cloud.points)
      if (std::isfinite(p.x)) ++counts.valid;

    const auto stamp_lines = lines(dir / pass["stamps"].asString());
    EXPECT_EQ(stamp_lines.at(0), "index,time,encoder");
    EXPECT_EQ(stamp_lines.size(), height + 1);
    std::vector<double> stamps;
    for (std::size_t r = 1; r < stamp_lines.size(); ++r) {
      std::istringstream s(stamp_lines[r]);
      std::size_t index = 0;
      double t = 0;
      long long encoder = -1;
      char c1 = 0, c2 = 0;
      s >> index >> c1 >> t >> c2 >> encoder;
      EXPECT_TRUE(!s.fail() && c1 == ',' && c2 == ',') << stamp_lines[r];
      EXPECT_EQ(index, r - 1);
      EXPECT_EQ(encoder, 0);
      if (!stamps.empty()) {
        EXPECT_GT(t, stamps.back());
      }
      stamps.push_back(t);
    }
    // The robot's log covers every profile; the truth has one pose per profile stamp.
    const Trajectory robot(readTum(dir / pass["poses"].asString()));
    EXPECT_LT(robot.startTime(), stamps.front() + time_offset);
    EXPECT_GT(robot.endTime(), stamps.back() + time_offset);
    const auto truth = readTum(dir / gt["sensor_poses"][name].asString());
    EXPECT_EQ(truth.size(), height);
    for (std::size_t r = 0; r < truth.size() && r < stamps.size(); r += 37) {
      EXPECT_NEAR(truth[r].t, stamps[r], 1e-9);
      (void)(robot.at(stamps[r] + time_offset) * T_flange_sensor);
    }
    ++counts.passes;
    counts.profiles += height;
  }
  if (root.has("part")) {
    const YamlNode part = root["part"];
    part.expectOnlyKeys({"mesh", "units", "nominal_pose"});
    EXPECT_FALSE(loadMesh(dir / part["mesh"].asString()).empty());
    const YamlNode nominal = YamlNode::loadFile(dir / part["nominal_pose"].asString());
    nominal.expectOnlyKeys({"T_world_part"});
    (void)nominal["T_world_part"].asPose();
  }
  if (root.has("process_path")) {
    const YamlNode path = YamlNode::loadFile(dir / root["process_path"].asString());
    EXPECT_EQ(path["frame"].asString(), "part");
    EXPECT_GE(path["waypoints"].size(), 2u);
  }
  EXPECT_TRUE(fs::exists(dir / "README.md"));
  return counts;
}

/// Expects a cellmap::Error whose location names the file, a line and the key.
void expectErrorAt(const fs::path& scene, const std::string& key, int line) {
  try {
    (void)loadSceneConfig(scene);
    ADD_FAILURE() << "expected an error at " << key;
  } catch (const Error& e) {
    EXPECT_EQ(e.where().file, scene.string()) << e.what();
    EXPECT_EQ(e.where().key, key) << e.what();
    EXPECT_EQ(e.where().line, std::optional<int>(line)) << e.what();
    EXPECT_NE(std::string(e.what()).find(scene.string()), std::string::npos) << e.what();
  }
}

TEST(RobotPass, LineSweepAtSpeedWithTheHandEye) {
  SweepConfig s;
  s.T_world_sensor_start = test::lookingDown({0, 0, 0.5});
  s.end = Vector3d(0.3, 0.4, 0.5);
  s.speed = 0.25;
  Pose T_flange_sensor = Pose::Identity();
  T_flange_sensor.translation() = Vector3d(0.0, 0.02, 0.1);
  T_flange_sensor.linear() = Eigen::AngleAxisd(0.5, Vector3d::UnitZ()).toRotationMatrix();
  const RobotPass pass(s, T_flange_sensor);
  EXPECT_NEAR(pass.length(), 0.5, 1e-12);
  EXPECT_NEAR(pass.duration(), 2.0, 1e-12);
  EXPECT_TRUE(poseNear(
      pass.T_world_sensor(2.0),
      [&] {
        Pose T = s.T_world_sensor_start;
        T.translation() = s.end;
        return T;
      }(),
      1e-12, 1e-12));
  EXPECT_NEAR((pass.T_world_sensor(1.0).translation() - Vector3d(0.15, 0.2, 0.5)).norm(), 0.0,
              1e-12);
  EXPECT_TRUE(
      poseNear(pass.T_world_flange(0.7) * T_flange_sensor, pass.T_world_sensor(0.7), 1e-12, 1e-12));
  // Before the start and after the end the motion goes on (run-in, run-out).
  EXPECT_NEAR((pass.T_world_sensor(-0.4).translation() - Vector3d(-0.06, -0.08, 0.5)).norm(), 0.0,
              1e-12);
}

TEST(RobotPass, ArcSweepTurnsAboutItsAxis) {
  SweepConfig s;
  s.kind = SweepConfig::Kind::Arc;
  s.T_world_sensor_start = test::lookingDown({0.5, 0, 0.4});
  s.center = Vector3d(0.0, 0.0, 1.0);
  s.axis = Vector3d(0, 0, 2);
  s.angle = 90 * kDeg;
  s.speed = 0.5;
  const RobotPass pass(s, Pose::Identity());
  EXPECT_NEAR(pass.length(), 0.5 * 90 * kDeg, 1e-12);
  const Pose end = pass.T_world_sensor(pass.duration());
  EXPECT_NEAR((end.translation() - Vector3d(0.0, 0.5, 0.4)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(rotationAngle(end, s.T_world_sensor_start), 90 * kDeg, 1e-9);
  for (double tau : {0.3, 0.9, 1.4})
    EXPECT_NEAR(pass.T_world_sensor(tau).translation().head<2>().norm(), 0.5, 1e-12);
}

TEST(RobotPass, RigidErrorHasTheConfiguredSize) {
  const Pose E = randomRigidError(0.002, 0.1 * kDeg, 17);
  EXPECT_NEAR(E.translation().norm(), 0.002, 1e-12);
  EXPECT_NEAR(rotationAngle(E, Pose::Identity()), 0.1 * kDeg, 1e-12);
  EXPECT_FALSE(poseNear(randomRigidError(0.002, 0.1 * kDeg, 18), E, 1e-6, 1e-6))
      << "seeded directions";
  EXPECT_TRUE(poseNear(randomRigidError(0.0, 0.0, 17), Pose::Identity(), 0, 0));
}

TEST(Simulate, PoseLogHasItsOwnRateAndClock) {
  TempDir dir;
  const SceneConfig scene = loadSceneConfig(test::writeTinyScene(dir.path(), cellmap::test::kSeed));
  const SimulatedDataset data = runSimulation(scene);
  ASSERT_EQ(data.passes.size(), 2u);
  double previous_end = 0;
  for (const auto& pass : data.passes) {
    SCOPED_TRACE(pass.name);
    ASSERT_GE(pass.stamps.size(), 100u);
    for (std::size_t k = 1; k < pass.stamps.size(); ++k)
      EXPECT_NEAR(pass.stamps[k] - pass.stamps[k - 1], 1.0 / 500, 1e-9) << "profiles at 500 Hz";
    for (std::size_t j = 1; j < pass.robot_log.size(); ++j)
      EXPECT_NEAR(pass.robot_log[j].t - pass.robot_log[j - 1].t, 1.0 / 250, 1e-9)
          << "poses at 250 Hz";
    EXPECT_GT(pass.stamps.front(), previous_end) << "passes follow each other";
    previous_end = pass.stamps.back();
    // Robot time = sensor time + 13.7 ms; the log starts before the first profile and ends after
    // the last.
    const Trajectory log(pass.robot_log);
    EXPECT_LT(log.startTime(), pass.stamps.front() + 0.0137);
    EXPECT_GT(log.endTime(), pass.stamps.back() + 0.0137);
    // The two clocks do not tick together: most profiles fall between two pose samples.
    std::set<long long> robot_us;
    for (const auto& p : pass.robot_log) robot_us.insert(std::llround(p.t * 1e6));
    std::size_t shared = 0;
    for (double t : pass.stamps) shared += robot_us.count(std::llround((t + 0.0137) * 1e6));
    EXPECT_LT(shared, pass.stamps.size() / 10);
    // Without a pose error, the log interpolated to a profile's robot time and composed with the
    // hand-eye transform gives the true sensor pose — up to the chord error of lerp on the arc
    // (4 mm between samples at ~0.3 m radius: a few µm).
    for (std::size_t k = 0; k < pass.stamps.size(); k += 7)
      EXPECT_TRUE(poseNear(log.at(pass.stamps[k] + 0.0137) * scene.robot.T_flange_sensor,
                           pass.true_sensor_poses[k].T, 2e-5, 1e-6));
  }
  EXPECT_NEAR(data.passes.front().stamps.front(), 1000.0, 1e-12);
}

TEST(Simulate, PoseErrorSeparatesTheLogFromTheTruth) {
  TempDir dir;
  const SceneConfig scene = loadSceneConfig(
      test::writeTinyScene(dir.path(), cellmap::test::kSeed,
                           "  pose_error: {translation: 1.5 mm, rotation: 0.2 deg}\n"));
  EXPECT_NEAR(scene.robot.pose_error_translation, 0.0015, 1e-12);
  const SimulatedDataset data = runSimulation(scene);
  std::vector<Pose> errors;
  for (const auto& pass : data.passes) {
    const Trajectory log(pass.robot_log);
    for (std::size_t k = 0; k < pass.stamps.size(); k += 11) {
      const Pose reported = log.at(pass.stamps[k] + 0.0137);
      const Pose truth = pass.true_sensor_poses[k].T * scene.robot.T_flange_sensor.inverse();
      EXPECT_NEAR(translationDistance(reported, truth), 0.0015, 2e-5);  // lerp on the arc
      EXPECT_NEAR(rotationAngle(reported, truth), 0.2 * kDeg, 1e-5);
    }
    errors.push_back(pass.flange_error);
  }
  EXPECT_FALSE(poseNear(errors[0], errors[1], 1e-6, 1e-6)) << "each pass has its own error";
}

TEST(Simulate, SameSeedSameFilesWhateverTheThreads) {
  TempDir dir;
  const fs::path scene = test::writeTinyScene(dir / "scene", cellmap::test::kSeed);
  const SimulationSummary a = simulate(scene, dir / "a");
  const SimulationSummary b = simulate(scene, dir / "b");
  EXPECT_EQ(a.points, b.points);
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "a")) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), dir / "a");
    ASSERT_TRUE(fs::exists(dir / "b" / rel)) << rel;
    EXPECT_EQ(readFile(entry.path()), readFile(dir / "b" / rel)) << rel << " differs";
    ++files;
  }
  EXPECT_GE(files, 12u);
  // One thread or two: the same profiles.
  const SceneConfig config = loadSceneConfig(scene);
  const SimulatedDataset one = runSimulation(config, {}, 1), two = runSimulation(config, {}, 2);
  for (std::size_t i = 0; i < one.passes.size(); ++i)
    for (std::size_t k = 0; k < one.passes[i].profiles.size(); ++k)
      for (std::size_t c = 0; c < one.passes[i].profiles[k].points.size(); ++c) {
        const auto& p = one.passes[i].profiles[k].points[c];
        const auto& q = two.passes[i].profiles[k].points[c];
        ASSERT_TRUE(p == q || (std::isnan(p.x()) && std::isnan(q.x())));
      }
  // Another seed: other noise.
  const SimulationSummary other =
      simulate(test::writeTinyScene(dir / "scene2", cellmap::test::kSeed + 1), dir / "c");
  EXPECT_EQ(other.profiles, a.profiles);
  EXPECT_NE(readFile(dir / "a" / "forward" / "profiles.pcd"),
            readFile(dir / "c" / "forward" / "profiles.pcd"));
}

TEST(Simulate, WrittenDatasetParses) {
  TempDir dir;
  std::vector<double> fractions;
  const SimulationSummary summary =
      simulate(test::writeTinyScene(dir / "scene", cellmap::test::kSeed), dir / "out",
               [&](double f) { fractions.push_back(f); });
  EXPECT_EQ(summary.passes, 2u);
  EXPECT_GT(summary.points, 1000u);
  EXPECT_GT(summary.outliers, 0u);
  EXPECT_LE(summary.outliers, summary.points);
  EXPECT_GT(summary.seconds, 0.0);
  ASSERT_FALSE(fractions.empty());
  EXPECT_DOUBLE_EQ(fractions.front(), 0.0);
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));

  const fs::path out = dir / "out";
  for (const char* f :
       {"dataset.yaml", "forward/profiles.pcd", "forward/stamps.csv", "forward/poses.tum",
        "around/profiles.pcd", "part/part.stl", "part/nominal_pose.yaml", "process_path.yaml",
        "ground_truth.yaml", "ground_truth/forward.tum", "README.md"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  const DatasetCounts counts = checkDataset(out);
  EXPECT_EQ(counts.passes, summary.passes);
  EXPECT_EQ(counts.profiles, summary.profiles);
  EXPECT_EQ(counts.valid, summary.points);

  // The part mesh in the part frame, the truth and the nominal pose as the scene says.
  EXPECT_NEAR(loadMesh(out / "part" / "part.stl").bounds().second.z(), 0.08, 1e-6);
  const Pose truth = YamlNode::loadFile(out / "ground_truth.yaml")["T_world_part"].asPose();
  EXPECT_NEAR((truth.translation() - Vector3d(0.01, 0.02, 0.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(rotationAngle(truth, Pose::Identity()), 10 * kDeg, 1e-6);
  const Pose nominal =
      YamlNode::loadFile(out / "part" / "nominal_pose.yaml")["T_world_part"].asPose();
  EXPECT_TRUE(poseNear(nominal, Pose::Identity(), 1e-12, 1e-12));
  EXPECT_EQ(readFile(out / "process_path.yaml"), readFile(dir / "scene" / "path.yaml"));
  // No temporaries left behind.
  for (const auto& entry : fs::recursive_directory_iterator(out))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST(SceneConfig, UnknownKeyNamesFileLineAndKey) {
  TempDir dir;
  const fs::path scene = test::writeTinyScene(dir.path(), cellmap::test::kSeed);
  std::string text = readFile(scene);
  text.replace(text.find("  range_noise:"), 0, "  rnage_noise: 1 mm\n");
  writeFile(scene, text);
  int line = 1;
  for (std::size_t i = 0; i < text.find("  rnage_noise"); ++i) line += text[i] == '\n';
  expectErrorAt(scene, "sensor.rnage_noise", line);
}

TEST(SceneConfig, UnknownTopLevelAndPassKeys) {
  TempDir dir;
  const fs::path scene = test::writeTinyScene(dir.path(), cellmap::test::kSeed);
  const std::string text = readFile(scene);
  writeFile(scene, "colour: red\n" + text);
  expectErrorAt(scene, "colour", 1);
  std::string pass = text;
  pass.replace(pass.find("    speed_mm_s: 1000\n"), 0, "    sped: 3\n");
  writeFile(scene, pass);
  int line = 1;
  for (std::size_t i = 0; i < pass.find("    sped"); ++i) line += pass[i] == '\n';
  expectErrorAt(scene, "passes[0].sped", line);
}

TEST(SceneConfig, MissingMeshFileNamesFileLineAndKey) {
  TempDir dir;
  const fs::path scene = test::writeTinyScene(dir.path(), cellmap::test::kSeed);
  fs::remove(dir / "block.stl");
  const std::string text = readFile(scene);
  int line = 1;
  for (std::size_t i = 0; i < text.find("    file: block.stl"); ++i) line += text[i] == '\n';
  expectErrorAt(scene, "meshes.block.file", line);
  try {
    (void)simulate(scene, dir / "out");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("block.stl"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "dataset.yaml")) << "nothing written on bad input";
}

TEST(SceneConfig, BadValuesNameTheirKey) {
  TempDir dir;
  const fs::path scene = test::writeTinyScene(dir.path(), cellmap::test::kSeed);
  const std::string text = readFile(scene);
  auto withReplaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    writeFile(scene, t);
    int line = 1;
    for (std::size_t i = 0; i < t.find(to); ++i) line += t[i] == '\n';
    return line;
  };
  int line = withReplaced("  mesh: block\n", "  mesh: crate\n");
  expectErrorAt(scene, "part.mesh", line);
  line = withReplaced("  measuring_range: 300 mm\n", "  measuring_range: -3 mm\n");
  expectErrorAt(scene, "sensor.measuring_range", line);
  line = withReplaced("  field_width: 300 mm\n", "  field_width: 300 parsecs\n");
  expectErrorAt(scene, "sensor.field_width", line);
  line = withReplaced("    sweep: arc\n", "    sweep: spiral\n");
  expectErrorAt(scene, "passes[1].sweep", line);
  line = withReplaced("    T_world_block:", "    T_world_blok:");
  expectErrorAt(scene, "meshes.block.T_world_blok", line);
}

TEST(SceneConfig, MeshUnitsScaleTheMesh) {
  TempDir dir;
  const fs::path scene = test::writeTinyScene(dir.path(), cellmap::test::kSeed);
  writeStl(dir / "block.stl", test::cuboid({-100, -75, 0}, {100, 75, 80}));  // the block in mm
  std::string text = readFile(scene);
  text.replace(text.find("    units: m\n"), 12, "    units: mm\n");
  writeFile(scene, text);
  const SceneConfig config = loadSceneConfig(scene);
  EXPECT_DOUBLE_EQ(config.meshes[1].scale, 0.001);
  const SimulatedDataset data = runSimulation(config);
  EXPECT_NEAR(data.part_mesh.bounds().second.z(), 0.08, 1e-6);
}

// The shipped default dataset: what datasets/box_on_pallet/README.md promises.
TEST(DefaultDataset, BoxOnPalletIsCompleteAndWithinBudget) {
  const fs::path dir = cellmap::test::sourceDir() / "datasets" / "box_on_pallet";
  ASSERT_TRUE(fs::exists(dir / "dataset.yaml")) << dir;
  const DatasetCounts counts = checkDataset(dir);
  EXPECT_GE(counts.passes, 2u);
  EXPECT_GE(counts.valid, 300000u);
  EXPECT_LE(counts.valid, 1000000u);
  std::uintmax_t bytes = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file()) bytes += entry.file_size();
  EXPECT_LT(bytes, 10u * 1000u * 1000u);
  // The scene's meshes are the ones the generator makes, and the part is the box.
  const SceneConfig scene = loadSceneConfig(dir / "scene" / "scene.yaml");
  ASSERT_TRUE(scene.part);
  EXPECT_EQ(scene.part->mesh, "box");
  for (const auto& m : scene.meshes) {
    const TriangleMesh expected = m.name == "box"      ? makeOpenBox()
                                  : m.name == "pallet" ? makeEurPallet()
                                                       : makeFloor(4.0);
    EXPECT_EQ(loadMesh(m.file, m.scale).triangles.size(), expected.triangles.size()) << m.name;
  }
  EXPECT_EQ(loadMesh(dir / "part" / "part.stl").triangles.size(), makeOpenBox().triangles.size());

  // Its README (written by the simulation that made it) counts what the folder holds, and
  // config/README.md quotes its outlier count.
  const cellmap::test::Doc readme("datasets/box_on_pallet/README.md");
  const auto all = readme.row("| pass | sweep |", "**all**");
  ASSERT_EQ(all.size(), 10u) << "datasets/box_on_pallet/README.md: no 'all' row";
  EXPECT_EQ(cellmap::test::leadingNumber(all[4]), static_cast<double>(counts.profiles));
  EXPECT_EQ(cellmap::test::leadingNumber(all[5]), static_cast<double>(counts.valid));
  const cellmap::test::Doc configs("config/README.md");
  const std::string stray = "multiple reflections, ([0-9]+) of ([0-9]+) k points\\)";
  configs.expect(stray, cellmap::test::leadingNumber(all[7]));
  configs.expect(stray, static_cast<double>(counts.valid) / 1e3, 2);
}

// Not run by default: remakes the shipped dataset's meshes and the dataset itself.
//   test_simulator --gtest_also_run_disabled_tests --gtest_filter='*RegenerateBoxOnPallet'
TEST(DefaultDataset, DISABLED_RegenerateBoxOnPallet) {
  const fs::path dir = cellmap::test::sourceDir() / "datasets" / "box_on_pallet";
  writeStl(dir / "scene" / "floor.stl", makeFloor(4.0));
  writeStl(dir / "scene" / "pallet.stl", makeEurPallet());
  writeStl(dir / "scene" / "box.stl", makeOpenBox());
  const SimulationSummary s = simulate(dir / "scene" / "scene.yaml", dir, [](double f) {
    static int last = -1;
    if (static_cast<int>(f * 10) == last) return;
    last = static_cast<int>(f * 10);
    std::printf("  %3.0f %%\n", 100 * f);
  });
  std::printf("passes %zu, profiles %zu, points %zu, dropouts %zu, outliers %zu, %.2f s\n",
              s.passes, s.profiles, s.points, s.dropouts, s.outliers, s.seconds);
}

/// The large welding cell's meshes as makeWeldingCell() makes them, by file name.
std::vector<std::pair<std::string, TriangleMesh>> weldingCellMeshes() {
  WeldingCell cell = makeWeldingCell();
  return {{"floor.stl", cell.floor},
          {"fence.stl", cell.fence},
          {"pedestal.stl", cell.pedestal},
          {"fixtures.stl", cell.fixtures},
          {"conveyor.stl", cell.conveyor}};
}

// The shipped meshes of datasets/welding_cell are the generated ones (so the scene's documented
// dimensions hold), and the scene asks for what the scale test needs: >= 20 passes and
// >= 30 M rays in the cell's 6 m x 4 m.
TEST(WeldingCell, ShippedSceneIsTheGeneratedCell) {
  const fs::path dir = cellmap::test::sourceDir() / "datasets" / "welding_cell";
  TempDir tmp;
  for (const auto& [name, mesh] : weldingCellMeshes()) {
    writeStl(tmp.path() / name, mesh);
    EXPECT_EQ(readFile(dir / name), readFile(tmp.path() / name)) << name;
  }
  const SceneConfig scene = loadSceneConfig(dir / "scene.yaml");
  EXPECT_GE(scene.passes.size(), 20u);
  double rays = 0.0;
  for (const SweepConfig& p : scene.passes) {
    const double length = (p.end - p.T_world_sensor_start.translation()).norm();
    rays += (std::floor(length / p.speed * scene.sensor.profile_rate_hz) + 1.0) *
            scene.sensor.points_per_profile;
  }
  EXPECT_GE(rays, 30e6);
  EXPECT_LE(rays, scene.max_rays);
}

// Not run by default: remakes the welding cell's meshes.
//   test_simulator --gtest_also_run_disabled_tests --gtest_filter='*RegenerateWeldingCell'
TEST(WeldingCell, DISABLED_RegenerateWeldingCell) {
  const fs::path dir = cellmap::test::sourceDir() / "datasets" / "welding_cell";
  for (const auto& [name, mesh] : weldingCellMeshes()) writeStl(dir / name, mesh);
}

}  // namespace
}  // namespace cellmap::sim
