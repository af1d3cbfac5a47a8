#include "tests/stages/collision/collision_test_shapes.hpp"

#include <cmath>

namespace cellmap::collision::test {

namespace {

ConvexHull icosahedron() {
  const double p = (1.0 + std::sqrt(5.0)) / 2.0;
  ConvexHull h;
  h.vertices = {{-1, p, 0},  {1, p, 0},  {-1, -p, 0}, {1, -p, 0}, {0, -1, p},  {0, 1, p},
                {0, -1, -p}, {0, 1, -p}, {p, 0, -1},  {p, 0, 1},  {-p, 0, -1}, {-p, 0, 1}};
  h.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& v : h.vertices) v /= std::sqrt(1.0 + p * p);  // on the unit sphere
  return h;
}

ConvexHull prism(int sides) {
  ConvexHull h;
  for (int z = 0; z < 2; ++z) {
    for (int i = 0; i < sides; ++i) {
      const double a = 2.0 * M_PI * i / sides;
      h.vertices.emplace_back(std::cos(a), std::sin(a), z ? 1.0 : -1.0);
    }
  }
  for (int i = 1; i + 1 < sides; ++i) {
    h.triangles.push_back({0, i + 1, i});                      // bottom, facing -z
    h.triangles.push_back({sides, sides + i, sides + i + 1});  // top, facing +z
  }
  for (int i = 0; i < sides; ++i) {
    const int j = (i + 1) % sides;
    h.triangles.push_back({i, j, sides + j});
    h.triangles.push_back({i, sides + j, sides + i});
  }
  return h;
}

Eigen::Quaterniond randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized();
}

}  // namespace

ConvexHull randomHull(std::mt19937& rng, double size_m) {
  std::uniform_real_distribution<double> u(0.3, 1.0);
  ConvexHull h = std::uniform_int_distribution<int>(0, 1)(rng) == 0
                     ? icosahedron()
                     : prism(std::uniform_int_distribution<int>(3, 10)(rng));
  const Eigen::Vector3d scale = 0.5 * size_m * Eigen::Vector3d(u(rng), u(rng), u(rng));
  for (auto& v : h.vertices) v = v.cwiseProduct(scale);
  return h;
}

Shape randomShape(std::mt19937& rng, const Eigen::Vector3d& center, double size_m, Kinds kinds) {
  std::uniform_real_distribution<double> u(0.3, 1.5);
  const double s = size_m * u(rng);
  const int kind = kinds == Kinds::All ? std::uniform_int_distribution<int>(0, 3)(rng)
                                       : 1 + 2 * std::uniform_int_distribution<int>(0, 1)(rng);
  Shape shape;
  switch (kind) {
    case 0:
      shape.geometry = Sphere{0.5 * s};
      break;
    case 1:
      shape.geometry = Capsule{0.15 * s * u(rng), s * u(rng)};
      break;
    case 2:
      shape.geometry = Box{s * Eigen::Vector3d(u(rng), u(rng), u(rng)) / 1.5};
      break;
    default:
      shape.geometry = randomHull(rng, s);
  }
  shape.pose = Eigen::Isometry3d::Identity();
  shape.pose.linear() = randomRotation(rng).toRotationMatrix();
  shape.pose.translation() = center;
  return shape;
}

std::vector<Eigen::Vector3d> occupiedCenters(const octomap::OcTree& tree) {
  std::vector<Eigen::Vector3d> centers;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) centers.emplace_back(it.getX(), it.getY(), it.getZ());
  }
  return centers;
}

std::vector<Shape> shapesNear(std::mt19937& rng, const std::vector<Eigen::Vector3d>& anchors,
                              std::size_t n, double size_m, double spread_m, Kinds kinds) {
  std::uniform_int_distribution<std::size_t> pick(0, anchors.size() - 1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Shape> shapes;
  shapes.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d offset(u(rng), u(rng), u(rng));
    shapes.push_back(randomShape(rng, anchors[pick(rng)] + spread_m * offset, size_m, kinds));
  }
  return shapes;
}

std::vector<Shape> shapesInsideCapsule(std::mt19937& rng, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, double radius_m, std::size_t n,
                                       double size_m, Kinds kinds) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Shape> shapes;
  while (shapes.size() < n) {
    Shape s = randomShape(rng, a + u(rng) * (b - a), size_m, kinds);
    const double room = radius_m - boundingRadius(s);
    if (room < 0.0) continue;
    const Eigen::Vector3d direction = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    s.pose.translation() += room * u(rng) * direction;
    shapes.push_back(std::move(s));
  }
  return shapes;
}

double boundingRadius(const Shape& shape) {
  struct Radius {
    double operator()(const Sphere& s) const { return s.radius; }
    double operator()(const Capsule& c) const { return c.radius + 0.5 * c.length; }
    double operator()(const Box& b) const { return 0.5 * b.size.norm(); }
    double operator()(const ConvexHull& h) const {
      double r = 0.0;
      for (const auto& v : h.vertices) r = std::max(r, v.norm());
      return r;
    }
  };
  return std::visit(Radius{}, shape.geometry);
}

}  // namespace cellmap::collision::test
