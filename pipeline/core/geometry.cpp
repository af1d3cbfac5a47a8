#include "pipeline/core/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "pipeline/core/error.hpp"

namespace cellmap {

Pose makePose(const Eigen::Vector3d& position, const Eigen::Vector4d& q_xyzw) {
  if (!position.allFinite() || !q_xyzw.allFinite()) throw Error("pose has a non-finite value");
  const double n = q_xyzw.norm();
  if (n < 1e-9) throw Error("quaternion has zero length");
  const Eigen::Quaterniond q(q_xyzw[3] / n, q_xyzw[0] / n, q_xyzw[1] / n, q_xyzw[2] / n);
  Pose T = Pose::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = position;
  return T;
}

Eigen::Vector4d quaternionXYZW(const Pose& T) {
  Eigen::Quaterniond q(T.rotation());
  if (q.w() < 0) q.coeffs() *= -1.0;
  return {q.x(), q.y(), q.z(), q.w()};
}

double rotationAngle(const Pose& a, const Pose& b) {
  const Eigen::AngleAxisd d(a.rotation().transpose() * b.rotation());
  return std::abs(d.angle());
}

double translationDistance(const Pose& a, const Pose& b) {
  return (a.translation() - b.translation()).norm();
}

Pose interpolate(const Pose& a, const Pose& b, double s) {
  const Eigen::Quaterniond qa(a.rotation());
  const Eigen::Quaterniond qb(b.rotation());
  Pose T = Pose::Identity();
  T.linear() = qa.slerp(s, qb).toRotationMatrix();
  T.translation() = (1.0 - s) * a.translation() + s * b.translation();
  return T;
}

Trajectory::Trajectory(std::vector<StampedPose> poses) : poses_(std::move(poses)) {
  if (poses_.empty()) throw Error("trajectory has no poses");
  for (std::size_t i = 1; i < poses_.size(); ++i) {
    if (!(poses_[i].t > poses_[i - 1].t)) {
      std::ostringstream msg;
      msg << "pose stamps must increase strictly: pose " << i << " at t=" << poses_[i].t
          << " follows t=" << poses_[i - 1].t;
      throw Error(msg.str());
    }
  }
}

bool Trajectory::covers(double t) const {
  return !poses_.empty() && t >= poses_.front().t && t <= poses_.back().t;
}

Pose Trajectory::at(double t) const {
  if (!covers(t)) {
    std::ostringstream msg;
    msg.precision(9);
    msg << "time " << t << " s lies outside the pose log";
    if (!poses_.empty()) msg << " [" << poses_.front().t << ", " << poses_.back().t << "] s";
    msg << "; poses are interpolated, never extrapolated";
    throw Error(msg.str());
  }
  const auto it = std::lower_bound(poses_.begin(), poses_.end(), t,
                                   [](const StampedPose& p, double v) { return p.t < v; });
  if (it->t == t) return it->T;
  const auto& b = *it;
  const auto& a = *(it - 1);
  return interpolate(a.T, b.T, (t - a.t) / (b.t - a.t));
}

namespace {
std::string fixedDecimals(double v, int decimals) {
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;  // no "-0.000"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
}  // namespace

std::string tumText(const std::vector<StampedPose>& poses, const std::string& comment,
                    int time_decimals) {
  std::string out = "# " + comment + "\n# t x y z qx qy qz qw\n";
  for (const auto& p : poses) {
    const Eigen::Vector3d t = p.T.translation();
    const Eigen::Vector4d q = quaternionXYZW(p.T);
    out += fixedDecimals(p.t, time_decimals);
    for (int i = 0; i < 3; ++i) out += " " + fixedDecimals(t[i], 9);
    for (int i = 0; i < 4; ++i) out += " " + fixedDecimals(q[i], 9);
    out += "\n";
  }
  return out;
}

}  // namespace cellmap
