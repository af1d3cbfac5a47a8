#pragma once
/// Resolution areas: the shapes that ask for fine voxels (the paper's section 3.2), behind one
/// small interface, each with the octree depth it asks for.
#include <Eigen/Geometry>
#include <memory>
#include <vector>

namespace cellmap::multimap {

using AlignedBox = Eigen::AlignedBox3d;

/// A closed set in world coordinates (m) that can answer the two questions the Multimap asks.
class Shape {
 public:
  virtual ~Shape() = default;
  /// Whether the closed axis-aligned box [min, max] and the closed shape share a point.
  [[nodiscard]] virtual bool intersectsBox(const Eigen::Vector3d& min,
                                           const Eigen::Vector3d& max) const = 0;
  /// Whether p lies in the closed shape.
  [[nodiscard]] virtual bool contains(const Eigen::Vector3d& p) const = 0;
  /// An axis-aligned box containing the shape (used to skip areas far from a node).
  [[nodiscard]] virtual AlignedBox aabb() const = 0;
};

/// Squared distance from the segment [a, b] to the closed box [min, max]; exact: the convex,
/// piecewise-quadratic distance along the segment is minimized piece by piece.
[[nodiscard]] double segmentBoxDistanceSquared(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                               const Eigen::Vector3d& min,
                                               const Eigen::Vector3d& max);

/// Squared distance from p to the segment [a, b].
[[nodiscard]] double pointSegmentDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b);

/// A segment with a radius: a cylinder with hemispherical ends (the paper's resolution area).
class Capsule final : public Shape {
 public:
  Capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius_m);
  [[nodiscard]] bool intersectsBox(const Eigen::Vector3d& min,
                                   const Eigen::Vector3d& max) const override;
  [[nodiscard]] bool contains(const Eigen::Vector3d& p) const override;
  [[nodiscard]] AlignedBox aabb() const override;

  [[nodiscard]] const Eigen::Vector3d& a() const { return a_; }
  [[nodiscard]] const Eigen::Vector3d& b() const { return b_; }
  [[nodiscard]] double radius() const { return radius_m_; }

 private:
  Eigen::Vector3d a_, b_;
  double radius_m_;
};

/// A ball.
class Sphere final : public Shape {
 public:
  Sphere(const Eigen::Vector3d& center, double radius_m);
  [[nodiscard]] bool intersectsBox(const Eigen::Vector3d& min,
                                   const Eigen::Vector3d& max) const override;
  [[nodiscard]] bool contains(const Eigen::Vector3d& p) const override;
  [[nodiscard]] AlignedBox aabb() const override;

 private:
  Eigen::Vector3d center_;
  double radius_m_;
};

/// A box of half extents h (m) in its own frame, placed by T_world_box; the box test is the
/// separating axis test (15 axes).
/// Whether the closed box at `center` with orientation R (columns: its axes in the world) and
/// half edge lengths `half` shares a point with the closed axis-aligned box [min, max] (the
/// separating axis test).
[[nodiscard]] bool orientedBoxIntersectsBox(const Eigen::Matrix3d& R, const Eigen::Vector3d& center,
                                            const Eigen::Vector3d& half, const Eigen::Vector3d& min,
                                            const Eigen::Vector3d& max);

class OrientedBox final : public Shape {
 public:
  OrientedBox(const Eigen::Isometry3d& T_world_box, const Eigen::Vector3d& half_extents_m);
  [[nodiscard]] bool intersectsBox(const Eigen::Vector3d& min,
                                   const Eigen::Vector3d& max) const override;
  [[nodiscard]] bool contains(const Eigen::Vector3d& p) const override;
  [[nodiscard]] AlignedBox aabb() const override;

 private:
  Eigen::Isometry3d T_world_box_;
  Eigen::Isometry3d T_box_world_;
  Eigen::Vector3d half_extents_m_;
};

/// A resolution area: a shape and the octree depth it asks for inside (nodes of smaller depth that
/// it accepts are expanded, so its leaves are at this depth or the source's own).
struct Area {
  std::shared_ptr<const Shape> shape;
  int depth = 16;
};

/// How an area accepts a node.
enum class AreaTest {
  Intersects,  ///< the node's closed cube intersects the area (default; guarantees the tube)
  Center,      ///< the node's centre lies inside the area (the paper's point test)
};

/// Whether `area` accepts the node cube [min, max] under `test`.
[[nodiscard]] inline bool accepts(const Area& area, AreaTest test, const Eigen::Vector3d& min,
                                  const Eigen::Vector3d& max) {
  return test == AreaTest::Intersects ? area.shape->intersectsBox(min, max)
                                      : area.shape->contains(0.5 * (min + max));
}

}  // namespace cellmap::multimap
