#include "stages/multimap/area.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace cellmap::multimap {

namespace {

// Squared distance from p to the closed box.
double pointBoxDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& min,
                               const Eigen::Vector3d& max) {
  double d2 = 0.0;
  for (int j = 0; j < 3; ++j) {
    const double e = std::max({0.0, min[j] - p[j], p[j] - max[j]});
    d2 += e * e;
  }
  return d2;
}

}  // namespace

double pointSegmentDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).squaredNorm();
}

double segmentBoxDistanceSquared(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  // f(t) = dist²(a + t·d, box) is a sum of per-axis terms, each zero inside the slab and a
  // quadratic outside; between the parameters where the segment crosses a slab plane every axis
  // keeps its regime, so f is one convex quadratic there: minimize it on each piece exactly.
  const Eigen::Vector3d d = b - a;
  std::array<double, 8> ts{};
  std::size_t n = 0;
  ts[n++] = 0.0;
  ts[n++] = 1.0;
  for (int j = 0; j < 3; ++j) {
    if (d[j] == 0.0) continue;
    for (const double plane : {min[j], max[j]}) {
      const double t = (plane - a[j]) / d[j];
      if (t > 0.0 && t < 1.0) ts[n++] = t;
    }
  }
  for (std::size_t i = 1; i < n; ++i) {  // insertion sort of at most 8 values
    for (std::size_t j = i; j > 0 && ts[j - 1] > ts[j]; --j) std::swap(ts[j - 1], ts[j]);
  }
  auto f = [&](double t) { return pointBoxDistanceSquared(a + t * d, min, max); };
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) best = std::min(best, f(ts[i]));
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double t0 = ts[i], t1 = ts[i + 1];
    if (t1 <= t0) continue;
    const Eigen::Vector3d mid = a + 0.5 * (t0 + t1) * d;
    double A = 0.0, B = 0.0;  // f(t) = A t² + B t + C on this piece
    for (int j = 0; j < 3; ++j) {
      double off;  // the slab plane this axis is outside of, if any
      if (mid[j] < min[j]) {
        off = min[j];
      } else if (mid[j] > max[j]) {
        off = max[j];
      } else {
        continue;
      }
      A += d[j] * d[j];
      B += -2.0 * d[j] * (off - a[j]);
    }
    if (A > 0.0) {
      const double t = -B / (2.0 * A);
      if (t > t0 && t < t1) best = std::min(best, f(t));
    }
  }
  return best;
}

Capsule::Capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius_m)
    : a_(a), b_(b), radius_m_(radius_m) {}

bool Capsule::intersectsBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max) const {
  return segmentBoxDistanceSquared(a_, b_, min, max) <= radius_m_ * radius_m_;
}

bool Capsule::contains(const Eigen::Vector3d& p) const {
  return pointSegmentDistanceSquared(p, a_, b_) <= radius_m_ * radius_m_;
}

AlignedBox Capsule::aabb() const {
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(radius_m_);
  return {a_.cwiseMin(b_) - r, a_.cwiseMax(b_) + r};
}

Sphere::Sphere(const Eigen::Vector3d& center, double radius_m)
    : center_(center), radius_m_(radius_m) {}

bool Sphere::intersectsBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max) const {
  return pointBoxDistanceSquared(center_, min, max) <= radius_m_ * radius_m_;
}

bool Sphere::contains(const Eigen::Vector3d& p) const {
  return (p - center_).squaredNorm() <= radius_m_ * radius_m_;
}

AlignedBox Sphere::aabb() const {
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(radius_m_);
  return {center_ - r, center_ + r};
}

OrientedBox::OrientedBox(const Eigen::Isometry3d& T_world_box,
                         const Eigen::Vector3d& half_extents_m)
    : T_world_box_(T_world_box),
      T_box_world_(T_world_box.inverse()),
      half_extents_m_(half_extents_m) {}

bool orientedBoxIntersectsBox(const Eigen::Matrix3d& R, const Eigen::Vector3d& center,
                              const Eigen::Vector3d& half, const Eigen::Vector3d& min,
                              const Eigen::Vector3d& max) {
  // Separating axis test: two closed convex boxes are disjoint iff their projections onto one of
  // the 3 + 3 face normals or the 9 edge-pair cross products are separated by a positive gap.
  const Eigen::Vector3d c_box = 0.5 * (min + max);
  const Eigen::Vector3d h_box = 0.5 * (max - min);
  const Eigen::Vector3d t = center - c_box;
  auto separated = [&](const Eigen::Vector3d& axis) {
    const double r_aabb = h_box.dot(axis.cwiseAbs());
    const double r_obb = half.dot((R.transpose() * axis).cwiseAbs());
    return std::abs(t.dot(axis)) > r_aabb + r_obb;
  };
  for (int i = 0; i < 3; ++i) {
    if (separated(Eigen::Vector3d::Unit(i))) return false;
    if (separated(R.col(i))) return false;
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(i).cross(R.col(j));
      // Parallel edges give no new axis: the face normals already cover that case.
      if (axis.squaredNorm() < 1e-18) continue;
      if (separated(axis)) return false;
    }
  }
  return true;
}

bool OrientedBox::intersectsBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max) const {
  return orientedBoxIntersectsBox(T_world_box_.linear(), T_world_box_.translation(),
                                  half_extents_m_, min, max);
}

bool OrientedBox::contains(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = T_box_world_ * p;
  return (q.cwiseAbs().array() <= half_extents_m_.array()).all();
}

AlignedBox OrientedBox::aabb() const {
  const Eigen::Vector3d e = T_world_box_.linear().cwiseAbs() * half_extents_m_;
  const Eigen::Vector3d c = T_world_box_.translation();
  return {c - e, c + e};
}

}  // namespace cellmap::multimap
