#pragma once
/// Robot pose logs and hand-eye calibrations as robot controllers and calibration tools write
/// them, converted to cellmap's poses (m, unit quaternions).
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"

namespace cellmap::import {

/// The layouts of a pose log line. Every log line starts with the robot time in s; cells are
/// separated by spaces, tabs or commas; `#` starts a comment; a first line that does not start
/// with a number is a header and skipped.
enum class PoseFormat {
  Tum,     ///< t x y z qx qy qz qw — m, quaternion w last
  Kuka,    ///< t X Y Z A B C — mm, degrees, R = Rz(A)·Ry(B)·Rx(C)
  Abb,     ///< t x y z q1 q2 q3 q4 — mm, quaternion w first (ABB's orient)
  Xyzwpr,  ///< t x y z W P R — mm, degrees, R = Rz(R)·Ry(P)·Rx(W) (Fanuc, RobCalibrator)
};

/// "tum" -> Tum, ...; nullopt for an unknown name.
[[nodiscard]] std::optional<PoseFormat> poseFormatFromName(const std::string& name);
/// "tum, kuka, abb, xyzwpr", for messages.
[[nodiscard]] std::string poseFormatNames();

/// Rz(rz)·Ry(ry)·Rx(rx), angles in degrees.
[[nodiscard]] Eigen::Matrix3d rotationZYX(double rz_deg, double ry_deg, double rx_deg);

/// Reads a pose log; stamps must increase strictly. Throws InputError with file:line.
[[nodiscard]] std::vector<StampedPose> readPoseLog(const std::filesystem::path& path,
                                                   PoseFormat format);

/// One flange pose per profile, without time, `x y z W P R` (mm, degrees, R = Rz·Ry·Rx): either
/// RobCalibrator's JSON ({"RobPoses": [[x, y, z, W, P, R], ...]}, e.g. RobPoses.rob) or a text
/// file with one such line per profile. Throws InputError naming the file and line or key.
[[nodiscard]] std::vector<Pose> readPoseList(const std::filesystem::path& path);

/// One pose as a Python tuple `((x, y, z), (qx, qy, qz, qw))` in m (ROS tf's lookupTransform, as
/// etna's sub_viewer.py writes poseNNNN.txt). Throws InputError naming the file.
[[nodiscard]] Pose readTuplePose(const std::filesystem::path& path);

/// A hand-eye calibration T_flange_sensor: a YAML file with
/// `T_flange_sensor: {position: [x, y, z], orientation: [qx, qy, qz, qw]}` (m, or mm with
/// `units: mm`), or RobCalibrator's calibration JSON (calibration.sec: Solution.HTM, the 4x4
/// sensor->flange matrix in mm). Throws InputError naming the file and key.
[[nodiscard]] Pose readHandEye(const std::filesystem::path& path);

}  // namespace cellmap::import
