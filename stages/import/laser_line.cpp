#include "stages/import/laser_line.hpp"

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "pipeline/core/error.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/import/text_table.hpp"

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
  checkYamlText(path, "camera file");
  const YamlNode root = YamlNode::loadFile(path);
  Camera camera;
  const YamlNode mat = root["mat"];
  if (mat.size() != 3) mat.fail("expected 3 rows of 3 numbers (the camera matrix)");
  for (std::size_t r = 0; r < 3; ++r) {
    const auto row = mat[r].asDoubles(3);
    for (std::size_t c = 0; c < 3; ++c) camera.K(static_cast<int>(r), static_cast<int>(c)) = row[c];
  }
  const YamlNode coef = root["coef"];
  const Eigen::Matrix3d& K = camera.K;
  if (!(K(0, 0) > 0 && K(1, 1) > 0) || K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    mat.fail("expected a camera matrix [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0");
  camera.distortion =
      (coef.size() == 1 && coef[0].isSequence()) ? coef[0].asDoubles() : coef.asDoubles();
  // OpenCV's models: k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tx ty]]]].
  const std::size_t n = camera.distortion.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    coef.fail("expected 4, 5, 8, 12 or 14 distortion coefficients (OpenCV's models), got " +
              std::to_string(n));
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
  const Board board{cols, rows, square_m};
  const auto corners = findCheckerboard(grey, board);
  if (!corners) return std::nullopt;
  return boardPlane(boardPose(*corners, board, camera).T_camera_board);
}

std::optional<std::vector<Eigen::Vector2d>> findCheckerboard(const cv::Mat& grey,
                                                             const Board& board) {
  cv::Mat image8;
  grey.convertTo(image8, CV_8U);
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(image8, cv::Size(board.cols, board.rows), corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return std::nullopt;
  cv::cornerSubPix(image8, corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  std::vector<Eigen::Vector2d> out;
  for (const auto& c : corners) out.emplace_back(c.x, c.y);
  return out;
}

namespace {

std::vector<cv::Point3d> boardPoints(const Board& board) {
  std::vector<cv::Point3d> points;
  for (int r = 0; r < board.rows; ++r)
    for (int c = 0; c < board.cols; ++c)
      points.emplace_back(c * board.square_m, r * board.square_m, 0.0);
  return points;
}

std::vector<cv::Point2d> cvPoints(const std::vector<Eigen::Vector2d>& points) {
  std::vector<cv::Point2d> out;
  for (const auto& p : points) out.emplace_back(p.x(), p.y());
  return out;
}

Pose poseOf(const cv::Mat& R, const cv::Mat& t) {
  Pose T = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = R.at<double>(r, c);
    T.translation()(r) = t.at<double>(r);
  }
  return T;
}

void toCv(const Pose& T, cv::Mat& R, cv::Mat& t) {
  R = cv::Mat(3, 3, CV_64F);
  t = cv::Mat(3, 1, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R.at<double>(r, c) = T.linear()(r, c);
    t.at<double>(r) = T.translation()(r);
  }
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// The points within `tolerance` of their straight line (two rounds of fit and cut).
std::vector<Eigen::Vector3d> onStraightLine(std::vector<Eigen::Vector3d> points, double tolerance) {
  for (int round = 0; round < 2 && points.size() >= 2; ++round) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : points) mean += p;
    mean /= static_cast<double>(points.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
    const Eigen::Vector3d u =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(2);
    std::vector<Eigen::Vector3d> kept;
    for (const auto& p : points)
      if (((p - mean) - (p - mean).dot(u) * u).norm() <= tolerance) kept.push_back(p);
    points = std::move(kept);
  }
  return points;
}

}  // namespace

BoardPose boardPose(const std::vector<Eigen::Vector2d>& corners, const Board& board,
                    const Camera& camera) {
  const auto object = boardPoints(board);
  const auto image = cvPoints(corners);
  cv::Mat rvec, tvec, R;
  if (!cv::solvePnP(object, image, cameraMatrix(camera), camera.distortion, rvec, tvec))
    throw Error("solvePnP found no board pose");
  std::vector<cv::Point2d> projected;
  cv::projectPoints(object, rvec, tvec, cameraMatrix(camera), camera.distortion, projected);
  double sq = 0.0;
  for (std::size_t i = 0; i < image.size(); ++i) {
    const cv::Point2d d = projected[i] - image[i];
    sq += d.dot(d);
  }
  cv::Rodrigues(rvec, R);
  return {poseOf(R, tvec), std::sqrt(sq / static_cast<double>(image.size()))};
}

Plane boardPlane(const Pose& T_camera_board) {
  Plane plane;
  plane.n = T_camera_board.linear().col(2);
  plane.d = plane.n.dot(T_camera_board.translation());
  return plane;
}

CameraCalibration calibrateCamera(const std::vector<std::vector<Eigen::Vector2d>>& corners,
                                  const Board& board, int width, int height) {
  if (corners.size() < 3) throw Error("a camera calibration needs at least 3 board views");
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const auto& view : corners) {
    std::vector<cv::Point3f> o;
    for (const auto& p : boardPoints(board)) o.emplace_back(p);
    object.push_back(std::move(o));
    std::vector<cv::Point2f> i;
    for (const auto& p : view) i.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    image.push_back(std::move(i));
  }
  cv::Mat K, distortion;
  std::vector<cv::Mat> rvecs, tvecs;
  CameraCalibration out;
  out.rms_px = cv::calibrateCamera(object, image, cv::Size(width, height), K, distortion, rvecs,
                                   tvecs, cv::CALIB_FIX_K3);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.camera.K(r, c) = K.at<double>(r, c);
  for (int i = 0; i < static_cast<int>(distortion.total()); ++i)
    out.camera.distortion.push_back(distortion.at<double>(i));
  return out;
}

LaserPlaneFit fitLaserPlane(const std::vector<std::vector<Eigen::Vector3d>>& rays,
                            const std::vector<Plane>& boards, double line_tolerance_m) {
  if (rays.size() != boards.size() || rays.size() < 2)
    throw Error("a laser plane needs the stripe on a board in at least 2 frames");
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const auto line = onStraightLine(intersect(rays[i], boards[i]), line_tolerance_m);
    points.insert(points.end(), line.begin(), line.end());
  }
  LaserPlaneFit fit;
  fit.plane = fitPlane(points);
  // Trim what lies off the common plane (three rounds at 3 robust sigmas, at least 50 µm).
  for (int round = 0; round < 3; ++round) {
    std::vector<double> off;
    for (const auto& p : points) off.push_back(std::abs(fit.plane.distance(p)));
    const double cut = std::max(3.0 * 1.4826 * median(off), 5e-5);
    std::vector<Eigen::Vector3d> kept;
    for (std::size_t k = 0; k < points.size(); ++k)
      if (off[k] <= cut) kept.push_back(points[k]);
    points = std::move(kept);
    fit.plane = fitPlane(points);
  }
  double sq = 0.0;
  for (const auto& p : points) sq += fit.plane.distance(p) * fit.plane.distance(p);
  fit.points = points.size();
  fit.rms_m = std::sqrt(sq / static_cast<double>(points.size()));
  for (std::size_t i = 0; i < rays.size(); ++i) {
    std::vector<double> off;
    for (const auto& p : intersect(rays[i], fit.plane))
      off.push_back(std::abs(boards[i].distance(p)));
    fit.median_off_m.push_back(median(off));
  }
  return fit;
}

HandEyeFit boardSpread(const std::vector<Pose>& T_world_flange, const Pose& T_flange_camera,
                       const std::vector<Pose>& T_camera_board) {
  HandEyeFit fit;
  fit.T_flange_camera = T_flange_camera;
  std::vector<Pose> boards;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < T_world_flange.size(); ++i) {
    boards.push_back(T_world_flange[i] * T_flange_camera * T_camera_board[i]);
    mean += boards.back().translation();
  }
  mean /= static_cast<double>(boards.size());
  for (const auto& a : boards) {
    fit.board_spread_m = std::max(fit.board_spread_m, (a.translation() - mean).norm());
    for (const auto& b : boards)
      fit.board_spread_deg =
          std::max(fit.board_spread_deg,
                   Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI);
  }
  return fit;
}

HandEyeFit calibrateHandEye(const std::vector<Pose>& T_world_flange,
                            const std::vector<Pose>& T_camera_board) {
  if (T_world_flange.size() != T_camera_board.size() || T_world_flange.size() < 3)
    throw Error("a hand-eye calibration needs at least 3 views with a robot pose each");
  std::vector<cv::Mat> R_flange, t_flange, R_board, t_board;
  for (std::size_t i = 0; i < T_world_flange.size(); ++i) {
    cv::Mat R, t;
    toCv(T_world_flange[i], R, t);
    R_flange.push_back(R);
    t_flange.push_back(t);
    toCv(T_camera_board[i], R, t);
    R_board.push_back(R);
    t_board.push_back(t);
  }
  cv::Mat R, t;
  cv::calibrateHandEye(R_flange, t_flange, R_board, t_board, R, t, cv::CALIB_HAND_EYE_PARK);
  Pose T = poseOf(R, t);
  T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
  return boardSpread(T_world_flange, T, T_camera_board);
}

Pose laserSensorFrame(const Plane& laser_plane) {
  Eigen::Vector3d n = laser_plane.n.normalized();
  double d = laser_plane.d;
  if (d < 0) {
    n = -n;
    d = -d;
  }
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d z = axis - axis.dot(n) * n;
  if (z.norm() < 1e-6)
    throw Error("the camera looks along the laser plane's normal: no range direction in the plane");
  z.normalize();
  Pose T = Pose::Identity();
  T.linear().col(0) = n.cross(z);
  T.linear().col(1) = n;
  T.linear().col(2) = z;
  T.translation() = d * n;
  return T;
}

Plane readLaserPlane(const std::filesystem::path& path) {
  checkYamlText(path, "laser plane file");
  const YamlNode root = YamlNode::loadFile(path);
  if (!root.isMap()) root.fail("expected `laser_plane: {normal: [nx, ny, nz], d: D}`");
  Plane plane;
  if (root.has("laser_plane")) {
    root.expectOnlyKeys({"laser_plane"});
    const YamlNode node = root["laser_plane"];
    node.expectOnlyKeys({"normal", "d"});
    plane.n = node["normal"].asVector3();
    plane.d = node["d"].asDouble();
    if (!(plane.n.norm() > 1e-9)) node["normal"].fail("the normal must not be zero");
  } else if (root.has("pose") && root.has("homo")) {
    // etna's profile3d.yaml: `pose` is the laser plane's pose in the camera (fit.get_plane_pose).
    const YamlNode rotation = root["pose"]["R"];
    if (rotation.size() != 3) rotation.fail("expected 3 rows of 3 numbers");
    Eigen::Matrix3d R;
    for (std::size_t r = 0; r < 3; ++r) {
      const auto row = rotation[r].asDoubles(3);
      for (std::size_t c = 0; c < 3; ++c) R(static_cast<int>(r), static_cast<int>(c)) = row[c];
    }
    const Eigen::Vector3d t = root["pose"]["t"].asVector3();
    plane.n = R.col(2);
    if (!(plane.n.norm() > 1e-9)) rotation.fail("the third column (the normal) must not be zero");
    plane.d = plane.n.dot(t);
  } else {
    root.fail(
        "expected `laser_plane: {normal: [nx, ny, nz], d: D}` (camera frame, m) or etna's "
        "profile3d.yaml (`pose`, `homo`)");
  }
  const double norm = plane.n.norm();
  plane.n /= norm;
  plane.d /= norm;
  return plane;
}

namespace {
std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}
}  // namespace

std::string laserPlaneYaml(const Plane& plane, const std::string& comment) {
  return "# " + comment + "\n# camera frame, m: normal . p = d\nlaser_plane: {normal: [" +
         number(plane.n.x()) + ", " + number(plane.n.y()) + ", " + number(plane.n.z()) +
         "], d: " + number(plane.d) + "}\n";
}

std::string cameraYaml(const CameraCalibration& calibration, const std::string& comment) {
  std::string out = "# " + comment + "\nmat:\n";
  for (int r = 0; r < 3; ++r)
    out += "- [" + number(calibration.camera.K(r, 0)) + ", " + number(calibration.camera.K(r, 1)) +
           ", " + number(calibration.camera.K(r, 2)) + "]\n";
  out += "coef:\n- [";
  for (std::size_t i = 0; i < calibration.camera.distortion.size(); ++i)
    out += (i ? ", " : "") + number(calibration.camera.distortion[i]);
  out += "]\nrms: " + number(calibration.rms_px) + "\n";
  return out;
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
