// Laser-line images: the stripe's sub-pixel centre on a synthetic stripe; on the real etna frames
// the stripe and the checkerboard found in every frame, and the stripe on the board's plane a
// straight line (the laser plane meeting the board).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stages/import/laser_line.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::import {
namespace {

/// A Gaussian stripe of sigma 1.5 px whose centre in row r is at 40.3 + 0.1 r.
cv::Mat syntheticStripe() {
  cv::Mat image(20, 100, CV_8UC1, cv::Scalar(10));
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c) {
      const double d = c - (40.3 + 0.1 * r);
      image.at<std::uint8_t>(r, c) =
          static_cast<std::uint8_t>(std::lround(10 + 240 * std::exp(-d * d / (2 * 1.5 * 1.5))));
    }
  return image;
}

TEST(LaserStripe, CentreOfGravityAndParabolaFindTheSubPixelCentre) {
  const cv::Mat image = syntheticStripe();
  for (const bool parabola : {false, true}) {
    StripeOptions options;
    options.threshold = 60;
    options.parabola = parabola;
    const auto points = detectStripe(image, options);
    ASSERT_EQ(points.size(), 20u);
    for (const auto& p : points) EXPECT_NEAR(p.x(), 40.3 + 0.1 * p.y(), 0.05) << parabola;
  }
  // The same stripe across the columns.
  StripeOptions columns;
  columns.threshold = 60;
  columns.along_rows = false;
  const auto points = detectStripe(image.t(), columns);
  ASSERT_EQ(points.size(), 20u);
  for (const auto& p : points) EXPECT_NEAR(p.y(), 40.3 + 0.1 * p.x(), 0.05);
  // Nothing above the threshold: no stripe.
  columns.threshold = 251;
  EXPECT_TRUE(detectStripe(image, columns).empty());
}

TEST(LaserStripe, RaysMeetAPlaneWhereTheyShould) {
  Camera camera;
  camera.K << 1000, 0, 320, 0, 1000, 240, 0, 0, 1;
  camera.distortion = {0, 0, 0, 0, 0};
  const Eigen::Vector3d p(0.02, -0.01, 0.5);
  const Eigen::Vector3d pixel = camera.K * (p / p.z());
  const auto rays = cameraRays(camera, {pixel.head<2>()});
  Plane plane;
  plane.n = Eigen::Vector3d(0, 0.6, 0.8);
  plane.d = plane.n.dot(p);
  const auto hit = intersect(rays, plane);
  ASSERT_EQ(hit.size(), 1u);
  EXPECT_LT((hit[0] - p).norm(), 1e-9);
  const Plane fitted = fitPlane({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}});
  EXPECT_NEAR(std::abs(fitted.n.z()), 1.0, 1e-12);
  EXPECT_NEAR(fitted.distance({0.5, 0.5, 3}) * fitted.n.z(), 2.0, 1e-12);
}

/// A straight line through points: the fraction within 2 mm of the least-squares line, and their
/// RMS distance from the line refitted to them (m). The stripe leaves the plate at the image
/// border (another surface): those points are the rest.
struct LineFit {
  double inliers = 0, rms = 0;
};

LineFit fitLine(std::vector<Eigen::Vector3d> points) {
  const std::size_t n = points.size();
  LineFit fit;
  for (int round = 0; round < 2; ++round) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : points) mean += p;
    mean /= static_cast<double>(points.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
    const Eigen::Vector3d u =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(2);
    std::vector<Eigen::Vector3d> kept;
    double sq = 0;
    for (const auto& p : points) {
      const Eigen::Vector3d d = (p - mean) - (p - mean).dot(u) * u;
      if (d.norm() > 2e-3) continue;
      kept.push_back(p);
      sq += d.squaredNorm();
    }
    fit = {static_cast<double>(kept.size()) / static_cast<double>(n),
           std::sqrt(sq / static_cast<double>(kept.size()))};
    points = kept;
  }
  return fit;
}

TEST(LaserStripeReal, EtnaStripeInEveryFrameStraightOnTheCheckerboardPlane) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "etna_lasercam_calib");
  const Camera camera = readCameraYaml(data / "config" / "camera.yaml");
  StripeOptions options;  // profile3d.yaml: centre of gravity, threshold 180
  std::vector<Eigen::Vector3d> all;
  std::vector<std::pair<std::vector<Eigen::Vector3d>, Plane>> frames;
  for (int i = 1; i <= 8; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame%04d.png", i);
    SCOPED_TRACE(name);
    const cv::Mat grey = cv::imread((data / "calib1" / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
    const auto stripe = detectStripe(grey, options);
    EXPECT_GT(stripe.size(), 300u) << "the stripe is not found in most rows";
    const auto board = checkerboardPlane(grey, camera, 7, 6, 0.010);  // 8x7 squares of 10 mm
    ASSERT_TRUE(board.has_value()) << "no checkerboard";
    // The stripe on the board plane is the laser plane's line on it: straight.
    const auto rays = cameraRays(camera, stripe);
    const auto on_board = intersect(rays, *board);
    ASSERT_GT(on_board.size(), 300u);
    const LineFit line = fitLine(on_board);
    std::cout << name << ": " << stripe.size() << " stripe points, " << line.inliers * 100
              << " % on a straight line on the board, RMS " << line.rms * 1e3 << " mm\n";
    // About a pixel at this range; frame 1's stripe runs through the image corner (0.53 mm there,
    // 0.09-0.24 mm in the other frames).
    EXPECT_GT(line.inliers, 0.8);
    EXPECT_LT(line.rms, 0.6e-3);
    all.insert(all.end(), on_board.begin(), on_board.end());
    frames.push_back({rays, *board});
  }
  // For the record (not asserted): one laser plane through all frames' stripes, and how far each
  // frame's profile triangulated with it lies from that frame's board: 1.2-8.3 mm with the shipped
  // camera.yaml, which does not belong to these frames (fx 1367 against 2290 calibrated from
  // them, 2.46 px RMS reprojection of their corners against 0.65 px); test_laser_images.cpp
  // calibrates from the frames themselves and bounds the result.
  const Plane laser = fitPlane(all);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    std::vector<double> off;
    for (const auto& p : intersect(frames[i].first, laser))
      off.push_back(std::abs(frames[i].second.distance(p)));
    std::nth_element(off.begin(), off.begin() + off.size() / 2, off.end());
    std::cout << "frame " << i + 1 << " with one laser plane for all: median "
              << off[off.size() / 2] * 1e3 << " mm off its board\n";
  }
}

}  // namespace
}  // namespace cellmap::import
