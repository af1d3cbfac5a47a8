// The shapes' box tests against brute force on random boxes and shapes.
#include <gtest/gtest.h>

#include <random>

#include "stages/multimap/area.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::multimap {
namespace {

using Eigen::Vector3d;

Vector3d randomVector(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  return {u(rng), u(rng), u(rng)};
}

double pointBoxDistance2(const Vector3d& p, const Vector3d& min, const Vector3d& max) {
  return (p - p.cwiseMax(min).cwiseMin(max)).squaredNorm();
}

TEST(SegmentBoxDistance, MatchesDenseSamplingOfTheSegment) {
  std::mt19937 rng(cellmap::test::kSeed);
  for (int trial = 0; trial < 2000; ++trial) {
    const Vector3d min = randomVector(rng, -1.0, 1.0);
    const Vector3d max = min + randomVector(rng, 0.0, 1.0);
    const Vector3d a = randomVector(rng, -2.0, 2.0);
    const Vector3d b = trial % 10 == 0 ? a : randomVector(rng, -2.0, 2.0);
    const double exact = segmentBoxDistanceSquared(a, b, min, max);
    double sampled = std::numeric_limits<double>::infinity();
    constexpr int kSamples = 4000;
    for (int i = 0; i <= kSamples; ++i) {
      sampled = std::min(sampled, pointBoxDistance2(a + (b - a) * i / kSamples, min, max));
    }
    // The exact minimum is never above a sample, and samples get within one step of it.
    ASSERT_LE(exact, sampled + 1e-12) << trial;
    const double step = (b - a).norm() / kSamples;
    ASSERT_LE(std::sqrt(sampled) - std::sqrt(exact), step + 1e-9) << trial;
  }
}

TEST(Capsule, BoxTestAgreesWithTheDistanceAndSampledPoints) {
  std::mt19937 rng(cellmap::test::kSeed + 1);
  int hits = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vector3d min = randomVector(rng, -1.0, 1.0);
    const Vector3d max = min + randomVector(rng, 0.01, 0.5);
    const Capsule c(randomVector(rng, -1.5, 1.5), randomVector(rng, -1.5, 1.5),
                    std::uniform_real_distribution<double>(0.01, 0.6)(rng));
    const bool exact = c.intersectsBox(min, max);
    hits += exact;
    // A sampled point of the box inside the capsule proves an intersection.
    bool found = false;
    for (int i = 0; i < 400 && !found; ++i) {
      std::uniform_real_distribution<double> u(0.0, 1.0);
      const Vector3d p = min + (max - min).cwiseProduct(Vector3d(u(rng), u(rng), u(rng)));
      found = c.contains(p);
    }
    if (found) {
      ASSERT_TRUE(exact) << trial;
    }
    // Touching is closed: grown by a hair the capsule must intersect, shrunk it need not.
    const double d = std::sqrt(segmentBoxDistanceSquared(c.a(), c.b(), min, max));
    EXPECT_TRUE(Capsule(c.a(), c.b(), d + 1e-9).intersectsBox(min, max));
    if (d > 1e-6) {
      EXPECT_FALSE(Capsule(c.a(), c.b(), d - 1e-6).intersectsBox(min, max));
    }
    EXPECT_TRUE(c.aabb().contains(c.a()) && c.aabb().contains(c.b()));
  }
  EXPECT_GT(hits, 200);
  EXPECT_LT(hits, 1800);
}

TEST(Capsule, ExactWhereSlabClampingWouldBeWrong) {
  // A diagonal segment passing a box corner: the closest point is inside the segment, not at an
  // end, and clamping each end to the box overestimates the distance.
  const Vector3d min(0, 0, 0), max(1, 1, 1);
  const Vector3d a(2, 0.5, -1), b(2, 0.5, 3);  // parallel to z, 1 away from the x = 1 face
  EXPECT_NEAR(segmentBoxDistanceSquared(a, b, min, max), 1.0, 1e-12);
  const Vector3d c(1.5, -1, 0.5), d(3, 0.5, 0.5);  // passes the edge x = 1, y = 0
  // Closest point of the line x - y = 2.5 to the edge (1, 0): distance 1.5 / sqrt 2.
  EXPECT_NEAR(segmentBoxDistanceSquared(c, d, min, max), 1.125, 1e-12);
  EXPECT_TRUE(Capsule(c, d, 1.0607).intersectsBox(min, max));
  EXPECT_FALSE(Capsule(c, d, 1.0606).intersectsBox(min, max));
}

TEST(Sphere, BoxTestIsTheClosedDistance) {
  const Sphere s(Vector3d(2, 2, 0.5), 1.0);
  EXPECT_FALSE(s.intersectsBox(Vector3d(0, 0, 0), Vector3d(1, 1, 1)));  // corner at sqrt 2
  EXPECT_TRUE(Sphere(Vector3d(2, 2, 0.5), std::sqrt(2.0) + 1e-12)
                  .intersectsBox(Vector3d(0, 0, 0), Vector3d(1, 1, 1)));
  EXPECT_TRUE(Sphere(Vector3d(2, 0.5, 0.5), 1.0)
                  .intersectsBox(Vector3d(0, 0, 0), Vector3d(1, 1, 1)));  // touches
  EXPECT_TRUE(s.contains(Vector3d(2, 2, 1.5)));
  EXPECT_FALSE(s.contains(Vector3d(2, 2, 1.51)));
}

TEST(OrientedBox, SeparatingAxesAgreeWithSampling) {
  std::mt19937 rng(cellmap::test::kSeed + 2);
  int hits = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Vector3d min = randomVector(rng, -1.0, 1.0);
    const Vector3d max = min + randomVector(rng, 0.05, 0.6);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    std::srand(static_cast<unsigned>(trial));  // UnitRandom draws from std::rand
    T.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    T.translation() = 0.5 * (min + max) + randomVector(rng, -0.8, 0.8);
    const Vector3d h = randomVector(rng, 0.05, 0.5);
    const OrientedBox obb(T, h);
    const bool exact = obb.intersectsBox(min, max);
    hits += exact;
    // Points of the OBB (a grid in its frame) inside the AABB prove an intersection; an
    // intersection must show up as points once the AABB is grown a little.
    auto sampledHit = [&](double grow) {
      constexpr int kGrid = 12;
      for (int i = 0; i <= kGrid; ++i)
        for (int j = 0; j <= kGrid; ++j)
          for (int k = 0; k <= kGrid; ++k) {
            const Vector3d q = (Vector3d(i, j, k) * 2.0 / kGrid - Vector3d::Ones()).cwiseProduct(h);
            const Vector3d p = T * q;
            if ((p.array() >= min.array() - grow).all() && (p.array() <= max.array() + grow).all())
              return true;
          }
      return false;
    };
    if (sampledHit(0.0)) {
      ASSERT_TRUE(exact) << trial;
    }
    if (exact) {
      ASSERT_TRUE(sampledHit(0.15)) << trial;
    }
    EXPECT_TRUE(obb.aabb().contains(T.translation()));
  }
  EXPECT_GT(hits, 100);
  EXPECT_LT(hits, 900);
}

TEST(OrientedBox, ContainsUsesItsOwnFrame) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(M_PI / 4, Vector3d::UnitZ()));
  T.pretranslate(Vector3d(1, 0, 0));
  const OrientedBox obb(T, Vector3d(1, 0.1, 0.1));
  EXPECT_TRUE(obb.contains(Vector3d(1.5, 0.5, 0)));
  EXPECT_FALSE(obb.contains(Vector3d(1.5, -0.5, 0)));
  // A thin diagonal box passes between the cubes' corners only if the axis test is complete.
  EXPECT_FALSE(obb.intersectsBox(Vector3d(1.3, -0.9, -0.1), Vector3d(1.9, -0.3, 0.1)));
  EXPECT_TRUE(obb.intersectsBox(Vector3d(1.3, 0.2, -0.1), Vector3d(1.9, 0.8, 0.1)));
}

}  // namespace
}  // namespace cellmap::multimap
