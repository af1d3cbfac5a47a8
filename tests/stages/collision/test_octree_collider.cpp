// Our octree engine on small synthetic trees: the cube tests against independent ones, the
// verdicts against FCL's for thousands of random shapes of every kind, the batch against single
// queries, what both do with unknown space and thresholds, and the clearance against brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pipeline/core/error.hpp"
#include "stages/collision/convex_overlap.hpp"
#include "stages/collision/fcl_reference.hpp"
#include "stages/collision/octree_collider.hpp"
#include "stages/multimap/area.hpp"
#include "stages/multimap/multimap.hpp"
#include "tests/stages/collision/collision_test_shapes.hpp"
#include "tests/stages/collision/collision_verdicts.hpp"
#include "tests/stages/multimap/multimap_test_trees.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::collision {
namespace {

Shape at(Geometry g, const Eigen::Vector3d& p) {
  Shape s{std::move(g), Eigen::Isometry3d::Identity()};
  s.pose.translation() = p;
  return s;
}

ConvexHull hullOfBox(const Eigen::Vector3d& size) {
  ConvexHull h;
  for (int i = 0; i < 8; ++i)
    h.vertices.emplace_back((i & 1 ? 0.5 : -0.5) * size.x(), (i & 2 ? 0.5 : -0.5) * size.y(),
                            (i & 4 ? 0.5 : -0.5) * size.z());
  // Two triangles per face, counter-clockwise seen from outside.
  h.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return h;
}

TEST(CollisionShapes, GeneratedHullsFaceOutward) {
  std::mt19937 rng(cellmap::test::kSeed);
  for (int i = 0; i < 50; ++i) {
    const ConvexHull h = test::randomHull(rng, 0.1);
    for (const auto& t : h.triangles) {
      const Eigen::Vector3d &a = h.vertices[t[0]], &b = h.vertices[t[1]], &c = h.vertices[t[2]];
      const Eigen::Vector3d n = (b - a).cross(c - a);
      for (const auto& v : h.vertices) EXPECT_LE(n.dot(v - a), 1e-12) << "not convex/outward";
      EXPECT_GT(n.dot((a + b + c) / 3.0), 0.0);
    }
  }
}

// The cube tests against independent implementations: the Multimap's oriented box (15-axis SAT)
// for boxes, the box as a 12-triangle hull, and dense point sampling for capsules.
TEST(CubeTests, AgreeWithIndependentTests) {
  std::mt19937 rng(cellmap::test::kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d cube_min(u(rng) * 0.05, u(rng) * 0.05, u(rng) * 0.05);
    const Eigen::Vector3d cube_max =
        cube_min + Eigen::Vector3d::Constant(0.02 + 0.03 * (u(rng) + 1));
    Shape box = test::randomShape(rng, Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.08, 0.05);
    const Eigen::Vector3d size(0.01 + 0.04 * std::abs(u(rng)), 0.01 + 0.04 * std::abs(u(rng)),
                               0.01 + 0.04 * std::abs(u(rng)));
    box.geometry = Box{size};
    const bool ours = intersectsCube(place(box), cube_min, cube_max);
    const multimap::OrientedBox reference(box.pose, 0.5 * size);
    EXPECT_EQ(ours, reference.intersectsBox(cube_min, cube_max)) << i;
    Shape hull = box;
    hull.geometry = hullOfBox(size);
    EXPECT_EQ(ours, intersectsCube(place(hull), cube_min, cube_max)) << i;
    hits += ours;

    // A capsule: sampled densely along its segment, the nearest sample bounds the distance.
    const Capsule c{0.005 + 0.01 * std::abs(u(rng)), 0.08 * std::abs(u(rng))};
    Shape capsule = box;
    capsule.geometry = c;
    const PlacedShape p = place(capsule);
    double d = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 2000; ++k) {
      const Eigen::Vector3d q = p.a + (p.b - p.a) * (k / 2000.0);
      d = std::min(d, ((cube_min - q).cwiseMax(q - cube_max).cwiseMax(0.0)).norm());
    }
    const double step = (p.b - p.a).norm() / 2000.0;
    if (d > c.radius + step) {
      EXPECT_FALSE(intersectsCube(p, cube_min, cube_max)) << i;
    }
    if (d < c.radius) {
      EXPECT_TRUE(intersectsCube(p, cube_min, cube_max)) << i;
    }
  }
  EXPECT_GT(hits, 400);
  EXPECT_LT(hits, 3600);
}

// Hulls: the capsules, GJK and the separating axis test behind intersectsCube against the
// separating axis test alone, on cubes from a tenth to ten times the hull's size around it, and
// on cubes touching a hull vertex exactly; GJK itself is checked against the same reference and
// must decide nearly every cube on its own.
TEST(CubeTests, HullTestsAgreeWithSeparatingAxes) {
  std::mt19937 rng(cellmap::test::kSeed + 7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0, gjk_decided = 0, gjk_calls = 0;
  for (int i = 0; i < 20000; ++i) {
    Shape hull = test::randomShape(rng, Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.05, 0.1);
    hull.geometry = test::randomHull(rng, 0.05 + 0.1 * std::abs(u(rng)));
    const PreparedGeometry prepared = prepare(hull.geometry);
    const PlacedShape p = place(prepared, hull.pose);
    const double edge = 0.01 * std::pow(100.0, 0.5 * (u(rng) + 1));
    Eigen::Vector3d cube_min;
    if (i % 4 == 0) {  // a cube touching a vertex from outside along one world axis
      const Eigen::Vector3d v = hull.pose * prepared.vertices[rng() % prepared.vertices.size()];
      const int axis = static_cast<int>(rng() % 3);
      cube_min = v - Eigen::Vector3d::Constant(0.5 * edge) +
                 Eigen::Vector3d::Constant(0.2 * edge * u(rng));
      cube_min[axis] = v[axis];
    } else {
      cube_min =
          Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.12 - Eigen::Vector3d::Constant(0.5 * edge);
    }
    const Eigen::Vector3d cube_max = cube_min + Eigen::Vector3d::Constant(edge);
    const bool reference =
        intersectsCubeBySeparatingAxes(place(prepared, hull.pose), cube_min, cube_max);
    ASSERT_EQ(intersectsCube(p, cube_min, cube_max), reference) << i;
    hits += reference;

    OrientedBoxInFrame cube;
    cube.axes = hull.pose.linear().transpose();
    cube.center = cube.axes * (0.5 * (cube_min + cube_max) - hull.pose.translation());
    cube.half = Eigen::Vector3d::Constant(0.5 * edge);
    const Overlap gjk = gjkOverlap(prepared.vertex_matrix, cube);
    ++gjk_calls;
    if (gjk == Overlap::Undecided) continue;
    ++gjk_decided;
    ASSERT_EQ(gjk == Overlap::Intersecting, reference) << i;
  }
  EXPECT_GT(hits, 4000);
  EXPECT_LT(hits, 16000);
  // Undecided only where a cube touches a vertex (a quarter of them) or nearly so.
  EXPECT_GT(gjk_decided, gjk_calls * 7 / 10);
}

// The bounds prepare() gives a hull: the bounding capsule holds every vertex, the inscribed one
// lies inside every face plane, and neither is trivial for a long prism.
TEST(CubeTests, HullCapsulesBoundAndFitInside) {
  std::mt19937 rng(cellmap::test::kSeed + 8);
  for (int i = 0; i < 200; ++i) {
    const ConvexHull hull = test::randomHull(rng, 0.05 + 0.2 * (i % 10) / 10.0);
    const PreparedGeometry p = prepare(hull);
    for (const auto& v : p.vertices)
      EXPECT_LE(multimap::pointSegmentDistanceSquared(v, p.outer.a, p.outer.b),
                p.outer.radius_m * p.outer.radius_m * (1 + 1e-9))
          << i;
    ASSERT_GT(p.inner.radius_m, 0.0) << i;
    for (const auto& t : hull.triangles) {
      const Eigen::Vector3d& a = hull.vertices[t[0]];
      const Eigen::Vector3d n =
          (hull.vertices[t[1]] - a).cross(hull.vertices[t[2]] - a).normalized();
      for (const Eigen::Vector3d& end : {p.inner.a, p.inner.b})
        EXPECT_LE(n.dot(end - a) + p.inner.radius_m, 1e-12) << i;
    }
  }
  const PreparedGeometry prism = prepare(hullOfBox(Eigen::Vector3d(0.1, 0.1, 0.6)));
  EXPECT_NEAR(prism.inner.radius_m, 0.05, 1e-12);
  EXPECT_NEAR((prism.inner.b - prism.inner.a).norm(), 0.5, 1e-9);
  EXPECT_NEAR((prism.outer.b - prism.outer.a).norm(), 0.6, 1e-6);
}

// Random trees (holes of unknown space, pruned blocks, varied log-odds) and random shapes of
// every kind around their occupied voxels: identical verdicts to FCL, and every reported voxel
// is a real obstacle that touches the shape.
TEST(OctreeCollider, SameVerdictsAsFclOnRandomTrees) {
  std::mt19937 rng(cellmap::test::kSeed);
  std::size_t queries = 0, collisions = 0;
  for (int t = 0; t < 12; ++t) {
    const auto tree = multimap::test::randomTree(rng, t % 2 == 0);
    const auto anchors = test::occupiedCenters(*tree);
    if (anchors.empty()) continue;
    const double res = tree->getResolution();
    const auto shapes = test::shapesNear(rng, anchors, 500, 3.0 * res, 3.0 * res);
    const test::VerdictComparison c = test::compareWithFcl(*tree, shapes);
    EXPECT_EQ(c.disagreements, 0u) << "tree " << t << ": " << c.first_disagreement;
    EXPECT_EQ(c.bad_voxels, 0u) << "tree " << t;
    queries += c.queries;
    collisions += c.collisions;
  }
  EXPECT_GE(queries, 5000u);
  // Not a trivial mix: many collide, many do not.
  EXPECT_GT(collisions, queries / 5);
  EXPECT_LT(collisions, queries * 4 / 5);
}

// One robot state: the shared descent gives the verdict of the shapes one by one.
TEST(OctreeCollider, BatchAgreesWithSingleQueries) {
  std::mt19937 rng(cellmap::test::kSeed + 1);
  const auto tree = multimap::test::randomTree(rng, true);
  const auto anchors = test::occupiedCenters(*tree);
  ASSERT_FALSE(anchors.empty());
  const OctreeCollider collider(*tree);
  const double res = tree->getResolution();
  int colliding_states = 0;
  for (int state = 0; state < 300; ++state) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(1, 70)(rng);  // > 64 too
    const auto shapes = test::shapesNear(rng, anchors, n, 0.5 * res, 15.0 * res);
    int first = -1;
    for (std::size_t i = 0; i < shapes.size() && first < 0; ++i)
      if (collider.collides(shapes[i]).collides) first = static_cast<int>(i);
    const CollisionResult batch = collider.collides(shapes);
    ASSERT_EQ(batch.collides, first >= 0) << state;
    if (batch.collides) {
      ++colliding_states;
      EXPECT_EQ(batch.shape_index, first);  // the shapes are tried in order
    }
  }
  EXPECT_GT(colliding_states, 30);
  EXPECT_LT(colliding_states, 270);
}

// Unknown space is free for FCL and for us; a Multimap with `unknown: occupied` makes it an
// obstacle for both.
TEST(OctreeCollider, UnknownSpaceIsFreeAsInFcl) {
  octomap::OcTree tree(0.1);
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), true);
  tree.updateNode(octomap::point3d(1.05f, 0.05f, 0.05f), false);
  const OctreeCollider collider(tree);
  const FclOctree fcl(tree);
  const Shape in_unknown = at(Sphere{0.04}, {0.55, 0.55, 0.55});
  const Shape in_free = at(Sphere{0.04}, {1.05, 0.05, 0.05});
  const Shape on_obstacle = at(Capsule{0.01, 0.3}, {0.05, 0.05, 0.2});
  EXPECT_FALSE(collider.collides(in_unknown).collides);
  EXPECT_FALSE(fcl.collides(in_unknown));
  EXPECT_FALSE(collider.collides(in_free).collides);
  EXPECT_FALSE(fcl.collides(in_free));
  // A state wholly in unknown space ends in the shared part of the descent.
  const Shape also_in_unknown = at(Capsule{0.02, 0.1}, {0.6, 0.6, 0.6});
  EXPECT_FALSE(collider.collides(std::vector<Shape>{in_unknown, also_in_unknown}).collides);
  EXPECT_FALSE(fcl.collides(also_in_unknown));
  EXPECT_TRUE(collider.collides(std::vector<Shape>{in_unknown, in_free, on_obstacle}).collides);
  EXPECT_EQ(collider.collides(std::vector<Shape>{in_unknown, in_free, on_obstacle}).shape_index, 2);
  const CollisionResult hit = collider.collides(on_obstacle);
  EXPECT_TRUE(hit.collides);
  EXPECT_TRUE(fcl.collides(on_obstacle));
  EXPECT_EQ(hit.shape_index, 0);
  EXPECT_NEAR(hit.voxel.size_m, 0.1, 1e-9);
  EXPECT_TRUE(hit.voxel.center.isApprox(Eigen::Vector3d(0.05, 0.05, 0.05), 1e-6));

  // The whole tree cut at depth 10 (1 node of 102.4 m), unknown space made occupied.
  const multimap::Multimap cut =
      multimap::build(tree, std::vector<multimap::Area>{}, 10, multimap::AreaTest::Intersects,
                      multimap::UnknownPolicy::Occupied);
  const OctreeCollider cut_collider(*cut.tree);
  const FclOctree cut_fcl(*cut.tree);
  EXPECT_TRUE(cut_collider.collides(in_unknown).collides);
  EXPECT_TRUE(cut_fcl.collides(in_unknown));
}

// FCL opens an inner node only when its log-odds is > 0 as well as >= the occupancy threshold:
// with a threshold below 0.5 an occupied leaf under an inner node in [threshold, 0] is missed,
// by FCL and (to give its verdicts) by us; octomap calls that leaf occupied.
TEST(OctreeCollider, FollowsFclsFreeThresholdForInnerNodes) {
  octomap::OcTree tree(0.1);
  tree.setOccupancyThres(0.4);
  octomap::OcTreeNode* leaf = tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), false);
  ASSERT_TRUE(tree.isNodeOccupied(leaf));  // logodds(0.4) >= logodds(0.4)
  const Shape s = at(Sphere{0.02}, {0.05, 0.05, 0.05});
  EXPECT_FALSE(FclOctree(tree).collides(s));
  EXPECT_FALSE(OctreeCollider(tree).collides(s).collides);
  // A leaf with a positive value is found by both.
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), true);
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), true);
  EXPECT_TRUE(FclOctree(tree).collides(s));
  EXPECT_TRUE(OctreeCollider(tree).collides(s).collides);
}

TEST(OctreeCollider, EmptyTreeCollidesWithNothing) {
  const octomap::OcTree tree(0.05);
  const Shape s = at(Sphere{1.0}, {0, 0, 0});
  EXPECT_FALSE(OctreeCollider(tree).collides(s).collides);
  EXPECT_FALSE(FclOctree(tree).collides(s));
  EXPECT_FALSE(OctreeCollider(tree).clearance(s).found);
}

// Shapes whose bounding box misses the box around every obstacle (bounded by 16-voxel cubes, here
// [0, 1.6]^3) are free without a cube test;
// one touching the only obstacle's outer face (closed cubes) still collides, as in FCL.
TEST(OctreeCollider, ShapesFarFromEveryObstacleTestNoCube) {
  octomap::OcTree tree(0.1);
  const octomap::point3d voxel(0.45f, 0.45f, 0.45f);  // the leaf [0.4, 0.5]^3
  tree.updateNode(voxel, true);
  tree.updateNode(octomap::point3d(-0.55f, 0.45f, 0.45f), false);  // free space elsewhere
  tree.updateInnerOccupancy();
  const OctreeCollider collider(tree);
  const CollisionResult far = collider.collides(at(Capsule{0.05, 0.2}, {0.45, 0.45, 2.0}));
  EXPECT_FALSE(far.collides);
  EXPECT_EQ(far.boxes_tested, 0u);
  const Shape touching = at(Sphere{0.1}, {0.45, 0.45, 0.6});  // reaches z = 0.5 exactly
  const CollisionResult hit = collider.collides(touching);
  EXPECT_TRUE(hit.collides);
  EXPECT_EQ(hit.collides, FclOctree(tree).collides(FclShape(touching)));
  EXPECT_NEAR(hit.voxel.center.z(), 0.45, 1e-9);
}

// Clearance by branch and bound against the minimum over every occupied leaf.
TEST(OctreeCollider, ClearanceMatchesBruteForce) {
  std::mt19937 rng(cellmap::test::kSeed + 2);
  int found = 0, limited = 0;
  for (int t = 0; t < 6; ++t) {
    const auto tree = multimap::test::randomTree(rng, t % 2 == 1);
    const auto anchors = test::occupiedCenters(*tree);
    if (anchors.empty()) continue;
    const OctreeCollider collider(*tree);
    const double res = tree->getResolution();
    std::vector<Shape> shapes;
    for (const auto& s : test::shapesNear(rng, anchors, 600, 2.0 * res, 15.0 * res)) {
      if (std::holds_alternative<Sphere>(s.geometry) || std::holds_alternative<Capsule>(s.geometry))
        shapes.push_back(s);
    }
    for (const auto& s : shapes) {
      const PlacedShape p = place(s);
      double brute = std::numeric_limits<double>::infinity();
      for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
        if (!tree->isNodeOccupied(*it)) continue;
        const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
        const Eigen::Vector3d h = Eigen::Vector3d::Constant(it.getSize() / 2);
        const double d2 = multimap::segmentBoxDistanceSquared(p.a, p.b, c - h, c + h);
        brute = std::min(brute, std::max(0.0, std::sqrt(d2) - p.radius_m));
      }
      const ClearanceResult r = collider.clearance(s);
      ASSERT_TRUE(r.found);
      EXPECT_NEAR(r.distance_m, brute, 1e-9);
      EXPECT_EQ(r.distance_m == 0.0, collider.collides(s).collides);
      const double h = r.voxel.size_m / 2;
      const double d2 = multimap::segmentBoxDistanceSquared(p.a, p.b, r.voxel.center.array() - h,
                                                            r.voxel.center.array() + h);
      EXPECT_NEAR(std::max(0.0, std::sqrt(d2) - p.radius_m), r.distance_m, 1e-9);
      found += r.distance_m > 0.0;
      // A max distance below the answer finds nothing; above it, the same answer.
      if (r.distance_m > 0.0) {
        EXPECT_FALSE(collider.clearance(s, 0.5 * r.distance_m).found);
        const ClearanceResult within = collider.clearance(s, 2.0 * r.distance_m);
        EXPECT_TRUE(within.found);
        EXPECT_NEAR(within.distance_m, brute, 1e-9);
        EXPECT_LE(within.boxes_tested, r.boxes_tested + 8);
        ++limited;
      }
    }
  }
  EXPECT_GT(found, 200);
  EXPECT_GT(limited, 200);
}

// Boxes and hulls: the branch and bound against GJK's distance to every occupied leaf, against
// points spread over the shape's faces (their nearest leaf bounds the distance from above, and
// from below within their spacing), and zero exactly when the shape collides.
TEST(OctreeCollider, ClearanceOfBoxesAndHullsMatchesBruteForce) {
  std::mt19937 rng(cellmap::test::kSeed + 3);
  int found = 0;
  for (int t = 0; t < 4; ++t) {
    const auto tree = multimap::test::randomTree(rng, t % 2 == 1);
    const auto anchors = test::occupiedCenters(*tree);
    if (anchors.empty()) continue;
    const OctreeCollider collider(*tree);
    const double res = tree->getResolution();
    std::vector<Eigen::Vector3d> leaf_min, leaf_max;
    for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
      if (!tree->isNodeOccupied(*it)) continue;
      const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
      leaf_min.push_back(c.array() - it.getSize() / 2);
      leaf_max.push_back(c.array() + it.getSize() / 2);
    }
    int tested = 0;
    for (Shape s : test::shapesNear(rng, anchors, 400, 2.0 * res, 15.0 * res)) {
      // Every other box as a hull of its corners.
      if (std::holds_alternative<Box>(s.geometry) && tested % 2 == 0)
        s.geometry = hullOfBox(std::get<Box>(s.geometry).size);
      if (std::holds_alternative<Sphere>(s.geometry) || std::holds_alternative<Capsule>(s.geometry))
        continue;
      if (++tested > 40) break;
      const PreparedGeometry g = prepare(s.geometry);
      double brute = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < leaf_min.size(); ++i) {
        OrientedBoxInFrame cube;
        cube.axes = s.pose.linear().transpose();
        cube.center = cube.axes * (0.5 * (leaf_min[i] + leaf_max[i]) - s.pose.translation());
        cube.half = 0.5 * (leaf_max[i] - leaf_min[i]);
        brute = std::min(brute, gjkDistance(g.vertex_matrix, cube));
      }
      // Points on the faces, about a twelfth of the shape apart.
      double sampled = std::numeric_limits<double>::infinity(), spacing = 0.0;
      const auto faces = std::holds_alternative<ConvexHull>(s.geometry)
                             ? std::get<ConvexHull>(s.geometry)
                             : hullOfBox(std::get<Box>(s.geometry).size);
      for (const auto& f : faces.triangles) {
        const Eigen::Vector3d &a = faces.vertices[f[0]], &b = faces.vertices[f[1]],
                              &c = faces.vertices[f[2]];
        spacing =
            std::max(spacing, std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}) / 12);
        for (int i = 0; i <= 12; ++i)
          for (int j = 0; i + j <= 12; ++j) {
            const Eigen::Vector3d q = s.pose * (a + (b - a) * (i / 12.0) + (c - a) * (j / 12.0));
            for (std::size_t k = 0; k < leaf_min.size(); ++k)
              sampled = std::min(sampled,
                                 (leaf_min[k] - q).cwiseMax(q - leaf_max[k]).cwiseMax(0.0).norm());
          }
      }
      const ClearanceResult r = collider.clearance(s);
      ASSERT_TRUE(r.found);
      EXPECT_NEAR(r.distance_m, brute, 1e-9);
      EXPECT_LE(r.distance_m, sampled + 1e-9);
      EXPECT_GE(r.distance_m, sampled - spacing);
      EXPECT_EQ(r.distance_m == 0.0, collider.collides(s).collides) << r.distance_m;
      found += r.distance_m > 0.0;
    }
  }
  EXPECT_GT(found, 50);
}

}  // namespace
}  // namespace cellmap::collision
