#include "stages/collision/convex_overlap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

namespace cellmap::collision {

namespace {

using Vec = Eigen::Vector3d;

// The point of the polytope farthest along d.
Vec supportPolytope(const Eigen::Matrix3Xd& vertices, const Vec& d) {
  Eigen::Index best = 0;
  double best_dot = d.dot(vertices.col(0));
  for (Eigen::Index i = 1; i < vertices.cols(); ++i) {
    const double s = d.dot(vertices.col(i));
    if (s > best_dot) {
      best_dot = s;
      best = i;
    }
  }
  return vertices.col(best);
}

// The box's corner farthest along d.
Vec supportBox(const OrientedBoxInFrame& b, const Vec& d) {
  Vec p = b.center;
  for (int j = 0; j < 3; ++j)
    p += (b.axes.col(j).dot(d) >= 0.0 ? b.half[j] : -b.half[j]) * b.axes.col(j);
  return p;
}

// The simplex: up to 4 points of the Minkowski difference (polytope - box).
struct Simplex {
  std::array<Vec, 4> w;
  int n = 0;
  // Keeps the points at the given indices (ascending), in that order.
  void keep(std::initializer_list<int> indices) {
    int k = 0;
    for (const int i : indices) {
      if (i != k) w[k] = w[i];
      ++k;
    }
    n = k;
  }
};

// The point of segment [w0, w1] nearest the origin; the simplex is reduced to its support.
Vec closestOnSegment(Simplex& s) {
  const Vec& a = s.w[0];
  const Vec ab = s.w[1] - a;
  const double t = -a.dot(ab);
  if (t <= 0.0) {
    s.keep({0});
    return a;
  }
  const double ab2 = ab.squaredNorm();
  if (t >= ab2) {
    s.keep({1});
    return s.w[0];
  }
  return a + (t / ab2) * ab;
}

// The point of triangle (w[i], w[j], w[k]) nearest the origin, and the indices of the vertices
// whose hull holds it (Ericson, Real-Time Collision Detection 5.1.5, with p at the origin).
Vec closestOnTriangle(const std::array<Vec, 4>& w, int i, int j, int k, std::array<int, 3>& kept,
                      int& n_kept) {
  const Vec &a = w[i], &b = w[j], &c = w[k];
  const Vec ab = b - a, ac = c - a;
  const double d1 = -ab.dot(a), d2 = -ac.dot(a);
  if (d1 <= 0.0 && d2 <= 0.0) {
    kept = {i, 0, 0};
    n_kept = 1;
    return a;
  }
  const double d3 = -ab.dot(b), d4 = -ac.dot(b);
  if (d3 >= 0.0 && d4 <= d3) {
    kept = {j, 0, 0};
    n_kept = 1;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    kept = {i, j, 0};
    n_kept = 2;
    return a + (d1 / (d1 - d3)) * ab;
  }
  const double d5 = -ab.dot(c), d6 = -ac.dot(c);
  if (d6 >= 0.0 && d5 <= d6) {
    kept = {k, 0, 0};
    n_kept = 1;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    kept = {i, k, 0};
    n_kept = 2;
    return a + (d2 / (d2 - d6)) * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    kept = {j, k, 0};
    n_kept = 2;
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  kept = {i, j, k};
  n_kept = 3;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

void keepTriangleResult(Simplex& s, const std::array<int, 3>& kept, int n_kept) {
  if (n_kept == 1) {
    s.keep({kept[0]});
  } else if (n_kept == 2) {
    s.keep({kept[0], kept[1]});
  } else {
    s.keep({kept[0], kept[1], kept[2]});
  }
}

double volume(const Vec& a, const Vec& b, const Vec& c, const Vec& d) {
  return (b - a).dot((c - a).cross(d - a));
}

// The tetrahedron's point nearest the origin (the simplex reduced to its support), or, with
// `inside` set, the origin itself when the tetrahedron holds it with every barycentric weight
// above `min_weight`; `ambiguous` is set when it holds it with a smaller weight.
Vec closestOnTetrahedron(Simplex& s, double min_weight, bool& inside, bool& ambiguous) {
  const std::array<Vec, 4>& w = s.w;
  const double total = volume(w[0], w[1], w[2], w[3]);
  const Vec o = Vec::Zero();
  // The weights of the origin; all of one sign with the total volume: inside (or on) it.
  const std::array<double, 4> lambda = {volume(o, w[1], w[2], w[3]), volume(w[0], o, w[2], w[3]),
                                        volume(w[0], w[1], o, w[3]), volume(w[0], w[1], w[2], o)};
  if (total != 0.0) {
    bool all_in = true;
    double smallest = 1.0;
    for (const double l : lambda) {
      const double weight = l / total;
      all_in = all_in && weight >= 0.0;
      smallest = std::min(smallest, weight);
    }
    if (all_in) {
      if (smallest > min_weight) {
        inside = true;
      } else {
        ambiguous = true;
      }
      return o;
    }
  }
  // Outside (or a flat tetrahedron): the nearest of the faces the origin lies beyond.
  static constexpr std::array<std::array<int, 3>, 4> kFaces = {
      {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}}};
  double best = std::numeric_limits<double>::infinity();
  Vec best_point = Vec::Zero();
  std::array<int, 3> best_kept{};
  int best_n = 0;
  for (std::size_t f = 0; f < 4; ++f) {
    // Face f is opposite vertex f; the origin lies beyond it when its weight has the other sign.
    if (total != 0.0 && lambda[f] / total >= 0.0) continue;
    std::array<int, 3> kept{};
    int n_kept = 0;
    const Vec p = closestOnTriangle(w, kFaces[f][0], kFaces[f][1], kFaces[f][2], kept, n_kept);
    const double d2 = p.squaredNorm();
    if (d2 < best) {
      best = d2;
      best_point = p;
      best_kept = kept;
      best_n = n_kept;
    }
  }
  keepTriangleResult(s, best_kept, best_n);
  return best_point;
}

}  // namespace

namespace {

struct Gjk {
  Overlap overlap = Overlap::Undecided;
  double lower_m = 0.0;  ///< a lower bound of the distance (0 when they may touch)
};

// GJK on the difference; with `distance`, it goes on past a separating direction until the
// nearest point is reached within the tolerance.
Gjk gjk(const Eigen::Matrix3Xd& vertices, const OrientedBoxInFrame& box, double tolerance_m,
        bool distance) {
  Simplex s;
  Gjk result;
  Vec v = vertices.col(0) - box.center;  // a point of the difference
  for (int iteration = 0; iteration < 64; ++iteration) {
    const double v_norm = v.norm();
    if (!(v_norm > tolerance_m)) return result;  // the origin on the simplex' border
    // w minimizes v·m over the difference m = p - q: every m lies beyond the plane v·m = v·w, so
    // the distance is at least that plane's (the gap).
    const Vec w = supportPolytope(vertices, -v) - supportBox(box, v);
    const double gap = v.dot(w) / v_norm;
    result.lower_m = std::max(result.lower_m, gap);
    if (gap > tolerance_m) {
      result.overlap = Overlap::Disjoint;  // v separates them by more than that
      if (!distance) return result;
    }
    // No progress towards the origin: the nearest point is reached (within tolerance).
    if (v_norm - gap <= tolerance_m) return result;
    for (int i = 0; i < s.n; ++i)
      if ((s.w[i] - w).squaredNorm() <= tolerance_m * tolerance_m) return result;
    s.w[s.n++] = w;
    switch (s.n) {
      case 1:
        v = w;
        break;
      case 2:
        v = closestOnSegment(s);
        break;
      case 3: {
        std::array<int, 3> kept{};
        int n_kept = 0;
        v = closestOnTriangle(s.w, 0, 1, 2, kept, n_kept);
        keepTriangleResult(s, kept, n_kept);
        break;
      }
      default: {
        bool inside = false, ambiguous = false;
        // The weights' rounding is ~1e-16 of the simplex' size; 1e-9 leaves room to spare.
        v = closestOnTetrahedron(s, 1e-9, inside, ambiguous);
        if (inside) return {Overlap::Intersecting, 0.0};
        if (ambiguous) return result;
        break;
      }
    }
  }
  return result;
}

}  // namespace

Overlap gjkOverlap(const Eigen::Matrix3Xd& vertices, const OrientedBoxInFrame& box,
                   double tolerance_m) {
  return gjk(vertices, box, tolerance_m, false).overlap;
}

double gjkDistance(const Eigen::Matrix3Xd& vertices, const OrientedBoxInFrame& box,
                   double tolerance_m) {
  return gjk(vertices, box, tolerance_m, true).lower_m;
}

}  // namespace cellmap::collision
