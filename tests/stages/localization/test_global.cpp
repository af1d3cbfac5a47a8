#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <random>
#include <string>

#include "pipeline/core/error.hpp"
#include "stages/localization/global.hpp"
#include "stages/localization/icp.hpp"
#include "stages/localization/model.hpp"
#include "stages/localization/scene_prep.hpp"
#include "tests/stages/localization/localization_test_meshes.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// A plain box (60 x 40 x 25 mm) from the origin, outward winding: symmetric under half turns.
std::vector<Eigen::Matrix3d> boxTriangles() {
  const Eigen::Vector3d size(0.06, 0.04, 0.025);
  std::vector<Eigen::Matrix3d> triangles;
  const auto corner = [&](int x, int y, int z) {
    return Eigen::Vector3d(x * size.x(), y * size.y(), z * size.z());
  };
  const auto quad = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
    Eigen::Matrix3d m;
    m << a, b, c;
    triangles.push_back(m);
    m << a, c, d;
    triangles.push_back(m);
  };
  quad(corner(0, 0, 0), corner(0, 1, 0), corner(1, 1, 0), corner(1, 0, 0));  // -z
  quad(corner(0, 0, 1), corner(1, 0, 1), corner(1, 1, 1), corner(0, 1, 1));  // +z
  quad(corner(0, 0, 0), corner(1, 0, 0), corner(1, 0, 1), corner(0, 0, 1));  // -y
  quad(corner(0, 1, 0), corner(0, 1, 1), corner(1, 1, 1), corner(1, 1, 0));  // +y
  quad(corner(0, 0, 0), corner(0, 0, 1), corner(0, 1, 1), corner(0, 1, 0));  // -x
  quad(corner(1, 0, 0), corner(1, 1, 0), corner(1, 1, 1), corner(1, 0, 1));  // +x
  return triangles;
}

/// A scan of the part resting on a table: the part seen from one oblique direction, the table
/// (0.4 m square), and clutter (a sphere and loose points) at least 0.15 m away from the part.
struct Scan {
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d sensor;
};

/// How the scan is made: the part's point spacing and noise (m), and another part on the table.
struct ScanOptions {
  double spacing = 0.0015;
  double noise = 0.0001;
  const TriangleModel* distractor = nullptr;
};

Scan scanOf(const TriangleModel& mesh, const Pose& T_world_part, unsigned seed,
            const ScanOptions& how = {}) {
  Scan scan;
  const Eigen::Vector3d ray = Eigen::Vector3d(0.3, 0.4, -1.0).normalized();
  scan.sensor = T_world_part.translation() - 0.8 * ray;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, how.noise);
  const SamplingOptions seen{how.spacing, seed,
                             std::vector<Eigen::Vector3d>{T_world_part.linear().transpose() * ray}};
  for (const Eigen::Vector3d& p : sampleSurface(mesh, seen).points)
    scan.points.push_back(T_world_part * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  std::uniform_real_distribution<double> across(-0.2, 0.2), up(0.005, 0.1), unit(-1.0, 1.0);
  for (int i = 0; i < 6000; ++i) scan.points.emplace_back(across(rng), across(rng), noise(rng));
  const Eigen::Vector2d part_xy = T_world_part.translation().head<2>();
  const Eigen::Vector3d sphere(part_xy.x() > 0 ? -0.12 : 0.12, part_xy.y() > 0 ? -0.12 : 0.12,
                               0.03);
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector3d d(unit(rng), unit(rng), unit(rng));
    if (d.norm() > 0.1) scan.points.push_back(sphere + 0.03 * d.normalized());
  }
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(across(rng), across(rng), up(rng));
    if ((p.head<2>() - part_xy).norm() > 0.15) scan.points.push_back(p);
  }
  if (how.distractor) {  // on the table, opposite the sphere
    Pose T_other = Pose::Identity();
    T_other.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).matrix();
    T_other.translation() = Eigen::Vector3d(-sphere.x(), sphere.y(), 0.0);
    const SamplingOptions other{how.spacing, seed + 1,
                                std::vector<Eigen::Vector3d>{T_other.linear().transpose() * ray}};
    for (const Eigen::Vector3d& p : sampleSurface(*how.distractor, other).points)
      scan.points.push_back(T_other * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  return scan;
}

TriangleModel meshOf(const test::TempDir& dir, const std::vector<Eigen::Matrix3d>& triangles) {
  const auto path = dir / "part.stl";
  test::writeAsciiStl(path, triangles);
  return loadModel(path);
}

/// Plane removal and downsampling, no crop: global localization has no prior.
std::vector<Eigen::Vector3d> prepared(const Scan& scan) {
  ScenePrepOptions options;
  options.up_axis = Eigen::Vector3d::UnitZ();
  options.voxel_m = 0.0015;
  return prepareScene(scan.points, options).points;
}

/// Ten placements of the part on the table: any turn about z, within 0.1 m of the centre.
std::vector<Pose> tenPlacements() {
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI), across(-0.1, 0.1);
  std::vector<Pose> out;
  for (int placement = 0; placement < 10; ++placement) {
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(yaw(rng), Eigen::Vector3d::UnitZ()).matrix();
    T.translation() = Eigen::Vector3d(across(rng), across(rng), 0.0);
    out.push_back(T);
  }
  return out;
}

TEST(Global, FindsThePartWithoutPriorOnNineOfTenPlacements) {
  const test::TempDir dir;
  const TriangleModel mesh = meshOf(dir, test::lShapeTriangles());
  const SampledModel model = sampleSurface(mesh, {0.001, test::kSeed, std::nullopt});
  const std::vector<Pose> placements = tenPlacements();
  int hits = 0;
  for (int placement = 0; placement < 10; ++placement) {
    const Pose& T_truth = placements[static_cast<std::size_t>(placement)];
    const Scan scan = scanOf(mesh, T_truth, test::kSeed + static_cast<unsigned>(placement));
    const auto start = std::chrono::steady_clock::now();
    const std::vector<Eigen::Vector3d> scene = prepared(scan);
    GlobalOptions options;
    options.seed = test::kSeed;
    options.scene_viewpoint = scan.sensor;
    const GlobalResult coarse = alignGlobal(scene, model, options);
    const Localization fine = align(scene, model, coarse.T_world_part, IcpOptions{});
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const bool hit = coarse.found && test::poseNear(fine.T_world_part, T_truth, 0.0005, 0.1 * kDeg);
    hits += hit ? 1 : 0;
    // The L-shape is not symmetric: a right answer is never flagged (a wrong one may well be).
    if (hit) {
      EXPECT_FALSE(coarse.ambiguous) << "placement " << placement;
    }
    std::cout << "placement " << placement << ": " << scene.size() << " points, coarse "
              << translationDistance(coarse.T_world_part, T_truth) * 1e3 << " mm "
              << rotationAngle(coarse.T_world_part, T_truth) / kDeg << " deg (fitness "
              << coarse.fitness << ", " << coarse.hypotheses.size() << " hypotheses, "
              << coarse.seconds << " s" << (coarse.ambiguous ? ", ambiguous" : "") << "), fine "
              << translationDistance(fine.T_world_part, T_truth) * 1e3 << " mm "
              << rotationAngle(fine.T_world_part, T_truth) / kDeg << " deg, total " << seconds
              << " s" << (hit ? "" : "  MISS") << '\n';
  }
  std::cout << hits << " of 10 placements within 0.5 mm and 0.1 deg\n";
  EXPECT_GE(hits, 9);
}

// A sparse, noisy scan (5 mm apart, 1 mm noise: a time-of-flight camera's view) with another
// part beside it: too few points on each edge for FPFH, but the L-shape stands apart once the
// table is gone, and the segments method puts the model's axes on it. With 1 mm noise on a few
// hundred points ICP itself scatters by up to a degree, hence the wider bound.
TEST(Global, SegmentsFindThePartInASparseScanOnNineOfTenPlacements) {
  const test::TempDir dir;
  const TriangleModel mesh = meshOf(dir, test::lShapeTriangles());
  const TriangleModel other = loadModel([&] {
    const auto path = dir / "other.stl";
    test::writeAsciiStl(path, boxTriangles());
    return path;
  }());
  const SampledModel model = sampleSurface(mesh, {0.001, test::kSeed, std::nullopt});
  const std::vector<Pose> placements = tenPlacements();
  int hits = 0;
  for (int placement = 0; placement < 10; ++placement) {
    const Pose& T_truth = placements[static_cast<std::size_t>(placement)];
    const Scan scan = scanOf(mesh, T_truth, test::kSeed + static_cast<unsigned>(placement),
                             ScanOptions{0.005, 0.001, &other});
    ScenePrepOptions prep;
    prep.up_axis = Eigen::Vector3d::UnitZ();
    prep.plane_distance_m = 0.004;
    const PreparedScene scene = prepareScene(scan.points, prep);
    GlobalOptions options;
    options.method = GlobalMethod::Segments;
    options.voxel_m = 0.004;
    options.normal_radius_m = 0.012;
    options.inlier_distance_m = 0.004;
    options.segment_tolerance_m = 0.012;
    options.scene_viewpoint = scan.sensor;
    options.support_plane = scene.plane;
    const GlobalResult coarse = alignGlobal(scene.points, model, options);
    IcpOptions fine_options;
    fine_options.max_correspondence_m = 0.004;
    const Localization fine = coarse.found
                                  ? align(scene.points, model, coarse.T_world_part, fine_options)
                                  : Localization{};
    const bool hit = coarse.found && test::poseNear(fine.T_world_part, T_truth, 0.001, 1.5 * kDeg);
    hits += hit ? 1 : 0;
    std::cout << "placement " << placement << ": " << scene.points.size() << " points, "
              << coarse.segments << " segments, coarse "
              << translationDistance(coarse.T_world_part, T_truth) * 1e3 << " mm "
              << rotationAngle(coarse.T_world_part, T_truth) / kDeg << " deg (fitness "
              << coarse.fitness << ", coverage " << coarse.coverage << ", " << coarse.seconds
              << " s), fine " << translationDistance(fine.T_world_part, T_truth) * 1e3 << " mm "
              << rotationAngle(fine.T_world_part, T_truth) / kDeg << " deg" << (hit ? "" : "  MISS")
              << '\n';
  }
  std::cout << hits << " of 10 placements within 1 mm and 1.5 deg\n";
  EXPECT_GE(hits, 9);
}

TEST(Global, SymmetricBoxIsAmbiguousAndTheNominalPicks) {
  const test::TempDir dir;
  const TriangleModel mesh = meshOf(dir, boxTriangles());
  const SampledModel model = sampleSurface(mesh, {0.001, test::kSeed, std::nullopt});
  Pose T_truth = Pose::Identity();
  T_truth.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).matrix();
  T_truth.translation() = Eigen::Vector3d(0.03, -0.05, 0.0);
  const Scan scan = scanOf(mesh, T_truth, test::kSeed);
  const std::vector<Eigen::Vector3d> scene = prepared(scan);

  // The nominal pose is off by a few millimetres and degrees, as a cell layout would be.
  Pose nominal = T_truth;
  nominal.translation() += Eigen::Vector3d(0.004, -0.003, 0.0);
  nominal.linear() = Eigen::AngleAxisd(0.4 + 5.0 * kDeg, Eigen::Vector3d::UnitZ()).matrix();
  GlobalOptions options;
  options.seed = test::kSeed;
  options.scene_viewpoint = scan.sensor;
  options.runs = 16;  // more runs, so that the symmetric poses are all found
  const GlobalResult coarse = alignGlobal(scene, model, options, nominal);
  for (const Hypothesis& h : coarse.hypotheses)
    std::cout << "hypothesis: fitness " << h.fitness << ", "
              << translationDistance(h.T_world_part, T_truth) * 1e3 << " mm "
              << rotationAngle(h.T_world_part, T_truth) / kDeg << " deg from the truth\n";
  ASSERT_TRUE(coarse.found);
  EXPECT_TRUE(coarse.ambiguous);
  EXPECT_TRUE(test::poseNear(coarse.T_world_part, T_truth, 0.01, 10.0 * kDeg));
  const Localization fine = align(scene, model, coarse.T_world_part, IcpOptions{});
  EXPECT_TRUE(test::poseNear(fine.T_world_part, T_truth, 0.0005, 0.1 * kDeg));

  // A nominal pose near the box turned by half a turn about its vertical axis picks that pose.
  Pose half_turn = Pose::Identity();
  half_turn.translation() = Eigen::Vector3d(0.03, 0.02, 0.0);
  half_turn.rotate(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
  half_turn.translate(Eigen::Vector3d(-0.03, -0.02, 0.0));
  const Pose T_turned = T_truth * half_turn;
  const GlobalResult turned = alignGlobal(scene, model, options, nominal * half_turn);
  EXPECT_TRUE(turned.ambiguous);
  EXPECT_TRUE(test::poseNear(turned.T_world_part, T_turned, 0.01, 10.0 * kDeg));
}

TEST(Global, ChooseNearBestTakesTheBestOrAmongTheNearBestTheNominal) {
  GlobalOptions options;  // ambiguity_tolerance 0.1, distinct at 10 mm / 10 deg
  const auto at = [](double x) {
    Pose T = Pose::Identity();
    T.translation() = Eigen::Vector3d(x, 0, 0);
    return T;
  };
  const std::vector<Pose> poses{at(0.0), at(0.1), at(0.2)};
  bool ambiguous = true;
  // One clear best, wherever it stands.
  EXPECT_EQ(chooseNearBest({0.5, 1.0, 0.2}, poses, options, std::nullopt, ambiguous), 1U);
  EXPECT_FALSE(ambiguous);
  EXPECT_EQ(chooseNearBest({0.5, 1.0, 0.2}, poses, options, at(0.0), ambiguous), 1U);
  EXPECT_FALSE(ambiguous);
  // 0.95 is within 10 % of 1.0: ambiguous; the nominal picks, without one the best is taken.
  EXPECT_EQ(chooseNearBest({0.95, 1.0, 0.2}, poses, options, std::nullopt, ambiguous), 1U);
  EXPECT_TRUE(ambiguous);
  EXPECT_EQ(chooseNearBest({0.95, 1.0, 0.2}, poses, options, at(0.01), ambiguous), 0U);
  EXPECT_TRUE(ambiguous);
  // Not near-best, so never picked, however near the nominal.
  EXPECT_EQ(chooseNearBest({0.95, 1.0, 0.2}, poses, options, at(0.2), ambiguous), 1U);
  EXPECT_THROW((void)chooseNearBest({}, {}, options, std::nullopt, ambiguous), Error);
  EXPECT_THROW((void)chooseNearBest({1.0}, poses, options, std::nullopt, ambiguous), Error);
}

TEST(GlobalAlignment, AnAmbiguousResultSaysWhichPoseWasWrittenAndWhereTheOthersLie) {
  GlobalResult g;
  const auto hypothesis = [](double x, double yaw_deg, double fitness) {
    Hypothesis h;
    h.T_world_part = Pose::Identity();
    h.T_world_part.translation() = Eigen::Vector3d(x, 0, 0);
    h.T_world_part.linear() =
        Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    h.fitness = fitness;
    return h;
  };
  g.hypotheses = {hypothesis(0.0, 0.0, 0.91), hypothesis(0.1, 180.0, 0.90),
                  hypothesis(0.0, 90.0, 0.40)};
  EXPECT_EQ(describeAmbiguity(g, g.hypotheses[1].T_world_part, true), "");  // not ambiguous
  g.ambiguous = true;
  // The written pose is the refined second hypothesis: the others are named relative to it.
  Pose written = g.hypotheses[1].T_world_part;
  written.translation().x() += 0.0005;
  EXPECT_EQ(describeAmbiguity(g, written, true),
            "AMBIGUOUS: wrote the near-best pose nearest the nominal pose (--nominal); the other "
            "poses found lie 100.5 mm and 180.0 deg from it (fitness 0.910), 100.5 mm and 90.0 deg "
            "from it (fitness 0.400)");
  EXPECT_EQ(describeAmbiguity(g, g.hypotheses[0].T_world_part, false).substr(0, 96),
            "AMBIGUOUS: wrote the best-scoring pose (give --nominal to choose by the cell layout); "
            "the other ");
}

TEST(Global, InvalidInputsAndOptions) {
  const test::TempDir dir;
  const SampledModel model =
      sampleSurface(meshOf(dir, boxTriangles()), {0.002, test::kSeed, std::nullopt});
  GlobalOptions options;
  options.voxel_m = 0.0;
  try {
    (void)alignGlobal(model.points, model, options);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().key, "global.voxel") << e.what();
  }
  options = GlobalOptions{};
  options.segment_tolerance_m = -0.01;
  try {
    (void)alignGlobal(model.points, model, options);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().key, "global.segment_tolerance") << e.what();
  }
  options = GlobalOptions{};
  options.support_plane = Eigen::Vector4d(0.0, 0.0, 2.0, 0.0);  // not a unit normal
  EXPECT_THROW((void)alignGlobal(model.points, model, options), InputError);
  EXPECT_THROW((void)alignGlobal({}, model, GlobalOptions{}), InputError);
  EXPECT_THROW((void)alignGlobal(model.points, SampledModel{}, GlobalOptions{}), InputError);
}

}  // namespace
}  // namespace cellmap
