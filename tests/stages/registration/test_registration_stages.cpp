// The registration.* stages through the framework: report, gate, config errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <map>

#include "pipeline/yaml_io.hpp"
#include "stages/profiles/dataset.hpp"
#include "stages/profiles/load.hpp"
#include "stages/registration/registration_stages.hpp"
#include "tests/stages/registration/registration_test_scans.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/stage_harness.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;
constexpr double kDeg = M_PI / 180.0;

Registry registry() {
  Registry r;
  registerRegistrationStages(r);
  return r;
}

TEST(RegistrationStages, IcpReportsEachPassCorrectionAndQuality) {
  const Pose error = test::randomPassError(0.001, 0.1 * kDeg, 11);
  const test::PerturbedScan scan = test::twoPassScene(error);
  for (const char* stage : {"registration.icp", "registration.gicp", "registration.ndt"}) {
    test::TempDir dir;
    Artifacts a;
    a.put("cloud", scan.recorded);
    const std::string keys = std::string(stage) == "registration.ndt"
                                 ? "voxel: 1.5 mm\nresolution: 10 mm"
                                 : "voxel: 1.5 mm\nreference: sequential";
    const auto run = test::runStage(registry(), stage, keys, a, dir.path());
    ASSERT_EQ(run.stats["passes"].size(), 2u) << stage;
    const auto& second = run.stats["passes"][1];
    EXPECT_EQ(second["pass"], "b");
    EXPECT_TRUE(second["accepted"].get<bool>());
    EXPECT_NEAR(second["rotation_deg"].get<double>(), 0.1, 0.02) << stage;
    EXPECT_GT(second["fitness"].get<double>(), 0.5);
    EXPECT_LT(second["inlier_rmse_mm"].get<double>(), 0.2);
    EXPECT_TRUE(run.stats["passes"][0]["reference"].get<bool>());
    EXPECT_EQ(run.stats["passes_corrected"], 2);
    EXPECT_TRUE(run.warnings.empty());
    const test::PassResidual r =
        test::passResidual(scan.truth, a.get<SensorCloud>("cloud"), 1, Pose::Identity());
    EXPECT_LT(r.max_point_m, 0.0002) << stage;
    EXPECT_LT(r.max_origin_m, 0.0002) << stage;
  }
}

TEST(RegistrationStages, GateStopsOrWarnsAndKeepsThePassAsRecorded) {
  Pose far = Pose::Identity();
  far.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  const test::PerturbedScan scan = test::twoPassScene(far, 10);
  {
    test::TempDir dir;
    Artifacts a;
    a.put("cloud", scan.recorded);
    try {
      (void)test::runStage(registry(), "registration.icp", "", a, dir.path());
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("pass 'b' was not aligned reliably"));
      EXPECT_THAT(e.what(), HasSubstr("min_fitness"));
    }
  }
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", scan.recorded);
  const auto run =
      test::runStage(registry(), "registration.icp", "on_failure: warn", a, dir.path());
  ASSERT_EQ(run.warnings.size(), 1u);
  EXPECT_THAT(run.warnings[0], HasSubstr("stays as recorded"));
  EXPECT_FALSE(run.stats["passes"][1]["accepted"].get<bool>());
  EXPECT_EQ(a.get<SensorCloud>("cloud").points, scan.recorded.points);
}

TEST(RegistrationStages, NoneKeepsTheCloud) {
  const test::PerturbedScan scan = test::twoPassScene(Pose::Identity(), 10);
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", scan.recorded);
  const auto run = test::runStage(registry(), "registration.none", "", a, dir.path());
  EXPECT_EQ(a.get<SensorCloud>("cloud").points, scan.recorded.points);
  EXPECT_EQ(run.stats["passes"].size(), 2u);
}

TEST(RegistrationStages, ConfigErrorsNameTheKey) {
  EXPECT_THAT(test::configErrorOf(registry(), "registration.icp",
                                  "max_correspondence: 5 mm\nfinal_correspondence: 6 mm"),
              HasSubstr("final_correspondence: must be > 0 and <= max_correspondence"));
  EXPECT_THAT(test::configErrorOf(registry(), "registration.icp", "reference: last"),
              HasSubstr("reference"));
  // NDT has no correspondence distance, ICP no NDT cells.
  EXPECT_THAT(test::configErrorOf(registry(), "registration.ndt", "max_correspondence: 5 mm"),
              HasSubstr("unknown key"));
  EXPECT_THAT(test::configErrorOf(registry(), "registration.icp", "resolution: 5 mm"),
              HasSubstr("unknown key"));
  EXPECT_THAT(test::configErrorOf(registry(), "registration.none", "voxel: 1 mm"),
              HasSubstr("unknown key"));
  EXPECT_EQ(test::configErrorOf(registry(), "registration.ndt", "resolution: 1 cm"), "no error");
}

// What config/README.md says weakest_constraint shows on the shipped box_on_pallet: the
// registration.icp keys and the pass order of config/registration.yaml (the circle first), with
// its `reference: sequential` and with `reference: first`, and the straight-down pass_0 first.
// The numbers are read from the document (no drift).
TEST(RegistrationStages, ShippedConfigOnBoxOnPalletShowsTheStraightDownPassSlides) {
  const YamlNode stages =
      YamlNode::loadFile(test::sourceDir() / "config" / "registration.yaml")["stages"];
  std::vector<std::string> passes;
  std::map<std::string, std::string> keys;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const YamlNode stage = stages[i];
    if (stage["stage"].asString() == "profiles.load")
      for (std::size_t p = 0; p < stage["passes"].size(); ++p)
        passes.push_back(stage["passes"][p].asString());
    if (stage["stage"].asString() == "registration.icp")
      for (const std::string& key : stage.keys())
        if (key != "stage") keys[key] = stage[key].asString();
  }
  ASSERT_EQ(passes, (std::vector<std::string>{"pass_3", "pass_0", "pass_1", "pass_2"}))
      << "config/registration.yaml: the circle (pass_3) first";
  ASSERT_EQ(keys["reference"], "sequential");
  const Dataset dataset = readDataset(test::sourceDir() / "datasets" / "box_on_pallet");
  const test::Doc doc("config/README.md");
  const std::vector<std::string> warn_below =
      doc.numbers("Below ([0-9.]+) an accepted pass draws a warning");
  ASSERT_EQ(warn_below.size(), 1u) << "config/README.md no longer states the warning's threshold";
  // Each aligned pass's weakest_constraint and weakest_direction, by name; each warned about
  // exactly when it lies below the threshold the document states.
  const auto weakest = [&](const std::vector<std::string>& order, const std::string& reference) {
    std::string yaml;
    for (const auto& [key, value] : keys)
      yaml += key + ": " + (key == "reference" ? reference : value) + "\n";
    LoadOptions load;
    load.passes = order;
    Artifacts a;
    a.put("cloud", loadDataset(dataset, load).cloud);
    const test::TempDir dir;
    const auto run = test::runStage(registry(), "registration.icp", yaml, a, dir.path());
    std::map<std::string, nlohmann::json> out;
    for (const auto& pass : run.stats["passes"]) {
      std::cout << order.front() << " first, reference " << reference << ": " << pass["pass"]
                << " weakest_constraint " << pass["weakest_constraint"] << " along "
                << pass["weakest_direction"] << "\n";
      EXPECT_TRUE(pass["accepted"].get<bool>()) << pass["pass"];
      if (pass["reference"].get<bool>()) continue;
      out[pass["pass"]] = pass;
      const std::string warning = "pass '" + pass["pass"].get<std::string>() + "': its surfaces";
      EXPECT_EQ(std::any_of(run.warnings.begin(), run.warnings.end(),
                            [&](const std::string& w) { return w.find(warning) == 0; }),
                pass["weakest_constraint"].get<double>() < test::leadingNumber(warn_below[0]))
          << pass["pass"];
    }
    EXPECT_EQ(out.size(), 3u);
    return out;
  };
  const auto oblique = [](const std::map<std::string, nlohmann::json>& run) {
    const double pass_1 = run.at("pass_1")["weakest_constraint"];
    const double pass_2 = run.at("pass_2")["weakest_constraint"];
    return std::make_pair(std::min(pass_1, pass_2), std::max(pass_1, pass_2));
  };

  const auto to_circle = weakest(passes, "first");
  const auto& down = to_circle.at("pass_0");
  const std::string along =
      "pass_0 \\(straight down\\) scores ([0-9.]+) along the box's long side \\(([0-9]+) deg from "
      "the pallet's\\)";
  doc.expect(along, down["weakest_constraint"]);
  // The box's long side is its x (400 mm); the pallet's is the world's x (1200 mm).
  const Eigen::Vector3d direction(down["weakest_direction"][0], down["weakest_direction"][1],
                                  down["weakest_direction"][2]);
  const Pose T_world_box = YamlNode::loadFile(test::sourceDir() / "datasets" / "box_on_pallet" /
                                              "ground_truth.yaml")["T_world_part"]
                               .asPose();
  const auto degrees = [&](const Eigen::Vector3d& axis) {
    return std::acos(std::min(1.0, std::abs(direction.dot(axis)))) / kDeg;
  };
  EXPECT_LT(degrees(T_world_box.rotation().col(0)), 1.0);
  doc.expect(along, degrees(Eigen::Vector3d::UnitX()), 2);
  const std::string first = "the oblique passes ([0-9.]+)–([0-9.]+) \\(";
  doc.expect(first, oblique(to_circle).first, 1);
  doc.expect(first, oblique(to_circle).second, 2);

  const auto shipped = weakest(passes, "sequential");
  const std::string sequential =
      "\\(([0-9.]+)–([0-9.]+) with the config's own `reference: sequential`";
  doc.expect(sequential, oblique(shipped).first, 1);
  doc.expect(sequential, oblique(shipped).second, 2);

  std::vector<std::string> down_first = {"pass_0"};
  for (const std::string& p : passes)
    if (p != "pass_0") down_first.push_back(p);
  const std::vector<std::string> under =
      doc.numbers("with pass_0 first, every pass scores under ([0-9.]+)");
  ASSERT_EQ(under.size(), 1u) << "config/README.md no longer states the pass_0-first bound";
  for (const auto& [name, pass] : weakest(down_first, "first"))
    EXPECT_LT(pass["weakest_constraint"].get<double>(), test::leadingNumber(under[0])) << name;
}

}  // namespace
}  // namespace cellmap
