// Real clutter: SICK's sensor housing (V2D63x) lying among other objects in one time-of-flight
// view (../shared/data/sick_pointcloud_matching, no ground truth), found by the global search
// with the shipped config/localize_sick_housing.yaml.
//
// What the scene shows, measured on the scan apart from cellmap: a flat plate about 114 x 56 mm
// whose top lies 44 mm above the table over its whole length, centred at (44.7, 14.6) mm, its
// long axis 28.8 deg from the world x axis. The housing is 113.2 x 63.1 x 46.3 mm; lying with its
// lens on the table it shows exactly that, its back. The mesh has no back, so without
// fill_openings the search has nothing to match there.
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/config.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/localization/scene_prep.hpp"
#include "stages/localization/stage/localization_stages.hpp"
#include "stages/profiles/point_file.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

LocalizeIcpConfig shippedConfig() {
  const auto file = test::sourceDir() / "config" / "localize_sick_housing.yaml";
  const ConfigSource source(file.string());
  ConfigReader reader(YamlNode::loadFile(file.string()), source, "", "", file.parent_path());
  return readConfig<LocalizeIcpConfig>(reader);
}

// As `cellmap localize --units mm --viewpoint 0 0 944` makes it.
LocalizationScan sickScan(const std::filesystem::path& folder) {
  PointFile file = readPointFile(folder / "data.ply", 1e-3);
  LocalizationScan scan;
  scan.points = std::move(file.points);
  scan.viewpoint = Eigen::Vector3d(0, 0, 0.944);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : scan.points) centre += p;
  centre /= static_cast<double>(scan.points.size());
  scan.view_directions.push_back((centre - scan.viewpoint).normalized());
  return scan;
}

TEST(LocalizeSick, FindsTheHousingLyingLensDownOnThePlate) {
  CELLMAP_REQUIRE_SHARED_DATA(folder, "sick_pointcloud_matching");
  const LocalizeIcpConfig config = shippedConfig();
  ASSERT_TRUE(config.fill_openings);
  const TriangleModel mesh = loadModel(folder / "V2D63xModel.ply", 1e-3);
  nlohmann::json stats;
  const PartPose pose = localizePart(sickScan(folder), mesh, std::nullopt, config, &stats);
  const Localization& r = pose.result;
  std::cout << "fitness " << r.fitness << ", inlier RMSE " << r.inlier_rmse_m * 1e3
            << " mm, overlap " << r.overlap << ", " << r.iterations << " iterations, "
            << stats.dump() << "\n";
  EXPECT_FALSE(gateFailure(r, config)) << *gateFailure(r, config);
  EXPECT_TRUE(r.converged);
  EXPECT_GE(r.fitness, 0.75);
  EXPECT_LE(r.inlier_rmse_m, 0.0025);
  // The opening filled is about the missing 63 x 113 mm back.
  EXPECT_NEAR(stats["model_fill_area_m2"].get<double>(), 0.0631 * 0.1132, 0.0008);

  // Lens (the mesh's +x) down, the long side (its z) along the plate, the box's centre on it.
  const Eigen::Matrix3d R = r.T_world_part.rotation();
  EXPECT_LT(R.col(0).z(), -0.98) << "lens direction " << R.col(0).transpose();
  const double axis_deg = std::atan2(R.col(2).y(), R.col(2).x()) * 180.0 / M_PI;
  // The turn about the vertical is the loosest: the plate shows 56 mm of the back's 63 mm width
  // (its edges fall between the camera's pixels), so the back can turn a few degrees within it.
  EXPECT_LT(std::abs(std::remainder(axis_deg - 28.8, 180.0)), 10.0) << axis_deg;
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : mesh.vertices) box.extend(v);
  const Eigen::Vector3d centre = r.T_world_part * box.center();
  EXPECT_LT((centre.head<2>() - Eigen::Vector2d(0.0447, 0.0146)).norm(), 0.008)
      << centre.transpose();

  // From above, the flat back does not tell the housing's two ends apart: the search's two best
  // poses are the part turned end for end, and the fine stage fits both about equally. The result
  // says so.
  ASSERT_TRUE(pose.global);
  EXPECT_TRUE(pose.global->ambiguous);
  ASSERT_GE(pose.global->hypotheses.size(), 2U);
  const Hypothesis& a = pose.global->hypotheses[0];
  const Hypothesis& b = pose.global->hypotheses[1];
  ASSERT_TRUE(a.fine_inliers && b.fine_inliers);
  EXPECT_LT(a.T_world_part.rotation().col(2).dot(b.T_world_part.rotation().col(2)), -0.9);
  const auto na = static_cast<double>(*a.fine_inliers), nb = static_cast<double>(*b.fine_inliers);
  EXPECT_NEAR(na, nb, 0.1 * std::max(na, nb));
  std::cout << "the two ends: " << na << " and " << nb << " scan points explained\n";
}

// The placement the scan shows, as a cell layout would give it: lens down, the long side along
// the plate, the box's centre over the plate's with the top 44 mm above the table.
Pose plateStart(const TriangleModel& mesh) {
  const double a = 28.8 * M_PI / 180.0;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(std::cos(a), std::sin(a), 0);
  R.col(1) = R.col(2).cross(R.col(0));
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(0.0447, 0.0146, 0.3979) - R * partBox(mesh).center();
  return T;
}

TEST(LocalizeSick, FromTheLayoutsStartWithAnyCropMargin) {
  CELLMAP_REQUIRE_SHARED_DATA(folder, "sick_pointcloud_matching");
  const TriangleModel mesh = loadModel(folder / "V2D63xModel.ply", 1e-3);
  const LocalizationScan scan = sickScan(folder);
  // With a tight crop the housing's flat back holds more points than the table left in it; the
  // support plane is the lowest of the crop's large planes, so the back is kept.
  for (const double margin : {0.005, 0.015, 0.03}) {
    LocalizeIcpConfig config = shippedConfig();
    config.initial = "nominal";
    config.crop_margin_m = margin;
    config.icp.max_iterations = 100;
    nlohmann::json stats;
    const PartPose pose = localizePart(scan, mesh, plateStart(mesh), config, &stats);
    const Localization& r = pose.result;
    std::cout << "crop margin " << margin * 1e3 << " mm: fitness " << r.fitness << ", RMSE "
              << r.inlier_rmse_m * 1e3 << " mm, " << r.iterations << " iterations, moved "
              << translationDistance(r.T_world_part, pose.T_world_part_initial) * 1e3 << " mm / "
              << rotationAngle(r.T_world_part, pose.T_world_part_initial) * 180.0 / M_PI << " deg, "
              << stats["support_plane_points_removed"] << " table points removed; box centre "
              << (r.T_world_part * partBox(mesh).center()).transpose() * 1e3 << " mm, long axis "
              << std::atan2(r.T_world_part.rotation()(1, 2), r.T_world_part.rotation()(0, 2)) *
                     180.0 / M_PI
              << " deg\n";
    EXPECT_FALSE(gateFailure(r, config)) << margin << ": " << *gateFailure(r, config);
    EXPECT_LT(r.T_world_part.rotation().col(0).z(), -0.98) << margin;
    const Eigen::Vector3d centre = r.T_world_part * partBox(mesh).center();
    EXPECT_LT((centre.head<2>() - Eigen::Vector2d(0.0447, 0.0146)).norm(), 0.008) << margin;
    const Eigen::Matrix3d R = r.T_world_part.rotation();
    EXPECT_LT(std::abs(std::remainder(std::atan2(R(1, 2), R(0, 2)) * 180.0 / M_PI - 28.8, 180.0)),
              10.0)
        << margin;
  }
}

TEST(LocalizeSick, WithoutFillingTheOpeningTheHousingIsNotFound) {
  CELLMAP_REQUIRE_SHARED_DATA(folder, "sick_pointcloud_matching");
  LocalizeIcpConfig config = shippedConfig();
  config.fill_openings = false;
  const PartPose pose = localizePart(sickScan(folder), loadModel(folder / "V2D63xModel.ply", 1e-3),
                                     std::nullopt, config);
  std::cout << "fitness " << pose.result.fitness << ", inlier RMSE "
            << pose.result.inlier_rmse_m * 1e3 << " mm\n";
  EXPECT_TRUE(gateFailure(pose.result, config));
}

}  // namespace
}  // namespace cellmap
