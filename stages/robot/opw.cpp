#include "stages/robot/opw.hpp"

#include <algorithm>
#include <cmath>

namespace cellmap::robot {

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d rotZ(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }
Eigen::Matrix3d rotY(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }

/// Into (-pi, pi].
double wrapToPi(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

/// acos of a cosine that rounding may have pushed just past +-1; NaN when it is really beyond.
double acosClamped(double c) {
  if (std::abs(c) > 1.0 + 1e-12) return std::nan("");
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace

Pose opwForward(const OpwParameters& p, const JointVector& q) {
  std::array<double, 6> t{};
  for (int i = 0; i < 6; ++i) t[i] = p.sign_corrections[i] * q[i] - p.offsets[i];
  // The wrist centre: the planar two-link arm (c2, then the forearm of length k tilted by psi3)
  // in the plane of axis 1, shifted by a1, b and lifted by c1.
  const double psi3 = std::atan2(p.a2, p.c3);
  const double k = std::hypot(p.a2, p.c3);
  const double cx1 = p.c2 * std::sin(t[1]) + k * std::sin(t[1] + t[2] + psi3) + p.a1;
  const double cz1 = p.c2 * std::cos(t[1]) + k * std::cos(t[1] + t[2] + psi3);
  const Eigen::Vector3d C_base(cx1 * std::cos(t[0]) - p.b * std::sin(t[0]),
                               cx1 * std::sin(t[0]) + p.b * std::cos(t[0]), cz1 + p.c1);
  const Eigen::Matrix3d R_base_arm = rotZ(t[0]) * rotY(t[1] + t[2]);
  const Eigen::Matrix3d R_arm_flange = rotZ(t[3]) * rotY(t[4]) * rotZ(t[5]);
  Pose T_base_flange = Pose::Identity();
  T_base_flange.linear() = R_base_arm * R_arm_flange;
  T_base_flange.translation() = C_base + p.c4 * T_base_flange.linear().col(2);
  return T_base_flange;
}

std::vector<JointVector> opwInverse(const OpwParameters& p, const Pose& T_base_flange) {
  const Eigen::Matrix3d R = T_base_flange.linear();
  const Eigen::Vector3d C = T_base_flange.translation() - p.c4 * R.col(2);  // wrist centre

  // Axes 1-3 position the wrist centre: two shoulder sides, each with elbow up and down.
  std::vector<std::array<double, 3>> arms;
  const double radial_2 = C.x() * C.x() + C.y() * C.y() - p.b * p.b;
  if (radial_2 < 0.0) return {};
  const double nx1 = std::sqrt(radial_2) - p.a1;
  const double dz = C.z() - p.c1;
  const double kappa_2 = p.a2 * p.a2 + p.c3 * p.c3;
  const double kappa = std::sqrt(kappa_2);
  const double psi3 = std::atan2(p.a2, p.c3);
  const double heading = std::atan2(C.y(), C.x());
  const double front_reach = nx1 + p.a1;  // horizontal distance from axis 1, front side
  const double t1_front = heading - std::atan2(p.b, front_reach);
  const double t1_back = heading + std::atan2(p.b, front_reach) - kPi;
  // Front: axis 2 sits between axis 1 and the wrist, nx1 away horizontally; back: the wrist is
  // behind axis 1, nx1 + 2 a1 from axis 2.
  for (const bool front : {true, false}) {
    const double nx = front ? nx1 : nx1 + 2.0 * p.a1;
    const double s_2 = nx * nx + dz * dz;
    const double s = std::sqrt(s_2);
    const double shoulder = acosClamped((s_2 + p.c2 * p.c2 - kappa_2) / (2.0 * s * p.c2));
    const double elbow = acosClamped((s_2 - p.c2 * p.c2 - kappa_2) / (2.0 * p.c2 * kappa));
    if (std::isnan(shoulder) || std::isnan(elbow)) continue;
    const double towards = std::atan2(nx, dz);
    if (front) {
      arms.push_back({t1_front, towards - shoulder, elbow - psi3});
      arms.push_back({t1_front, towards + shoulder, -elbow - psi3});
    } else {
      arms.push_back({t1_back, -shoulder - towards, elbow - psi3});
      arms.push_back({t1_back, shoulder - towards, -elbow - psi3});
    }
  }

  // Axes 4-6 turn the flange: R_arm_flange = Rz(t4) Ry(t5) Rz(t6), two wrist flips.
  std::vector<JointVector> out;
  for (const auto& arm : arms) {
    const Eigen::Matrix3d M = (rotZ(arm[0]) * rotY(arm[1] + arm[2])).transpose() * R;
    // Axis 5 from the flange's z axis, axis 4 from its heading (0 where the wrist is straight
    // and only t4 + t6 is fixed), then axis 6 from what is left: taking t6 from the remaining
    // rotation rather than from M's third row keeps it exact when axis 5 is nearly straight
    // and that row is all rounding noise.
    const double s5 = std::hypot(M(0, 2), M(1, 2));
    const double t5 = std::atan2(s5, M(2, 2));
    const double t4 = s5 < 1e-12 ? 0.0 : std::atan2(M(1, 2), M(0, 2));
    std::vector<std::array<double, 3>> wrists;
    for (const bool flip : {false, true}) {
      if (flip && s5 < 1e-12) break;
      const double w4 = flip ? t4 + kPi : t4;
      const double w5 = flip ? -t5 : t5;
      const Eigen::Matrix3d rest = (rotZ(w4) * rotY(w5)).transpose() * M;
      wrists.push_back({w4, w5, std::atan2(rest(1, 0), rest(0, 0))});
    }
    for (const auto& wrist : wrists) {
      const std::array<double, 6> t{arm[0], arm[1], arm[2], wrist[0], wrist[1], wrist[2]};
      JointVector q(6);
      for (int i = 0; i < 6; ++i) q[i] = wrapToPi((t[i] + p.offsets[i]) * p.sign_corrections[i]);
      out.push_back(q);
    }
  }
  return out;
}

}  // namespace cellmap::robot
