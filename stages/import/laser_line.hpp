#pragma once
/// Raw laser-line camera images: the stripe found per image row or column (thresholded centre of
/// gravity, optionally refined by a parabola through the peak), camera rays through it (OpenCV
/// intrinsics and distortion), and triangulation against a plane (the laser plane, or a
/// checkerboard's plane when calibrating the laser plane).
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"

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

/// A checkerboard: inner corners and their spacing. Its frame: x along a row of corners, y down
/// the columns, z into the board, origin at the first corner.
struct Board {
  int cols = 7;            ///< inner corners per row
  int rows = 6;            ///< inner corners per column
  double square_m = 0.01;  ///< corner spacing
};

/// The board's inner corners (sub-pixel, row by row), or nullopt if it is not found.
[[nodiscard]] std::optional<std::vector<Eigen::Vector2d>> findCheckerboard(const cv::Mat& grey,
                                                                           const Board& board);

/// Where the board lies in the camera, from its corners (PnP), and how well it reprojects.
struct BoardPose {
  Pose T_camera_board = Pose::Identity();
  double rms_px = 0.0;  ///< RMS reprojection error of the corners
};
[[nodiscard]] BoardPose boardPose(const std::vector<Eigen::Vector2d>& corners, const Board& board,
                                  const Camera& camera);

/// The plane z = 0 of a board frame, in the camera frame.
[[nodiscard]] Plane boardPlane(const Pose& T_camera_board);

/// Intrinsics calibrated from several views of one board (OpenCV calibrateCamera, k1 k2 p1 p2 with
/// k3 = 0: eight views do not pin a sixth-order term), and the RMS reprojection error.
struct CameraCalibration {
  Camera camera;
  double rms_px = 0.0;
};
[[nodiscard]] CameraCalibration calibrateCamera(
    const std::vector<std::vector<Eigen::Vector2d>>& corners, const Board& board, int width,
    int height);

/// The laser plane from frames whose stripe lies on a board: per frame the stripe's rays meet the
/// board's plane; the points within `line_tolerance_m` of that frame's straight line (a stripe
/// leaving the board is on another surface) go into one plane fit, trimmed of outliers.
struct LaserPlaneFit {
  Plane plane;
  double rms_m = 0.0;                ///< RMS distance of the used points from the plane
  std::size_t points = 0;            ///< points used
  std::vector<double> median_off_m;  ///< per frame: median |distance| of the profile
                                     ///< triangulated with `plane` from that frame's board
};
[[nodiscard]] LaserPlaneFit fitLaserPlane(const std::vector<std::vector<Eigen::Vector3d>>& rays,
                                          const std::vector<Plane>& boards,
                                          double line_tolerance_m = 2e-3);

/// Hand-eye calibration (OpenCV's Park-Martin) of a camera on a robot flange from views of a
/// board that stays put: T_flange_camera, and how far apart the boards then land in the world
/// (the largest distance of a board origin from their mean, the largest angle between boards).
struct HandEyeFit {
  Pose T_flange_camera = Pose::Identity();
  double board_spread_m = 0.0;
  double board_spread_deg = 0.0;
};
[[nodiscard]] HandEyeFit calibrateHandEye(const std::vector<Pose>& T_world_flange,
                                          const std::vector<Pose>& T_camera_board);

/// The board poses in the world, T_world_flange * T_flange_camera * T_camera_board, and their
/// spread (as in HandEyeFit).
[[nodiscard]] HandEyeFit boardSpread(const std::vector<Pose>& T_world_flange,
                                     const Pose& T_flange_camera,
                                     const std::vector<Pose>& T_camera_board);

/// cellmap's sensor frame of a laser-line camera (DESIGN.md: the laser plane is the x-z plane, z
/// away from the sensor): origin at the camera centre's foot on the laser plane, y the plane's
/// normal, z the camera's optical axis projected into the plane, x = y × z. Returns
/// T_camera_sensor. Throws Error if the optical axis lies along the plane's normal.
[[nodiscard]] Pose laserSensorFrame(const Plane& laser_plane);

/// A laser plane file: `laser_plane: {normal: [nx, ny, nz], d: D}` (camera frame, m: normal·p =
/// d), or etna's profile3d.yaml, whose `pose` (R, t) is the laser plane's pose in the camera
/// (normal = R's third column through t). Throws InputError naming the file and key.
[[nodiscard]] Plane readLaserPlane(const std::filesystem::path& path);
/// The text of a laser plane file, with a comment line.
[[nodiscard]] std::string laserPlaneYaml(const Plane& plane, const std::string& comment);
/// The text of a camera file readCameraYaml reads (`mat`, `coef`, `rms`).
[[nodiscard]] std::string cameraYaml(const CameraCalibration& calibration,
                                     const std::string& comment);

/// The least-squares plane through points (at least 3, not collinear).
[[nodiscard]] Plane fitPlane(const std::vector<Eigen::Vector3d>& points);

/// Where rays from the camera centre meet the plane (rays parallel to it or behind the camera
/// are skipped).
[[nodiscard]] std::vector<Eigen::Vector3d> intersect(const std::vector<Eigen::Vector3d>& rays,
                                                     const Plane& plane);

}  // namespace cellmap::import
