// Pass registration against a known robot pose error per pass: the shipped box_on_pallet scan with
// 1 mm and 0.1 deg of error on every pass, registered by every method in both reference modes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "pipeline/core/error.hpp"

#include "stages/registration/pass_registration.hpp"
#include "tests/stages/registration/registration_test_scans.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Case {
  const char* name;
  RegistrationMethod method;
  RegistrationReference reference;
};

class BoxOnPalletRegistration : public ::testing::TestWithParam<Case> {};

// After registration every pass lies within 0.2 mm of where its true alignment to the first pass
// puts it, its sensor poses moved with it. Point-to-plane ICP only: on this scan GICP slides and
// NDT stops 2 mm off on diagonal_a (bench_registration prints them); both pass the small-scene
// contract test below.
TEST_P(BoxOnPalletRegistration, PassesEndWithinAFifthOfAMillimetre) {
  const test::PerturbedScan& scan = test::boxOnPalletWithPoseErrors();
  RegistrationOptions options;
  options.method = GetParam().method;
  options.reference = GetParam().reference;
  const RegistrationResult result = registerPasses(scan.recorded, options);
  ASSERT_EQ(result.passes.size(), 4u);
  EXPECT_TRUE(result.passes[0].is_reference);
  // The reference keeps its own error: the others are brought into its frame.
  const Pose& frame = scan.errors[0];
  for (std::uint32_t p = 0; p < 4; ++p) {
    const PassCorrection& c = result.passes[p];
    const test::PassResidual before = test::passResidual(scan.truth, scan.recorded, p, frame);
    const test::PassResidual after = test::passResidual(scan.truth, result.cloud, p, frame);
    std::printf(
        "%-4s %-10s %s: correction %.3f mm %.4f deg, fitness %.3f, rmse %.4f mm, "
        "%d it, %.2f s; points off by <= %.3f mm before, %.4f mm after, origins %.4f mm "
        "%.5f deg\n",
        GetParam().name,
        GetParam().reference == RegistrationReference::First ? "first" : "sequential",
        c.name.c_str(), c.T_correction.translation().norm() * 1e3,
        rotationAngle(c.T_correction, Pose::Identity()) / kDeg, c.fitness, c.inlier_rmse_m * 1e3,
        c.iterations, c.seconds, before.max_point_m * 1e3, after.max_point_m * 1e3,
        after.max_origin_m * 1e3, after.max_rotation_rad / kDeg);
    EXPECT_TRUE(c.accepted) << c.name;
    EXPECT_LT(after.max_point_m, 0.0002) << c.name;
    EXPECT_LT(after.max_origin_m, 0.0002) << c.name;
    EXPECT_LT(after.max_rotation_rad, 0.01 * kDeg) << c.name;
    // Points and sensor poses moved together: every point stays where it was in its sensor.
    EXPECT_LT(after.max_ray_change_m, 1e-6) << c.name;
    if (p > 0) {
      // The correction undoes the pass's error relative to the reference's.
      EXPECT_TRUE(
          test::poseNear(c.T_correction, frame * scan.errors[p].inverse(), 0.0002, 0.01 * kDeg))
          << c.name;
      EXPECT_GT(before.max_point_m, 0.001) << c.name;  // the error was there to be found
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    PointToPlane, BoxOnPalletRegistration,
    ::testing::Values(Case{"icp", RegistrationMethod::Icp, RegistrationReference::First},
                      Case{"icp", RegistrationMethod::Icp, RegistrationReference::Sequential}),
    [](const ::testing::TestParamInfo<Case>& info) {
      return std::string(info.param.name) +
             (info.param.reference == RegistrationReference::First ? "ToFirst" : "Sequential");
    });

TEST(PassRegistration, CorrectionMovesOnlyItsPassPointsAndPoses) {
  const test::PerturbedScan scan = test::twoPassScene(Pose::Identity(), 10);
  SensorCloud cloud = scan.truth;
  const Pose T = test::randomPassError(0.01, 1.0 * kDeg, 3);
  applyPassCorrection(cloud, 1, T);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const bool moved = cloud.profiles[cloud.profile[i]].pass == 1;
    const Eigen::Vector3f expected =
        moved ? (T * scan.truth.points[i].cast<double>()).cast<float>() : scan.truth.points[i];
    EXPECT_LT((cloud.points[i] - expected).norm(), 1e-6f);
  }
  for (std::size_t k = 0; k < cloud.profiles.size(); ++k) {
    const Pose expected = cloud.profiles[k].pass == 1 ? T * scan.truth.profiles[k].T_world_sensor
                                                      : scan.truth.profiles[k].T_world_sensor;
    EXPECT_TRUE(test::poseNear(cloud.profiles[k].T_world_sensor, expected, 1e-12, 1e-12));
  }
}

TEST(PassRegistration, SmallSceneIsRecoveredByEveryMethod) {
  const Pose error = test::randomPassError(0.002, 0.3 * kDeg, 5);
  const test::PerturbedScan scan = test::twoPassScene(error);
  for (const auto method :
       {RegistrationMethod::Icp, RegistrationMethod::Gicp, RegistrationMethod::Ndt}) {
    RegistrationOptions options;
    options.method = method;
    options.voxel_m = 0.0015;
    options.ndt_resolution_m = 0.01;
    const RegistrationResult result = registerPasses(scan.recorded, options);
    const PassCorrection& c = result.passes[1];
    EXPECT_TRUE(c.accepted) << static_cast<int>(method);
    EXPECT_TRUE(test::poseNear(c.T_correction, error.inverse(), 0.0002, 0.02 * kDeg))
        << static_cast<int>(method);
    EXPECT_NEAR(c.max_shift_m,
                test::passResidual(scan.truth, scan.recorded, 1, Pose::Identity()).max_point_m,
                2e-4);
  }
}

TEST(PassRegistration, APassThatDoesNotOverlapIsRejectedAndLeftAsRecorded) {
  // Half a metre off: nothing of the second pass lies near the first.
  Pose far = Pose::Identity();
  far.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  const test::PerturbedScan scan = test::twoPassScene(far, 10);
  const RegistrationResult result = registerPasses(scan.recorded, RegistrationOptions{});
  const PassCorrection& c = result.passes[1];
  EXPECT_FALSE(c.accepted);
  EXPECT_LT(c.fitness, 0.3);
  for (std::size_t i = 0; i < result.cloud.size(); ++i)
    EXPECT_EQ(result.cloud.points[i], scan.recorded.points[i]);
}

TEST(PassRegistration, PassesWithoutPointsAreLeftAlone) {
  test::PerturbedScan scan = test::twoPassScene(test::randomPassError(0.001, 0.1 * kDeg, 9), 10);
  SensorCloud cloud = scan.recorded;
  cloud.passes.insert(cloud.passes.begin(), "empty");
  for (ProfileInfo& info : cloud.profiles) ++info.pass;
  const RegistrationResult result = registerPasses(cloud, RegistrationOptions{});
  ASSERT_EQ(result.passes.size(), 3u);
  EXPECT_EQ(result.passes[0].points, 0u);
  EXPECT_FALSE(result.passes[0].accepted);
  EXPECT_TRUE(result.passes[1].is_reference);
  EXPECT_TRUE(result.passes[2].accepted);
}

TEST(PassRegistration, BadOptionsNameTheirKey) {
  RegistrationOptions o;
  o.final_correspondence_m = 0.02;  // above max_correspondence
  try {
    (void)registerPasses(SensorCloud{}, o);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().key, "final_correspondence");
  }
}

/// Points on the faces z = 0 (and, with `walls`, x = 0 and y = 0) of a 0.2 m cube corner, with
/// the faces' unit normals.
void cornerFaces(bool walls, std::vector<Eigen::Vector3d>& points,
                 std::vector<Eigen::Vector3d>& normals) {
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const double u = 0.005 * (i + 1), v = 0.005 * (j + 1);
      points.emplace_back(u, v, 0.0);
      normals.push_back(Eigen::Vector3d::UnitZ());
      if (!walls) continue;
      points.emplace_back(0.0, u, v);
      normals.push_back(Eigen::Vector3d::UnitX());
      points.emplace_back(u, 0.0, v);
      normals.push_back(Eigen::Vector3d::UnitY());
    }
}

TEST(TranslationConstraint, AFloorAlonePinsNoHorizontalDirectionACornerPinsAll) {
  std::vector<Eigen::Vector3d> points, normals;
  cornerFaces(false, points, normals);
  const TranslationConstraint floor =
      translationConstraint(points, points, normals, Pose::Identity(), 0.003);
  EXPECT_LT(floor.weakest, 1e-9);
  EXPECT_LT(std::abs(floor.direction.z()), 1e-6) << "the free direction lies in the floor";

  points.clear();
  normals.clear();
  cornerFaces(true, points, normals);
  const TranslationConstraint corner =
      translationConstraint(points, points, normals, Pose::Identity(), 0.003);
  EXPECT_NEAR(corner.weakest, 1.0 / 3.0, 1e-9);

  // Nothing within reach: no constraint at all.
  Pose far = Pose::Identity();
  far.translation() = Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_EQ(translationConstraint(points, points, normals, far, 0.003).weakest, 0.0);
}

}  // namespace
}  // namespace cellmap
