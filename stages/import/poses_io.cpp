#include "stages/import/poses_io.hpp"

#include <cmath>

#include "pipeline/core/error.hpp"
#include "pipeline/io/file_bytes.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/import/json_file.hpp"
#include "stages/import/text_table.hpp"

namespace cellmap::import {

namespace fs = std::filesystem;

namespace {

constexpr double kDegToRad = M_PI / 180.0;

/// The farthest a robot pose lies from the robot's base: 10 km (a cell is metres; kilometres are
/// a wrong unit or a corrupt file).
constexpr double kMaxPositionM = 1e4;

/// Throws Error if a position (m) is farther than kMaxPositionM.
const Eigen::Vector3d& plausiblePosition(const Eigen::Vector3d& p_m) {
  if (!(p_m.norm() <= kMaxPositionM))
    throw Error("the position lies " + std::to_string(p_m.norm()) +
                " m from the robot's base: more than the 10 km of any cell (wrong units?)");
  return p_m;
}

Pose poseFromMm(const Eigen::Vector3d& position_mm, const Eigen::Matrix3d& R) {
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = position_mm * 1e-3;
  return T;
}

/// x y z W P R (mm, degrees) -> pose.
Pose fromXyzwpr(const double* v) {
  return poseFromMm({v[0], v[1], v[2]}, rotationZYX(v[5], v[4], v[3]));
}

/// A quaternion of a pose file must be a unit one (to 1e-3: files round to 6 digits or more);
/// throws Error saying what its length is.
Eigen::Vector4d unitQuaternion(const Eigen::Vector4d& q) {
  const double n = q.norm();
  if (!(std::abs(n - 1.0) <= 1e-3))
    throw Error("the quaternion has length " + std::to_string(n) +
                ", expected a unit quaternion (length 1)");
  return q;
}

bool startsWithNumber(const TextRow& row) {
  double v = 0.0;
  return !row.cells.empty() && parseNumber(row.cells[0], v);
}

}  // namespace

std::optional<PoseFormat> poseFormatFromName(const std::string& name) {
  if (name == "tum") return PoseFormat::Tum;
  if (name == "kuka") return PoseFormat::Kuka;
  if (name == "abb") return PoseFormat::Abb;
  if (name == "xyzwpr") return PoseFormat::Xyzwpr;
  return std::nullopt;
}

std::string poseFormatNames() { return "tum, kuka, abb, xyzwpr"; }

Eigen::Matrix3d rotationZYX(double rz_deg, double ry_deg, double rx_deg) {
  return (Eigen::AngleAxisd(rz_deg * kDegToRad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ry_deg * kDegToRad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx_deg * kDegToRad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

std::vector<StampedPose> readPoseLog(const fs::path& path, PoseFormat format) {
  const TextTable table(path, Separator::Whitespace, true);
  const std::size_t columns = format == PoseFormat::Tum || format == PoseFormat::Abb ? 8 : 7;
  const char* layout = format == PoseFormat::Tum    ? "t x y z qx qy qz qw (s, m)"
                       : format == PoseFormat::Abb  ? "t x y z q1 q2 q3 q4 (s, mm, w first)"
                       : format == PoseFormat::Kuka ? "t X Y Z A B C (s, mm, deg)"
                                                    : "t x y z W P R (s, mm, deg)";
  std::vector<StampedPose> poses;
  const auto& rows = table.rows();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TextRow& row = rows[i];
    if (i == 0 && !startsWithNumber(row)) continue;  // a header line
    if (row.cells.size() != columns)
      throw InputError("expected " + std::to_string(columns) + " values '" + layout + "', got " +
                           std::to_string(row.cells.size()),
                       table.at(row));
    double v[8];
    for (std::size_t c = 0; c < columns; ++c) v[c] = table.number(row, c);
    if (!poses.empty() && !(v[0] > poses.back().t))
      throw InputError("pose stamps must increase strictly: " + row.cells[0] + " s follows " +
                           std::to_string(poses.back().t) + " s",
                       table.at(row));
    Pose T;
    try {
      switch (format) {
        case PoseFormat::Tum:
          T = makePose(plausiblePosition({v[1], v[2], v[3]}),
                       unitQuaternion({v[4], v[5], v[6], v[7]}));
          break;
        case PoseFormat::Abb:
          T = makePose(plausiblePosition(Eigen::Vector3d(v[1], v[2], v[3]) * 1e-3),
                       unitQuaternion({v[5], v[6], v[7], v[4]}));
          break;
        case PoseFormat::Kuka:
          (void)plausiblePosition(Eigen::Vector3d(v[1], v[2], v[3]) * 1e-3);
          T = poseFromMm({v[1], v[2], v[3]}, rotationZYX(v[4], v[5], v[6]));
          break;
        case PoseFormat::Xyzwpr:
          (void)plausiblePosition(Eigen::Vector3d(v[1], v[2], v[3]) * 1e-3);
          T = fromXyzwpr(v + 1);
          break;
      }
    } catch (const Error& e) {
      throw InputError(e.message(), table.at(row));
    }
    poses.push_back({v[0], T});
  }
  if (poses.empty())
    throw InputError("the pose log holds no poses", Location{table.file(), {}, {}});
  return poses;
}

std::vector<Pose> readPoseList(const fs::path& path) {
  std::vector<Pose> poses;
  const std::string ext = lowerCase(path.extension().string());
  if (ext == ".rob" || ext == ".json") {
    const nlohmann::json doc = readJsonFile(path);
    const JsonAt list = JsonAt(doc, path.string(), "")["RobPoses"];
    for (std::size_t i = 0; i < list.arraySize(); ++i) {
      const JsonAt p = list[i];
      if (p.arraySize() != 6) p.fail("expected 6 numbers x y z W P R (mm, deg)");
      double v[6];
      for (std::size_t k = 0; k < 6; ++k) v[k] = p[k].number();
      try {
        (void)plausiblePosition(Eigen::Vector3d(v[0], v[1], v[2]) * 1e-3);
      } catch (const Error& e) {
        p.fail(e.message());
      }
      poses.push_back(fromXyzwpr(v));
    }
    if (poses.empty()) list.fail("expected at least one pose");
    return poses;
  }
  const TextTable table(path, Separator::Whitespace, true);
  for (const TextRow& row : table.rows()) {
    if (row.cells.size() != 6)
      throw InputError(
          "expected 6 values 'x y z W P R' (mm, deg), got " + std::to_string(row.cells.size()),
          table.at(row));
    double v[6];
    for (std::size_t k = 0; k < 6; ++k) v[k] = table.number(row, k);
    try {
      (void)plausiblePosition(Eigen::Vector3d(v[0], v[1], v[2]) * 1e-3);
    } catch (const Error& e) {
      throw InputError(e.message(), table.at(row));
    }
    poses.push_back(fromXyzwpr(v));
  }
  return poses;
}

Pose readTuplePose(const fs::path& path) {
  const Location at{path.string(), {}, {}};
  // One pose of 7 numbers: a few hundred bytes.
  const std::string text = io::readFileBytes(path, "pose file", 4096);
  // The numbers between the brackets and commas, in order; anything else is malformed.
  std::vector<double> v;
  std::string cell;
  int depth = 0;
  const auto flush = [&] {
    if (cell.find_first_not_of(" \t\r\n") == std::string::npos) return;
    const auto b = cell.find_first_not_of(" \t\r\n"), e = cell.find_last_not_of(" \t\r\n");
    double value = 0.0;
    if (!parseNumber(std::string_view(cell).substr(b, e - b + 1), value))
      throw InputError("'" + cell.substr(b, e - b + 1) + "' is not a number", at);
    v.push_back(value);
    cell.clear();
  };
  for (const char c : text) {
    if (c == '(' || c == ')' || c == ',') {
      flush();
      cell.clear();
      depth += c == '(' ? 1 : c == ')' ? -1 : 0;
      if (depth < 0 || depth > 2)
        throw InputError(
            "expected one pose ((x, y, z), (qx, qy, qz, qw)) in m: unbalanced "
            "parentheses",
            at);
    } else {
      cell += c;
    }
  }
  flush();
  if (v.size() != 7 || depth != 0)
    throw InputError("expected one pose ((x, y, z), (qx, qy, qz, qw)) in m, got " +
                         std::to_string(v.size()) + " numbers",
                     at);
  try {
    return makePose(plausiblePosition({v[0], v[1], v[2]}),
                    unitQuaternion({v[3], v[4], v[5], v[6]}));
  } catch (const Error& e) {
    throw InputError(e.message(), at);
  }
}

Pose readHandEye(const fs::path& path) {
  const std::string ext = lowerCase(path.extension().string());
  if (ext == ".yaml" || ext == ".yml") {
    checkYamlText(path, "hand-eye file");
    const YamlNode root = YamlNode::loadFile(path);
    root.expectOnlyKeys({"T_flange_sensor", "units"});
    double scale = 1.0;
    if (root.has("units")) {
      const std::string u = root["units"].asString();
      if (u != "m" && u != "mm") root["units"].fail("expected m or mm, got '" + u + "'");
      scale = u == "mm" ? 1e-3 : 1.0;
    }
    const YamlNode T = root["T_flange_sensor"];
    if (T.has("orientation")) {
      const auto q = T["orientation"].asDoubles(4);
      try {
        (void)unitQuaternion({q[0], q[1], q[2], q[3]});
      } catch (const Error& e) {
        T["orientation"].fail(e.message());
      }
    }
    return T.asPose(scale);
  }
  const nlohmann::json doc = readJsonFile(path);
  const JsonAt htm = JsonAt(doc, path.string(), "")["Solution"]["HTM"];
  if (htm.arraySize() != 4) htm.fail("expected a 4x4 matrix (4 rows)");
  Eigen::Matrix4d M;
  for (std::size_t r = 0; r < 4; ++r) {
    const JsonAt row = htm[r];
    if (row.arraySize() != 4) row.fail("expected 4 numbers in this row");
    for (std::size_t c = 0; c < 4; ++c) M(r, c) = row[c].number();
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0 ||
      M.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    htm.fail("is not a rigid transform (rotation not orthonormal, or last row not 0 0 0 1)");
  // Re-orthonormalize the float-precision rotation.
  return poseFromMm(M.topRightCorner<3, 1>(),
                    Eigen::Quaterniond(R).normalized().toRotationMatrix());
}

}  // namespace cellmap::import
