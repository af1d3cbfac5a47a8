#include "stages/import/laser_line.hpp"

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/core/error.hpp"
#include "pipeline/yaml_io.hpp"

namespace cellmap::import {

std::vector<Eigen::Vector2d> detectStripe(const cv::Mat& grey, const StripeOptions& options) {
  cv::Mat image = options.along_rows ? grey : grey.t();
  if (image.depth() != CV_32F) image.convertTo(image, CV_32F);
  std::vector<Eigen::Vector2d> points;
  for (int r = 0; r < image.rows; ++r) {
    const float* v = image.ptr<float>(r);
    int peak = 0;
    for (int c = 1; c < image.cols; ++c)
      if (v[c] > v[peak]) peak = c;
    if (v[peak] < options.threshold) continue;
    int begin = peak, end = peak + 1;
    while (begin > 0 && v[begin - 1] >= options.threshold) --begin;
    while (end < image.cols && v[end] >= options.threshold) ++end;
    if (end - begin < options.min_width) continue;
    double sum = 0.0, moment = 0.0;
    for (int c = begin; c < end; ++c) {
      const double w = v[c] - options.threshold + 1.0;
      sum += w;
      moment += w * c;
    }
    double centre = moment / sum;
    if (options.parabola && peak > 0 && peak + 1 < image.cols) {
      const double a = v[peak - 1], b = v[peak], c = v[peak + 1];
      const double denominator = a - 2.0 * b + c;
      if (denominator < 0.0) centre = peak + 0.5 * (a - c) / denominator;
    }
    points.push_back(options.along_rows ? Eigen::Vector2d(centre, r) : Eigen::Vector2d(r, centre));
  }
  return points;
}

Camera readCameraYaml(const std::filesystem::path& path) {
  const YamlNode root = YamlNode::loadFile(path);
  Camera camera;
  const YamlNode mat = root["mat"];
  if (mat.size() != 3) mat.fail("expected 3 rows of 3 numbers (the camera matrix)");
  for (std::size_t r = 0; r < 3; ++r) {
    const auto row = mat[r].asDoubles(3);
    for (std::size_t c = 0; c < 3; ++c) camera.K(static_cast<int>(r), static_cast<int>(c)) = row[c];
  }
  const YamlNode coef = root["coef"];
  camera.distortion =
      (coef.size() == 1 && coef[0].isSequence()) ? coef[0].asDoubles() : coef.asDoubles();
  if (camera.distortion.size() < 4) coef.fail("expected at least 4 distortion coefficients");
  return camera;
}

namespace {
cv::Mat cameraMatrix(const Camera& camera) {
  cv::Mat K(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K.at<double>(r, c) = camera.K(r, c);
  return K;
}
}  // namespace

std::vector<Eigen::Vector3d> cameraRays(const Camera& camera,
                                        const std::vector<Eigen::Vector2d>& pixels) {
  if (pixels.empty()) return {};
  std::vector<cv::Point2d> in, out;
  for (const auto& p : pixels) in.emplace_back(p.x(), p.y());
  cv::undistortPoints(in, out, cameraMatrix(camera), camera.distortion);
  std::vector<Eigen::Vector3d> rays;
  for (const auto& p : out) rays.push_back(Eigen::Vector3d(p.x, p.y, 1.0).normalized());
  return rays;
}

std::optional<Plane> checkerboardPlane(const cv::Mat& grey, const Camera& camera, int cols,
                                       int rows, double square_m) {
  cv::Mat image8;
  grey.convertTo(image8, CV_8U);
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(image8, cv::Size(cols, rows), corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return std::nullopt;
  cv::cornerSubPix(image8, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  std::vector<cv::Point3d> board;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) board.emplace_back(c * square_m, r * square_m, 0.0);
  cv::Mat rvec, tvec, R;
  if (!cv::solvePnP(board, corners, cameraMatrix(camera), camera.distortion, rvec, tvec))
    return std::nullopt;
  cv::Rodrigues(rvec, R);
  Plane plane;
  plane.n = Eigen::Vector3d(R.at<double>(0, 2), R.at<double>(1, 2), R.at<double>(2, 2));
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  plane.d = plane.n.dot(t);
  return plane;
}

Plane fitPlane(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3) throw Error("a plane needs at least 3 points");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  Plane plane;
  plane.n = solver.eigenvectors().col(0).normalized();
  plane.d = plane.n.dot(mean);
  return plane;
}

std::vector<Eigen::Vector3d> intersect(const std::vector<Eigen::Vector3d>& rays,
                                       const Plane& plane) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& ray : rays) {
    const double along = plane.n.dot(ray);
    if (std::abs(along) < 1e-9) continue;
    const double s = plane.d / along;
    if (s > 0) out.push_back(s * ray);
  }
  return out;
}

}  // namespace cellmap::import
