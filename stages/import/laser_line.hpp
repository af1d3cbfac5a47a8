#pragma once
/// Raw laser-line camera images: the stripe found per image row or column (thresholded centre of
/// gravity, optionally refined by a parabola through the peak), camera rays through it (OpenCV
/// intrinsics and distortion), and triangulation against a plane (the laser plane, or a
/// checkerboard's plane when calibrating the laser plane).
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <vector>

namespace cv {
class Mat;
}

namespace cellmap::import {

/// How the stripe is found.
struct StripeOptions {
  double threshold = 180.0;  ///< grey value a stripe pixel must reach (8-bit scale)
  bool parabola = false;     ///< refine the centre by a parabola through the peak and neighbours
  bool along_rows = true;    ///< one stripe point per image row (a stripe crossing the rows)
  int min_width = 2;         ///< pixels at or above the threshold a stripe needs
};

/// Sub-pixel image points (x = column, y = row) of the stripe, at most one per row (or column):
/// the run of pixels >= threshold that holds the row's brightest pixel, its centre of gravity of
/// (value - threshold + 1).
[[nodiscard]] std::vector<Eigen::Vector2d> detectStripe(const cv::Mat& grey,
                                                        const StripeOptions& options);

/// A pinhole camera with OpenCV's distortion coefficients.
struct Camera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::vector<double> distortion;  ///< k1 k2 p1 p2 [k3 ...]
};

/// etna's camera.yaml: `mat` (3 rows of 3) and `coef` (one row of distortion coefficients).
/// Throws InputError naming the file and key.
[[nodiscard]] Camera readCameraYaml(const std::filesystem::path& path);

/// Unit ray directions (camera frame) through image points, distortion removed.
[[nodiscard]] std::vector<Eigen::Vector3d> cameraRays(const Camera& camera,
                                                      const std::vector<Eigen::Vector2d>& pixels);

/// A plane n·p = d (n unit), camera frame, m.
struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  [[nodiscard]] double distance(const Eigen::Vector3d& p) const { return n.dot(p) - d; }
};

/// The plane of a checkerboard with `cols` x `rows` inner corners `square_m` apart, or nullopt if
/// the board is not found in the image.
[[nodiscard]] std::optional<Plane> checkerboardPlane(const cv::Mat& grey, const Camera& camera,
                                                     int cols, int rows, double square_m);

/// The least-squares plane through points (at least 3, not collinear).
[[nodiscard]] Plane fitPlane(const std::vector<Eigen::Vector3d>& points);

/// Where rays from the camera centre meet the plane (rays parallel to it or behind the camera
/// are skipped).
[[nodiscard]] std::vector<Eigen::Vector3d> intersect(const std::vector<Eigen::Vector3d>& rays,
                                                     const Plane& plane);

}  // namespace cellmap::import
