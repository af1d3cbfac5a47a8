// Real clutter: SICK's sensor housing (V2D63x) lying among other objects in one time-of-flight
// view (../shared/data/sick_pointcloud_matching, no ground truth), found by the global search
// with the shipped config/localize_sick_housing.yaml.
//
// What the scene shows, measured on the scan apart from cellmap: a flat plate about 114 x 56 mm
// whose top lies 44 mm above the table over its whole length, centred at (44.7, 14.6) mm, its
// long axis 28.8 deg from the world x axis. The housing is 113.2 x 63.1 x 46.3 mm; lying with its
// lens on the table it shows exactly that, its back. The mesh has no back, so without
// fill_openings the search has nothing to match there.
//
// config/README.md states what these runs make; each test reads its numbers from there (no drift).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/config.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/localization/model.hpp"
#include "stages/localization/scene_prep.hpp"
#include "stages/localization/stage/localization_stages.hpp"
#include "stages/profiles/point_file.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// The SICK scene's paragraph of config/README.md.
const test::Doc& configReadme() {
  static const test::Doc doc("config/README.md");
  return doc;
}

/// The number group `group` of `pattern` states in config/README.md; a failure if it states none.
double stated(const std::string& pattern, std::size_t group = 1) {
  const std::vector<std::string> n = configReadme().numbers(pattern);
  if (n.size() < group) {
    ADD_FAILURE() << configReadme().name() << " no longer states /" << pattern << "/";
    return std::numeric_limits<double>::quiet_NaN();
  }
  return test::leadingNumber(n[group - 1]);
}

/// The plate the scan shows (measured on the scan apart from cellmap, see above): its centre and
/// the direction of its long axis in the world's xy plane.
const Eigen::Vector2d kPlateCentre(0.0447, 0.0146);
constexpr double kPlateAxisDeg = 28.8;

/// How far the part's long side (the mesh's z) turns from the plate's axis, in degrees (0-90).
double axisOffPlateDeg(const Pose& T_world_part) {
  const Eigen::Matrix3d R = T_world_part.rotation();
  return std::abs(std::remainder(std::atan2(R(1, 2), R(0, 2)) / kDeg - kPlateAxisDeg, 180.0));
}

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
  const test::Doc& doc = configReadme();
  const LocalizeIcpConfig config = shippedConfig();
  ASSERT_TRUE(config.fill_openings);
  const TriangleModel mesh = loadModel(folder / "V2D63xModel.ply", 1e-3);
  const LocalizationScan scan = sickScan(folder);
  doc.expect("one time-of-flight view, ([0-9]+) k points",
             static_cast<double>(scan.points.size()) / 1e3);
  nlohmann::json stats;
  const PartPose pose = localizePart(scan, mesh, std::nullopt, config, &stats);
  const Localization& r = pose.result;
  std::cout << "fitness " << r.fitness << ", inlier RMSE " << r.inlier_rmse_m * 1e3
            << " mm, overlap " << r.overlap << ", " << r.iterations << " iterations, "
            << stats.dump() << "\n";
  EXPECT_FALSE(gateFailure(r, config)) << *gateFailure(r, config);
  EXPECT_TRUE(r.converged);
  doc.expect("fitness ([0-9.]+) at [0-9]+ mm, inlier RMSE", r.fitness);
  doc.expect("fitness [0-9.]+ at ([0-9]+) mm, inlier RMSE", config.icp.max_correspondence_m * 1e3);
  doc.expect("at [0-9]+ mm, inlier RMSE ([0-9.]+) mm, converged", r.inlier_rmse_m * 1e3);
  // The README's summary of this scene.
  const test::Doc readme("README.md");
  readme.expect("localize_sick_housing.yaml\\) finds it at fitness ([0-9.]+) and", r.fitness);
  readme.expect("finds it at fitness [0-9.]+ and ([0-9.]+) mm RMSE", r.inlier_rmse_m * 1e3);
  // The opening filled is about the missing 63 x 113 mm back.
  EXPECT_NEAR(stats["model_fill_area_m2"].get<double>(), 0.0631 * 0.1132, 0.0008);

  // Lens (the mesh's +x) down, the long side (its z) along the plate, the box's centre on it.
  const Eigen::Matrix3d R = r.T_world_part.rotation();
  EXPECT_LT(R.col(0).z(), -0.98) << "lens direction " << R.col(0).transpose();
  // The turn about the vertical is the loosest: the plate shows 56 mm of the back's 63 mm width
  // (its edges fall between the camera's pixels), so the back can turn a few degrees within it.
  doc.expect("its long side ([0-9]+) deg from the plate's axis", axisOffPlateDeg(r.T_world_part));
  doc.expect("the plate shows [0-9]+ mm of the back's ([0-9]+) mm width",
             partBox(mesh).sizes().y() * 1e3);
  const Eigen::Vector3d centre = r.T_world_part * partBox(mesh).center();
  const double centre_off_mm = (centre.head<2>() - kPlateCentre).norm() * 1e3;
  std::cout << "box centre " << centre.transpose() * 1e3 << " mm, " << centre_off_mm
            << " mm from the plate's; long side " << axisOffPlateDeg(r.T_world_part)
            << " deg from its axis\n";
  EXPECT_LT(centre_off_mm, stated("its centre within ([0-9]+) mm of the plate's"));

  // From above, the flat back does not tell the housing's two ends apart: the search's two best
  // poses are the part turned end for end, and the fine stage fits both about equally. The result
  // says so.
  ASSERT_TRUE(pose.global);
  EXPECT_EQ(doc.numbers("so the result is `ambiguous: ([a-z]+)`"),
            std::vector<std::string>{pose.global->ambiguous ? "true" : "false"});
  EXPECT_TRUE(pose.global->ambiguous);
  ASSERT_GE(pose.global->hypotheses.size(), 2U);
  const Hypothesis& a = pose.global->hypotheses[0];
  const Hypothesis& b = pose.global->hypotheses[1];
  ASSERT_TRUE(a.fine_inliers && b.fine_inliers);
  EXPECT_LT(a.T_world_part.rotation().col(2).dot(b.T_world_part.rotation().col(2)), -0.9);
  const auto na = static_cast<double>(*a.fine_inliers), nb = static_cast<double>(*b.fine_inliers);
  std::cout << "the two ends: " << na << " and " << nb << " scan points explained\n";
  EXPECT_NEAR(na, nb, 0.1 * std::max(na, nb));
  const std::string explained = "\\(([0-9]+) and ([0-9]+) scan points explained\\)";
  doc.expect(explained, std::min(na, nb), 1);
  doc.expect(explained, std::max(na, nb), 2);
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
  const test::Doc& doc = configReadme();
  const TriangleModel mesh = loadModel(folder / "V2D63xModel.ply", 1e-3);
  const LocalizationScan scan = sickScan(folder);
  // With a tight crop the housing's flat back holds more points than the table left in it; the
  // support plane is the lowest of the crop's large planes, so the back is kept. The margins are
  // those config/README.md names, and each one's fitness is the one it states.
  const std::string margins = "crop margins of ([0-9]+), ([0-9]+) and ([0-9]+) mm all pass";
  const std::string fitness = "\\(fitness ([0-9.]+) / ([0-9.]+) / ([0-9.]+), RMSE";
  const std::string rmse = "/ [0-9.]+, RMSE ([0-9.]+)–([0-9.]+) mm\\)";
  double rmse_min_mm = 1e9, rmse_max_mm = 0.0;
  std::vector<Pose> found;
  for (std::size_t m = 1; m <= 3; ++m) {
    const double margin = stated(margins, m) * 1e-3;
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
              << rotationAngle(r.T_world_part, pose.T_world_part_initial) / kDeg << " deg, "
              << stats["support_plane_points_removed"] << " table points removed; box centre "
              << (r.T_world_part * partBox(mesh).center()).transpose() * 1e3 << " mm, long axis "
              << axisOffPlateDeg(r.T_world_part) << " deg off the plate's, lens "
              << std::acos(-r.T_world_part.rotation()(2, 0)) / kDeg << " deg from straight down\n";
    EXPECT_FALSE(gateFailure(r, config)) << margin << ": " << *gateFailure(r, config);
    doc.expect(fitness, r.fitness, m);
    rmse_min_mm = std::min(rmse_min_mm, r.inlier_rmse_m * 1e3);
    rmse_max_mm = std::max(rmse_max_mm, r.inlier_rmse_m * 1e3);
    EXPECT_LT(r.T_world_part.rotation().col(0).z(), -0.98) << margin;
    const Eigen::Vector3d centre = r.T_world_part * partBox(mesh).center();
    EXPECT_LT((centre.head<2>() - kPlateCentre).norm() * 1e3,
              stated("its centre within ([0-9]+) mm of the plate's"))
        << margin;
    EXPECT_LT(axisOffPlateDeg(r.T_world_part), 10.0) << margin;
    found.push_back(r.T_world_part);
  }
  doc.expect(rmse, rmse_min_mm, 1);
  doc.expect(rmse, rmse_max_mm, 2);

  // The poses agree in height and tilt; along the table only the outline of the flat back fixes
  // them. The largest differences between any two of them:
  double height_mm = 0.0, tilt_deg = 0.0, along_mm = 0.0, turn_deg = 0.0;
  const Eigen::Vector3d c = partBox(mesh).center();
  for (const Pose& p : found)
    for (const Pose& q : found) {
      const Eigen::Vector3d d = p * c - q * c;
      height_mm = std::max(height_mm, std::abs(d.z()) * 1e3);
      along_mm = std::max(along_mm, d.head<2>().norm() * 1e3);
      const Eigen::Vector3d lens_p = p.rotation().col(0), lens_q = q.rotation().col(0);
      tilt_deg = std::max(tilt_deg, std::acos(std::clamp(lens_p.dot(lens_q), -1.0, 1.0)) / kDeg);
      turn_deg = std::max(turn_deg, std::abs(axisOffPlateDeg(p) - axisOffPlateDeg(q)));
    }
  std::cout << "the margins' poses differ by up to " << height_mm << " mm in height, " << tilt_deg
            << " deg in tilt, " << along_mm << " mm along the table and " << turn_deg
            << " deg about the vertical\n";
  const std::string agree = "Their heights agree to ([0-9.]+) mm and their tilts to ([0-9.]+) deg";
  doc.expect(agree, height_mm, 1);
  doc.expect(agree, tilt_deg, 2);
  const std::string apart =
      "Along the table the poses lie up to ([0-9]+) mm and ([0-9]+) deg apart";
  doc.expect(apart, along_mm, 1);
  doc.expect(apart, turn_deg, 2);
}

TEST(LocalizeSick, WithoutFillingTheOpeningTheHousingIsNotFound) {
  CELLMAP_REQUIRE_SHARED_DATA(folder, "sick_pointcloud_matching");
  LocalizeIcpConfig config = shippedConfig();
  config.fill_openings = false;
  const PartPose pose = localizePart(sickScan(folder), loadModel(folder / "V2D63xModel.ply", 1e-3),
                                     std::nullopt, config);
  const Eigen::Vector3d lens = pose.result.T_world_part.rotation().col(0);
  std::cout << "fitness " << pose.result.fitness << ", inlier RMSE "
            << pose.result.inlier_rmse_m * 1e3 << " mm, lens direction " << lens.transpose()
            << "\n";
  EXPECT_TRUE(gateFailure(pose.result, config));
  configReadme().expect("Without `fill_openings` the gate fails \\(fitness ([0-9.]+), a lens-up",
                        pose.result.fitness);
  EXPECT_GT(lens.z(), 0.5) << "config/README.md: 'a lens-up pose'";
}

// The keys' numbers config/README.md states: the model's sample limit, the convergence defaults
// (for the dense line-laser scans) and what this sparse scene's config sets.
TEST(LocalizeSick, KeysAreTheDefaultsLimitsAndConfigTheDocStates) {
  const test::Doc& doc = configReadme();
  doc.expect("more than ([0-9]+) million samples", static_cast<double>(kMaxModelSamples) / 1e6);
  const LocalizeIcpConfig defaults;
  const std::string stated_defaults = "\\(defaults ([0-9.]+) mm and ([0-9.e-]+) rad,";
  doc.expect(stated_defaults, defaults.icp.convergence_translation_m * 1e3, 1);
  const std::vector<std::string> rad = doc.numbers(stated_defaults);
  ASSERT_EQ(rad.size(), 2u);
  EXPECT_DOUBLE_EQ(std::stod(rad[1]), defaults.icp.convergence_rotation_rad);
  const LocalizeIcpConfig sick = shippedConfig();
  const std::string sparse = "needs about ([0-9.]+) mm and ([0-9.]+) deg\\)";
  doc.expect(sparse, sick.icp.convergence_translation_m * 1e3, 1);
  doc.expect(sparse, sick.icp.convergence_rotation_rad / kDeg, 2);
}

}  // namespace
}  // namespace cellmap
