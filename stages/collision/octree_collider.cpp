#include "stages/collision/octree_collider.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>

#include "pipeline/core/error.hpp"
#include "stages/multimap/area.hpp"

namespace cellmap::collision {

namespace {

constexpr int kMaxBatch = 64;  // shapes of one descent: one bit each

double pointCubeDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& min,
                                const Eigen::Vector3d& max) {
  const Eigen::Vector3d e = (min - p).cwiseMax(p - max).cwiseMax(0.0);
  return e.squaredNorm();
}

bool aabbOverlap(const PlacedShape& s, const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  return (s.aabb_min.array() <= max.array()).all() && (min.array() <= s.aabb_max.array()).all();
}

// Whether `v` is parallel (or anti-parallel) to an axis already in `axes`, to rounding.
bool hasParallel(const std::vector<PlacedShape::Axis>& axes, const Eigen::Vector3d& v) {
  for (const auto& a : axes) {
    if (a.direction.cross(v).squaredNorm() <= 1e-24 * a.direction.squaredNorm() * v.squaredNorm())
      return true;
  }
  return false;
}

// A polytope from its world vertices, face normals and edge directions: the face normals and the
// edge directions crossed with the world axes become separating axes, each with the polytope's
// projection interval; the world axes themselves are the bounding box.
void placePolytope(PlacedShape& s, const std::vector<Eigen::Vector3d>& vertices,
                   const std::vector<Eigen::Vector3d>& normals,
                   const std::vector<Eigen::Vector3d>& edges) {
  s.kind = PlacedShape::Kind::Polytope;
  s.aabb_min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  s.aabb_max = -s.aabb_min;
  for (const auto& v : vertices) {
    s.aabb_min = s.aabb_min.cwiseMin(v);
    s.aabb_max = s.aabb_max.cwiseMax(v);
  }
  const auto add = [&](const Eigen::Vector3d& direction) {
    const double n2 = direction.squaredNorm();
    if (!(n2 > 1e-30) || hasParallel(s.axes, direction)) return;
    PlacedShape::Axis axis{direction, direction.cwiseAbs(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
    for (const auto& v : vertices) {
      const double p = direction.dot(v);
      axis.min = std::min(axis.min, p);
      axis.max = std::max(axis.max, p);
    }
    s.axes.push_back(axis);
  };
  for (const auto& n : normals) add(n);
  std::vector<Eigen::Vector3d> unique_edges;
  for (const auto& e : edges) {
    const bool seen = std::any_of(unique_edges.begin(), unique_edges.end(), [&](const auto& u) {
      return u.cross(e).squaredNorm() <= 1e-24 * u.squaredNorm() * e.squaredNorm();
    });
    if (!seen && e.squaredNorm() > 1e-30) unique_edges.push_back(e);
  }
  for (const auto& e : unique_edges) {
    for (int j = 0; j < 3; ++j) add(e.cross(Eigen::Vector3d::Unit(j)));
  }
}

PlacedShape placeGeometry(const Sphere& g, const Eigen::Isometry3d& T) {
  PlacedShape s;
  s.a = s.b = T.translation();
  s.radius_m = g.radius;
  s.aabb_min = s.a.array() - g.radius;
  s.aabb_max = s.a.array() + g.radius;
  return s;
}

PlacedShape placeGeometry(const Capsule& g, const Eigen::Isometry3d& T) {
  PlacedShape s;
  s.a = T * Eigen::Vector3d(0, 0, -0.5 * g.length);
  s.b = T * Eigen::Vector3d(0, 0, 0.5 * g.length);
  s.radius_m = g.radius;
  s.aabb_min = s.a.cwiseMin(s.b).array() - g.radius;
  s.aabb_max = s.a.cwiseMax(s.b).array() + g.radius;
  return s;
}

PlacedShape placeGeometry(const Box& g, const Eigen::Isometry3d& T) {
  PlacedShape s;
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d sign(i & 1 ? 0.5 : -0.5, i & 2 ? 0.5 : -0.5, i & 4 ? 0.5 : -0.5);
    corners.push_back(T * sign.cwiseProduct(g.size));
  }
  const Eigen::Matrix3d R = T.linear();
  const std::vector<Eigen::Vector3d> axes{R.col(0), R.col(1), R.col(2)};
  placePolytope(s, corners, axes, axes);
  return s;
}

PlacedShape placeGeometry(const ConvexHull& g, const Eigen::Isometry3d& T) {
  PlacedShape s;
  std::vector<Eigen::Vector3d> vertices;
  vertices.reserve(g.vertices.size());
  for (const auto& v : g.vertices) vertices.push_back(T * v);
  std::vector<Eigen::Vector3d> normals, edges;
  for (const auto& t : g.triangles) {
    const Eigen::Vector3d &p0 = vertices[t[0]], &p1 = vertices[t[1]], &p2 = vertices[t[2]];
    normals.push_back((p1 - p0).cross(p2 - p0));
    edges.push_back(p1 - p0);
    edges.push_back(p2 - p1);
    edges.push_back(p0 - p2);
  }
  placePolytope(s, vertices, normals, edges);
  return s;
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

double cubeDistance(const PlacedShape& s, const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  const double d2 = s.a == s.b ? pointCubeDistanceSquared(s.a, min, max)
                               : multimap::segmentBoxDistanceSquared(s.a, s.b, min, max);
  return std::max(0.0, std::sqrt(d2) - s.radius_m);
}

}  // namespace

PlacedShape place(const Shape& shape) {
  return std::visit([&](const auto& g) { return placeGeometry(g, shape.pose); }, shape.geometry);
}

bool intersectsCube(const PlacedShape& s, const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  if (!aabbOverlap(s, min, max)) return false;
  if (s.kind == PlacedShape::Kind::Segment) {
    const double d2 = s.a == s.b ? pointCubeDistanceSquared(s.a, min, max)
                                 : multimap::segmentBoxDistanceSquared(s.a, s.b, min, max);
    return d2 <= s.radius_m * s.radius_m;
  }
  const Eigen::Vector3d center = 0.5 * (min + max);
  const Eigen::Vector3d half = 0.5 * (max - min);
  for (const auto& axis : s.axes) {
    const double c = axis.direction.dot(center);
    const double r = axis.abs_direction.dot(half);
    if (c + r < axis.min || c - r > axis.max) return false;
  }
  return true;
}

struct OctreeCollider::Descent {
  const PlacedShape* shapes = nullptr;  // at most kMaxBatch of them
  int offset = 0;                       // index of shapes[0] in the caller's list
  CollisionResult result;
};

OctreeCollider::OctreeCollider(const octomap::OcTree& tree)
    : tree_(tree),
      occupied_log_odds_(tree.getOccupancyThresLog()),
      free_log_odds_(0.0f),
      root_half_m_(static_cast<double>(1u << tree.getTreeDepth()) * tree.getResolution() / 2) {}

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
  CollisionResult total;
  const octomap::OcTreeNode* root = tree_.getRoot();
  if (root == nullptr) return total;
  const Eigen::Vector3d min = Eigen::Vector3d::Constant(-root_half_m_);
  const Eigen::Vector3d max = Eigen::Vector3d::Constant(root_half_m_);
  for (std::size_t first = 0; first < shapes.size(); first += kMaxBatch) {
    const std::size_t n = std::min<std::size_t>(kMaxBatch, shapes.size() - first);
    Descent d;
    d.shapes = shapes.data() + first;
    d.offset = static_cast<int>(first);
    const std::uint64_t all = n == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << n) - 1;
    const bool hit = descend(d, root, min, max, 0, all);
    total.boxes_tested += d.result.boxes_tested;
    if (hit) {
      d.result.boxes_tested = total.boxes_tested;
      return d.result;
    }
  }
  return total;
}

bool OctreeCollider::descend(Descent& d, const octomap::OcTreeNode* node,
                             const Eigen::Vector3d& min, const Eigen::Vector3d& max, int depth,
                             std::uint64_t active) const {
  // FCL's rules (see the header): a leaf is an obstacle iff occupied; an inner node is opened iff
  // it is neither free nor uncertain.
  const float log_odds = node->getLogOdds();
  const bool leaf = !tree_.nodeHasChildren(node);
  if (log_odds < occupied_log_odds_ || (!leaf && log_odds <= free_log_odds_)) return false;
  std::uint64_t touching = 0;
  for (std::uint64_t bits = active; bits != 0; bits &= bits - 1) {
    const int i = __builtin_ctzll(bits);
    ++d.result.boxes_tested;
    if (intersectsCube(d.shapes[i], min, max)) touching |= std::uint64_t{1} << i;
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
  if (!std::holds_alternative<Sphere>(shape.geometry) &&
      !std::holds_alternative<Capsule>(shape.geometry))
    throw Error("clearance: only spheres and capsules are supported, not boxes or hulls");
  ClearanceResult r;
  r.distance_m = max_distance_m;
  const octomap::OcTreeNode* root = tree_.getRoot();
  if (root == nullptr) return r;
  const PlacedShape s = place(shape);
  const Eigen::Vector3d min = Eigen::Vector3d::Constant(-root_half_m_);
  const Eigen::Vector3d max = Eigen::Vector3d::Constant(root_half_m_);
  ++r.boxes_tested;
  const double lb = cubeDistance(s, min, max);
  if (lb <= max_distance_m && root->getLogOdds() >= occupied_log_odds_)
    nearest(r, s, root, min, max, 0, lb);
  if (!r.found) r.distance_m = std::numeric_limits<double>::infinity();
  return r;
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
    if (tree_.getNodeChild(node, i)->getLogOdds() < occupied_log_odds_) continue;
    Child& c = children[n++];
    c.index = i;
    childCube(min, max, i, c.min, c.max);
    ++r.boxes_tested;
    c.lower_bound = cubeDistance(s, c.min, c.max);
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

}  // namespace cellmap::collision
