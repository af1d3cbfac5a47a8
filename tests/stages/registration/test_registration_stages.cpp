// The registration.* stages through the framework: report, gate, config errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "stages/registration/registration_stages.hpp"
#include "tests/stages/registration/registration_test_scans.hpp"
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

}  // namespace
}  // namespace cellmap
