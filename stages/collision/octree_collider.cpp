#include "stages/collision/octree_collider.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <type_traits>
#include <utility>

#include "pipeline/core/error.hpp"
#include "stages/collision/convex_overlap.hpp"
#include "stages/multimap/area.hpp"

namespace cellmap::collision {

namespace {

// How far the cubes are grown: the contact tolerance and 1e-12 m more, so that a shape exactly at
// the tolerance collides whatever the rounding of coordinates up to some hundred metres.
constexpr double kGrowM = kContactToleranceM + 1e-12;

double pointCubeDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& min,
                                const Eigen::Vector3d& max) {
  const Eigen::Vector3d e = (min - p).cwiseMax(p - max).cwiseMax(0.0);
  return e.squaredNorm();
}

bool aabbOverlap(const PlacedShape& s, const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  return (s.aabb_min.array() <= max.array()).all() && (min.array() <= s.aabb_max.array()).all();
}

// Appends v unless it is parallel (or anti-parallel) to one already there, to rounding, or
// degenerate.
void addDistinctDirection(std::vector<Eigen::Vector3d>& directions, const Eigen::Vector3d& v) {
  if (!(v.squaredNorm() > 1e-30)) return;
  for (const auto& d : directions) {
    if (d.cross(v).squaredNorm() <= 1e-24 * d.squaredNorm() * v.squaredNorm()) return;
  }
  directions.push_back(v);
}

PlacedShape placeSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
  PlacedShape s;
  s.a = a;
  s.b = b;
  s.radius_m = radius;
  s.aabb_min = a.cwiseMin(b).array() - radius;
  s.aabb_max = a.cwiseMax(b).array() + radius;
  return s;
}

// Whether the segment [a, b] swept by `radius` meets the closed cube [min, max]. The cube's centre
// decides most cubes: beyond the radius plus the cube's circumscribed ball, no; within the radius
// plus its inscribed ball, yes; the rest by the exact segment-box distance.
bool segmentBallMeetsCube(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                          const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  const Eigen::Vector3d center = 0.5 * (min + max);
  const double half = 0.5 * (max.x() - min.x());
  const double c2 = multimap::pointSegmentDistanceSquared(center, a, b);
  const double outer = radius + half * std::sqrt(3.0), inner = radius + half;
  if (c2 > outer * outer) return false;
  if (c2 <= inner * inner) return true;
  const double d2 = a == b ? pointCubeDistanceSquared(a, min, max)
                           : multimap::segmentBoxDistanceSquared(a, b, min, max);
  return d2 <= radius * radius;
}

// The capsule about axis u through c (unit) that holds every vertex: the vertices' extent along
// u, the largest distance from the axis as radius, the ends pulled in as far as the round caps
// still hold every vertex.
SegmentBall boundingCapsule(const std::vector<Eigen::Vector3d>& vertices, const Eigen::Vector3d& c,
                            const Eigen::Vector3d& u) {
  double t_min = std::numeric_limits<double>::infinity(), t_max = -t_min, radius = 0.0;
  for (const auto& v : vertices) {
    const double t = (v - c).dot(u);
    t_min = std::min(t_min, t);
    t_max = std::max(t_max, t);
    radius = std::max(radius, ((v - c) - t * u).norm());
  }
  radius *= 1.0 + 1e-12;
  double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& v : vertices) {
    const double t = (v - c).dot(u);
    const double rho = ((v - c) - t * u).norm();
    const double reach = std::sqrt(std::max(0.0, radius * radius - rho * rho));
    lo = std::max(lo, t - reach);  // the upper end may not come nearer than this
    hi = std::min(hi, t + reach);  // the lower end may not come nearer than this
  }
  // Ends at [hi, lo] hold every vertex when hi <= lo; else keep the full extent.
  if (hi <= lo) {
    t_min = std::max(t_min, hi);
    t_max = std::min(t_max, lo);
  }
  return {c + t_min * u, c + t_max * u, radius};
}

// The capsule about axis u through c that every face plane leaves inside: its radius the distance
// from c to the nearest face plane, its segment the part of the axis where that radius still
// fits. Radius 0 when c is not inside.
SegmentBall inscribedCapsule(const std::vector<Eigen::Vector3d>& normals,
                             const std::vector<double>& offsets, const Eigen::Vector3d& c,
                             const Eigen::Vector3d& u) {
  double radius = std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < normals.size(); ++f)
    radius = std::min(radius, offsets[f] - normals[f].dot(c));
  if (!(radius > 0.0) || !std::isfinite(radius)) return {c, c, 0.0};
  double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t f = 0; f < normals.size(); ++f) {
    const double k = normals[f].dot(u);
    const double slack = std::max(0.0, offsets[f] - normals[f].dot(c) - radius);
    if (k > 1e-12) hi = std::min(hi, slack / k);
    if (k < -1e-12) lo = std::max(lo, slack / k);
  }
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {c, c, 0.0};  // no closed hull
  return {c + lo * u, c + hi * u, radius};
}

double capsuleVolume(const SegmentBall& s) {
  return s.radius_m * s.radius_m * ((s.b - s.a).norm() + 4.0 / 3.0 * s.radius_m);
}

// A hull's bounding box and its tightest bounding and largest inscribed capsules about one of
// its principal axes.
void prepareHullBounds(PreparedGeometry& p, const ConvexHull& hull) {
  Eigen::Vector3d lo = p.vertices.front(), hi = lo, c = Eigen::Vector3d::Zero();
  for (const auto& v : p.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
    c += v;
  }
  c /= static_cast<double>(p.vertices.size());
  p.box_center = 0.5 * (lo + hi);
  p.box_half = 0.5 * (hi - lo);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& v : p.vertices) covariance += (v - c) * (v - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> offsets;
  for (const auto& t : hull.triangles) {
    const Eigen::Vector3d &v0 = p.vertices[t[0]], &v1 = p.vertices[t[1]], &v2 = p.vertices[t[2]];
    const Eigen::Vector3d n = (v1 - v0).cross(v2 - v0);
    if (!(n.squaredNorm() > 1e-30)) continue;
    normals.push_back(n.normalized());
    offsets.push_back(normals.back().dot(v0));
  }
  double best_outer = std::numeric_limits<double>::infinity(), best_inner = -1.0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d u = eigen.eigenvectors().col(k).normalized();
    const SegmentBall outer = boundingCapsule(p.vertices, c, u);
    if (capsuleVolume(outer) < best_outer) {
      best_outer = capsuleVolume(outer);
      p.outer = outer;
    }
    const SegmentBall inner = inscribedCapsule(normals, offsets, c, u);
    if (capsuleVolume(inner) > best_inner) {
      best_inner = capsuleVolume(inner);
      p.inner = inner;
    }
  }
}

}  // namespace

PreparedGeometry prepare(const Geometry& geometry) {
  PreparedGeometry p;
  p.geometry = geometry;
  if (const auto* box = std::get_if<Box>(&geometry)) {
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d sign(i & 1 ? 0.5 : -0.5, i & 2 ? 0.5 : -0.5, i & 4 ? 0.5 : -0.5);
      p.vertices.push_back(sign.cwiseProduct(box->size));
    }
    for (int j = 0; j < 3; ++j) {
      p.normals.push_back(Eigen::Vector3d::Unit(j));
      p.edges.push_back(Eigen::Vector3d::Unit(j));
    }
    p.vertex_matrix.resize(3, 8);
    for (int i = 0; i < 8; ++i) p.vertex_matrix.col(i) = p.vertices[static_cast<std::size_t>(i)];
  } else if (const auto* hull = std::get_if<ConvexHull>(&geometry)) {
    p.vertices = hull->vertices;
    // Each edge with the normals of its triangles: an edge between two coplanar triangles (a
    // polygon split into triangles) is no edge of the polyhedron and adds no axis.
    std::map<std::pair<int, int>, std::vector<Eigen::Vector3d>> edge_normals;
    for (const auto& t : hull->triangles) {
      const Eigen::Vector3d &v0 = p.vertices[t[0]], &v1 = p.vertices[t[1]], &v2 = p.vertices[t[2]];
      const Eigen::Vector3d n = (v1 - v0).cross(v2 - v0);
      addDistinctDirection(p.normals, n);
      for (int i = 0; i < 3; ++i) {
        const int a = t[i], b = t[(i + 1) % 3];
        edge_normals[{std::min(a, b), std::max(a, b)}].push_back(n);
      }
    }
    for (const auto& [edge, normals] : edge_normals) {
      const bool flat = normals.size() == 2 &&
                        normals[0].cross(normals[1]).squaredNorm() <=
                            1e-24 * normals[0].squaredNorm() * normals[1].squaredNorm() &&
                        normals[0].dot(normals[1]) > 0.0;
      if (!flat) addDistinctDirection(p.edges, p.vertices[edge.second] - p.vertices[edge.first]);
    }
    p.vertex_matrix.resize(3, static_cast<Eigen::Index>(p.vertices.size()));
    for (std::size_t i = 0; i < p.vertices.size(); ++i)
      p.vertex_matrix.col(static_cast<Eigen::Index>(i)) = p.vertices[i];
    prepareHullBounds(p, *hull);
  }
  return p;
}

PlacedShape place(const PreparedGeometry& geometry, const Eigen::Isometry3d& T) {
  if (const auto* sphere = std::get_if<Sphere>(&geometry.geometry))
    return placeSegment(T.translation(), T.translation(), sphere->radius);
  if (const auto* capsule = std::get_if<Capsule>(&geometry.geometry)) {
    return placeSegment(T * Eigen::Vector3d(0, 0, -0.5 * capsule->length),
                        T * Eigen::Vector3d(0, 0, 0.5 * capsule->length), capsule->radius);
  }
  PlacedShape s;
  s.R_world_shape = T.linear();
  s.t_world_shape = T.translation();
  if (const auto* box = std::get_if<Box>(&geometry.geometry)) {
    s.kind = PlacedShape::Kind::Box;
    s.prepared = &geometry;
    s.half = 0.5 * box->size;
    const Eigen::Vector3d extent = s.R_world_shape.cwiseAbs() * s.half;
    s.aabb_min = s.t_world_shape - extent;
    s.aabb_max = s.t_world_shape + extent;
    return s;
  }
  s.kind = PlacedShape::Kind::Polytope;
  s.prepared = &geometry;
  // The bounding box: the hull's own box turned, cut by the bounding capsule's box (both hold it).
  const Eigen::Vector3d center = T * geometry.box_center;
  const Eigen::Vector3d extent = s.R_world_shape.cwiseAbs() * geometry.box_half;
  s.outer = {T * geometry.outer.a, T * geometry.outer.b, geometry.outer.radius_m};
  s.inner = {T * geometry.inner.a, T * geometry.inner.b, geometry.inner.radius_m};
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(s.outer.radius_m);
  s.aabb_min = (center - extent).cwiseMax(s.outer.a.cwiseMin(s.outer.b) - r);
  s.aabb_max = (center + extent).cwiseMin(s.outer.a.cwiseMax(s.outer.b) + r);
  return s;
}

PlacedShape place(const Shape& shape) {
  auto prepared = std::make_shared<const PreparedGeometry>(prepare(shape.geometry));
  PlacedShape s = place(*prepared, shape.pose);
  if (s.kind != PlacedShape::Kind::Segment) s.owned = std::move(prepared);
  return s;
}

namespace {

// The separating axes of a placed polytope: its face normals and its edge directions crossed with
// the world axes, each with the polytope's projection interval.
void makeAxes(const PlacedShape& s) {
  const PreparedGeometry& g = *s.prepared;
  s.vertices.resize(3, static_cast<Eigen::Index>(g.vertices.size()));
  for (std::size_t i = 0; i < g.vertices.size(); ++i)
    s.vertices.col(static_cast<Eigen::Index>(i)) =
        s.R_world_shape * g.vertices[i] + s.t_world_shape;
  s.vertex_min = s.vertices.rowwise().minCoeff();
  s.vertex_max = s.vertices.rowwise().maxCoeff();
  s.axes.resize(3, static_cast<Eigen::Index>(g.normals.size() + 3 * g.edges.size()));
  Eigen::Index k = 0;
  for (const auto& n : g.normals) s.axes.col(k++) = s.R_world_shape * n;
  for (const auto& e : g.edges) {
    const Eigen::Vector3d w = s.R_world_shape * e;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d axis = w.cross(Eigen::Vector3d::Unit(j));
      if (axis.squaredNorm() > 1e-30 * w.squaredNorm()) s.axes.col(k++) = axis;  // not along j
    }
  }
  s.axes.conservativeResize(3, k);
  s.abs_axes = s.axes.cwiseAbs();
  // The intervals are made axis by axis when first tested (NaN until then): a separating axis
  // found early spares the rest.
  s.axis_min.setConstant(k, std::numeric_limits<double>::quiet_NaN());
  s.axis_max.resize(k);
  s.axes_ready = true;
}

Voxel voxelOf(const Eigen::Vector3d& min, const Eigen::Vector3d& max, int depth) {
  return {0.5 * (min + max), max.x() - min.x(), depth};
}

// Child i's cube, as FCL's computeChildBV makes it (bit 0: x, bit 1: y, bit 2: z upper half), so
// both engines test the very same boxes.
void childCube(const Eigen::Vector3d& min, const Eigen::Vector3d& max, unsigned i,
               Eigen::Vector3d& child_min, Eigen::Vector3d& child_max) {
  for (int j = 0; j < 3; ++j) {
    const double mid = (min[j] + max[j]) * 0.5;
    if (i & (1u << j)) {
      child_min[j] = mid;
      child_max[j] = max[j];
    } else {
      child_min[j] = min[j];
      child_max[j] = mid;
    }
  }
}

// The cube [min, max] in a placed box's or hull's own frame.
OrientedBoxInFrame cubeInShapeFrame(const PlacedShape& s, const Eigen::Vector3d& min,
                                    const Eigen::Vector3d& max) {
  OrientedBoxInFrame cube;
  cube.axes = s.R_world_shape.transpose();
  cube.center = cube.axes * (0.5 * (min + max) - s.t_world_shape);
  cube.half = 0.5 * (max - min);
  return cube;
}

double segmentBallCubeDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                               const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  const double d2 = a == b ? pointCubeDistanceSquared(a, min, max)
                           : multimap::segmentBoxDistanceSquared(a, b, min, max);
  return std::max(0.0, std::sqrt(d2) - radius);
}

// The distance from the shape to the cube: exact for spheres and capsules; for boxes and hulls
// exact (GJK, from below, within 1e-9 m) where `exact`, else a lower bound — from the bounding
// capsule (hull) or ball (box) — that is enough to order and skip inner nodes.
double cubeDistance(const PlacedShape& s, const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                    bool exact) {
  switch (s.kind) {
    case PlacedShape::Kind::Segment:
      return segmentBallCubeDistance(s.a, s.b, s.radius_m, min, max);
    case PlacedShape::Kind::Polytope:
      if (!exact) return segmentBallCubeDistance(s.outer.a, s.outer.b, s.outer.radius_m, min, max);
      break;
    case PlacedShape::Kind::Box:
      if (!exact)
        return segmentBallCubeDistance(s.t_world_shape, s.t_world_shape, s.half.norm(), min, max);
      break;
  }
  return gjkDistance(s.prepared->vertex_matrix, cubeInShapeFrame(s, min, max));
}

}  // namespace

bool intersectsCubeBySeparatingAxes(const PlacedShape& s, const Eigen::Vector3d& min,
                                    const Eigen::Vector3d& max) {
  if (!aabbOverlap(s, min, max)) return false;
  if (!s.axes_ready) makeAxes(s);
  // The world axes (the placed bounding box may be looser than the vertices' one).
  if ((s.vertex_min.array() > max.array()).any() || (min.array() > s.vertex_max.array()).any())
    return false;
  const Eigen::Vector3d center = 0.5 * (min + max);
  const Eigen::Vector3d half = 0.5 * (max - min);
  for (Eigen::Index k = 0; k < s.axes.cols(); ++k) {
    if (std::isnan(s.axis_min[k])) {
      const auto projections = s.axes.col(k).transpose() * s.vertices;
      s.axis_min[k] = projections.minCoeff();
      s.axis_max[k] = projections.maxCoeff();
    }
    const double c = s.axes.col(k).dot(center);
    const double r = s.abs_axes.col(k).dot(half);
    if (c + r < s.axis_min[k] || c - r > s.axis_max[k]) return false;
  }
  return true;
}

bool intersectsCube(const PlacedShape& s, const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  if (!aabbOverlap(s, min, max)) return false;
  // A cube holding the shape's bounding box holds the shape (the large cubes near the root).
  if ((min.array() <= s.aabb_min.array()).all() && (s.aabb_max.array() <= max.array()).all())
    return true;
  switch (s.kind) {
    case PlacedShape::Kind::Segment:
      return segmentBallMeetsCube(s.a, s.b, s.radius_m, min, max);
    case PlacedShape::Kind::Box:
      return multimap::orientedBoxIntersectsBox(s.R_world_shape, s.t_world_shape, s.half, min, max);
    case PlacedShape::Kind::Polytope:
      break;
  }
  if (!segmentBallMeetsCube(s.outer.a, s.outer.b, s.outer.radius_m, min, max)) return false;
  if (s.inner.radius_m > 0.0 &&
      segmentBallMeetsCube(s.inner.a, s.inner.b, s.inner.radius_m, min, max))
    return true;
  // GJK in the hull's frame, where the cube is an oriented box.
  switch (gjkOverlap(s.prepared->vertex_matrix, cubeInShapeFrame(s, min, max))) {
    case Overlap::Disjoint:
      return false;
    case Overlap::Intersecting:
      return true;
    case Overlap::Undecided:
      break;
  }
  return intersectsCubeBySeparatingAxes(s, min, max);
}

namespace {

// Whether a shape may reach into an inner node's cube: only leaves decide a verdict, so an inner
// node needs a test that never says no wrongly, and an exact one only where it saves more than it
// costs. A box or hull against a cube at least as large as its bounding box: the bounding boxes'
// overlap (GJK between a hull and a cube that dwarfs it is all rounding); else the exact test.
bool mayMeetInnerCube(const PlacedShape& s, const Eigen::Vector3d& min,
                      const Eigen::Vector3d& max) {
  if (s.kind != PlacedShape::Kind::Segment &&
      max.x() - min.x() >= (s.aabb_max - s.aabb_min).maxCoeff())
    return aabbOverlap(s, min, max);
  return intersectsCube(s, min, max);
}

}  // namespace

struct OctreeCollider::Descent {
  const PlacedShape* shapes = nullptr;  // at most 64 of them, one bit each in a mask
  int offset = 0;                       // index of shapes[0] in the caller's list
  CollisionResult result;
};

OctreeCollider::OctreeCollider(const octomap::OcTree& tree)
    : tree_(tree),
      occupied_log_odds_(tree.getOccupancyThresLog()),
      free_log_odds_(0.0f),
      root_half_m_(static_cast<double>(1u << tree.getTreeDepth()) * tree.getResolution() / 2),
      obstacles_min_(Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity())),
      obstacles_max_(-obstacles_min_) {
  // The obstacles' bounds, from the nodes a descent would reach, down to 16 voxels across (a
  // few thousand nodes on a full map; their cubes bound what lies below them).
  if (tree_.getRoot() != nullptr)
    boundObstacles(tree_.getRoot(), Eigen::Vector3d::Constant(-root_half_m_),
                   Eigen::Vector3d::Constant(root_half_m_), 0,
                   std::max(0, static_cast<int>(tree.getTreeDepth()) - 4));
}

bool OctreeCollider::opened(const octomap::OcTreeNode* node, bool leaf) const {
  // FCL's rules (see the header): a leaf is an obstacle iff occupied; an inner node is opened iff
  // it is neither free nor uncertain.
  const float log_odds = node->getLogOdds();
  return log_odds >= occupied_log_odds_ && (leaf || log_odds > free_log_odds_);
}

void OctreeCollider::boundObstacles(const octomap::OcTreeNode* node, const Eigen::Vector3d& min,
                                    const Eigen::Vector3d& max, int depth, int max_depth) {
  const bool leaf = !tree_.nodeHasChildren(node);
  if (!opened(node, leaf)) return;
  if (leaf || depth == max_depth) {
    obstacles_min_ = obstacles_min_.cwiseMin(min);
    obstacles_max_ = obstacles_max_.cwiseMax(max);
    return;
  }
  Eigen::Vector3d child_min, child_max;
  for (unsigned i = 0; i < 8; ++i) {
    if (!tree_.nodeChildExists(node, i)) continue;
    childCube(min, max, i, child_min, child_max);
    boundObstacles(tree_.getNodeChild(node, i), child_min, child_max, depth + 1, max_depth);
  }
}

CollisionResult OctreeCollider::collides(const Shape& shape) const {
  return collides(std::vector<PlacedShape>{place(shape)});
}

CollisionResult OctreeCollider::collides(const std::vector<Shape>& shapes) const {
  std::vector<PlacedShape> placed;
  placed.reserve(shapes.size());
  for (const auto& s : shapes) placed.push_back(place(s));
  return collides(placed);
}

CollisionResult OctreeCollider::collides(const std::vector<PlacedShape>& shapes) const {
  CollisionResult result;
  const octomap::OcTreeNode* node = tree_.getRoot();
  if (node == nullptr || shapes.empty()) return result;
  // The shared part: down from the root while one child's cube holds every shape's bounding box
  // strictly inside (closed cubes: a box touching a face touches the neighbour too), where every
  // shape's cube test would pass; the occupancy rules still apply on the way.
  // The bounding boxes grown by the contact tolerance, as the cubes they are tested against.
  Eigen::Vector3d lo = shapes.front().aabb_min, hi = shapes.front().aabb_max;
  for (const auto& s : shapes) {
    lo = lo.cwiseMin(s.aabb_min);
    hi = hi.cwiseMax(s.aabb_max);
  }
  lo.array() -= kGrowM;
  hi.array() += kGrowM;
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-root_half_m_);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(root_half_m_);
  int depth = 0;
  while (tree_.nodeHasChildren(node) && node->getLogOdds() >= occupied_log_odds_ &&
         node->getLogOdds() > free_log_odds_) {
    unsigned child = 0;
    bool inside_one = true;
    for (int j = 0; j < 3; ++j) {
      const double mid = (min[j] + max[j]) * 0.5;
      if (lo[j] > mid) {
        child |= 1u << j;
      } else if (!(hi[j] < mid)) {
        inside_one = false;
      }
    }
    if (!inside_one) break;
    if (!tree_.nodeChildExists(node, child)) return result;  // all in unknown space
    Eigen::Vector3d child_min, child_max;
    childCube(min, max, child, child_min, child_max);
    node = tree_.getNodeChild(node, child);
    min = child_min;
    max = child_max;
    ++depth;
  }
  // Then each shape on its own, in the order given, from that node.
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    if ((shapes[k].aabb_min.array() - kGrowM > obstacles_max_.array()).any() ||
        (obstacles_min_.array() > shapes[k].aabb_max.array() + kGrowM).any())
      continue;  // nowhere near an obstacle
    Descent d;
    d.shapes = &shapes[k];
    d.offset = static_cast<int>(k);
    const bool hit = descend(d, node, min, max, depth, 1);
    result.boxes_tested += d.result.boxes_tested;
    if (hit) {
      d.result.boxes_tested = result.boxes_tested;
      return d.result;
    }
  }
  return result;
}

bool OctreeCollider::descend(Descent& d, const octomap::OcTreeNode* node,
                             const Eigen::Vector3d& min, const Eigen::Vector3d& max, int depth,
                             std::uint64_t active) const {
  const bool leaf = !tree_.nodeHasChildren(node);
  if (!opened(node, leaf)) return false;
  // The cube grown by the contact tolerance: a shape within it of the voxel collides.
  const Eigen::Vector3d grown_min = min.array() - kGrowM;
  const Eigen::Vector3d grown_max = max.array() + kGrowM;
  std::uint64_t touching = 0;
  for (std::uint64_t bits = active; bits != 0; bits &= bits - 1) {
    const int i = __builtin_ctzll(bits);
    ++d.result.boxes_tested;
    if (leaf ? intersectsCube(d.shapes[i], grown_min, grown_max)
             : mayMeetInnerCube(d.shapes[i], grown_min, grown_max))
      touching |= std::uint64_t{1} << i;
  }
  if (touching == 0) return false;
  if (leaf) {
    d.result.collides = true;
    d.result.shape_index = d.offset + __builtin_ctzll(touching);
    d.result.voxel = voxelOf(min, max, depth);
    return true;
  }
  Eigen::Vector3d child_min, child_max;
  for (unsigned i = 0; i < 8; ++i) {
    if (!tree_.nodeChildExists(node, i)) continue;
    childCube(min, max, i, child_min, child_max);
    if (descend(d, tree_.getNodeChild(node, i), child_min, child_max, depth + 1, touching))
      return true;
  }
  return false;
}

ClearanceResult OctreeCollider::clearance(const Shape& shape, double max_distance_m) const {
  return clearance(place(shape), max_distance_m);
}

void OctreeCollider::nearest(ClearanceResult& r, const PlacedShape& s,
                             const octomap::OcTreeNode* node, const Eigen::Vector3d& min,
                             const Eigen::Vector3d& max, int depth, double lower_bound_m) const {
  // The node is occupied (its log-odds, the maximum below it, reaches the threshold) and its cube
  // may hold something nearer than the best so far.
  if (!tree_.nodeHasChildren(node)) {
    r.found = true;
    r.distance_m = lower_bound_m;
    r.voxel = voxelOf(min, max, depth);
    // A distance at or below the contact tolerance means a collision. GJK's distance is a lower
    // bound within 1e-9 m: where the shape misses the grown cube, it lies farther than the
    // tolerance, and that is the better lower bound.
    if (lower_bound_m <= kContactToleranceM &&
        !intersectsCube(s, min.array() - kGrowM, max.array() + kGrowM))
      r.distance_m = kGrowM;
    return;
  }
  struct Child {
    double lower_bound;
    unsigned index;
    Eigen::Vector3d min, max;
  };
  std::array<Child, 8> children;
  std::size_t n = 0;
  for (unsigned i = 0; i < 8; ++i) {
    if (!tree_.nodeChildExists(node, i)) continue;
    const octomap::OcTreeNode* child = tree_.getNodeChild(node, i);
    if (child->getLogOdds() < occupied_log_odds_) continue;
    Child& c = children[n++];
    c.index = i;
    childCube(min, max, i, c.min, c.max);
    ++r.boxes_tested;
    c.lower_bound = cubeDistance(s, c.min, c.max, !tree_.nodeHasChildren(child));
  }
  for (std::size_t i = 1; i < n; ++i) {  // insertion sort of at most 8 (std::sort trips GCC 12)
    for (std::size_t j = i; j > 0 && children[j - 1].lower_bound > children[j].lower_bound; --j)
      std::swap(children[j - 1], children[j]);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const Child& c = children[k];
    const bool better = r.found ? c.lower_bound < r.distance_m : c.lower_bound <= r.distance_m;
    if (!better) break;  // sorted: the rest are no nearer
    nearest(r, s, tree_.getNodeChild(node, c.index), c.min, c.max, depth + 1, c.lower_bound);
  }
}

ClearanceResult OctreeCollider::clearance(const PlacedShape& shape, double max_distance_m) const {
  ClearanceResult r;
  r.distance_m = max_distance_m;
  const octomap::OcTreeNode* root = tree_.getRoot();
  if (root == nullptr) return r;
  const Eigen::Vector3d min = Eigen::Vector3d::Constant(-root_half_m_);
  const Eigen::Vector3d max = Eigen::Vector3d::Constant(root_half_m_);
  ++r.boxes_tested;
  const double lb = cubeDistance(shape, min, max, !tree_.nodeHasChildren(root));
  if (lb <= max_distance_m && root->getLogOdds() >= occupied_log_odds_)
    nearest(r, shape, root, min, max, 0, lb);
  if (!r.found) r.distance_m = std::numeric_limits<double>::infinity();
  return r;
}

}  // namespace cellmap::collision
