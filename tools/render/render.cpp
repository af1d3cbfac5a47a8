#include "tools/render/render.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <variant>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"

namespace cellmap::render {

namespace {

using Rgb = std::array<std::uint8_t, 3>;
constexpr unsigned kMaxDepth = 16;  // octomap's tree depth; deeper leaves do not exist

// A qualitative palette (Okabe-Ito first, then a few more), finest size first. Red is left out:
// it is the path's colour.
constexpr std::array<Rgb, 12> kPalette{{{0, 114, 178},
                                        {230, 159, 0},
                                        {0, 158, 115},
                                        {86, 180, 233},
                                        {240, 228, 66},
                                        {204, 121, 167},
                                        {140, 140, 140},
                                        {153, 102, 51},
                                        {102, 194, 165},
                                        {31, 78, 121},
                                        {166, 216, 84},
                                        {90, 60, 140}}};

constexpr int kSubPixelShift = 4;  // cv::fillConvexPoly fixed-point bits
constexpr double kSubPixel = 1 << kSubPixelShift;
// Cubes whose picture is wider than this are drawn polygon by polygon instead of from a sprite.
constexpr int kMaxSpriteRadiusPx = 600;
// Sprites are drawn at whole pixels: growing every cube by this much hides the cracks rounding
// would open between neighbours (a nearer neighbour overdraws the excess anyway).
constexpr double kCrackFillPx = 0.55;
// Cubes at least this many pixels wide get dark edges so neighbouring voxels stay distinguishable.
constexpr double kEdgeMinPx = 5.0;
// Pictures smaller than this (px, either side) get no axis triad and scale bar.
constexpr int kMinAxesPx = 240;

cv::Scalar bgr(const Rgb& c) { return {double(c[2]), double(c[1]), double(c[0])}; }

Rgb scaled(const Rgb& c, double f) {
  Rgb out{};
  for (int i = 0; i < 3; ++i)
    out[i] = static_cast<std::uint8_t>(std::clamp(std::lround(c[i] * f), 0L, 255L));
  return out;
}

// The camera's axes from azimuth and elevation; world z is up.
Camera orientCamera(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * M_PI / 180.0, el = elevation_deg * M_PI / 180.0;
  Camera cam;
  cam.towards_camera = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  cam.right = {-std::sin(az), std::cos(az), 0.0};
  cam.up = cam.right.cross(-cam.towards_camera).normalized();
  return cam;
}

// One face of a cube that faces the camera: its outward axis and sign, and its shaded colour.
struct Face {
  int axis = 0;
  double sign = 1.0;
  double shade = 1.0;
};

// The light, fixed to the camera: from above, a little left, towards the viewer.
Eigen::Vector3d lightDirection(const Camera& cam) {
  return (-0.3 * cam.right + 0.75 * cam.up + 0.6 * cam.towards_camera).normalized();
}

// Lambert shading of a surface with this outward normal, the same for cubes and solids.
double shadeOf(const Eigen::Vector3d& normal, const Eigen::Vector3d& light) {
  return 0.45 + 0.6 * std::max(0.0, normal.dot(light));
}

// Faces facing the camera (all cubes show the same ones under an orthographic camera), shaded.
std::vector<Face> visibleFaces(const Camera& cam) {
  const Eigen::Vector3d light = lightDirection(cam);
  std::vector<Face> faces;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(cam.towards_camera[k]) < 1e-9) continue;
    Face f;
    f.axis = k;
    f.sign = cam.towards_camera[k] > 0 ? 1.0 : -1.0;
    f.shade = shadeOf(f.sign * Eigen::Vector3d::Unit(k), light);
    faces.push_back(f);
  }
  return faces;
}

// Depth along a viewing ray: the ray through a pixel is o + s * towards_camera, and a larger s is
// nearer the camera. A surface hit: the s of the front-most point and the outward normal there.
struct Hit {
  double s = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

// The front of an axis-aligned box of half edges `half` about the origin along the ray o + s t
// (slab method): the largest s inside, or nothing if the ray misses.
std::optional<Hit> boxFront(const Eigen::Vector3d& o, const Eigen::Vector3d& t,
                            const Eigen::Vector3d& half) {
  double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
  int hi_axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(t[k]) < 1e-12) {
      if (std::abs(o[k]) > half[k]) return std::nullopt;
      continue;
    }
    double a = (-half[k] - o[k]) / t[k], b = (half[k] - o[k]) / t[k];
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    if (b < hi) hi = b, hi_axis = k;
  }
  if (hi_axis < 0 || lo > hi) return std::nullopt;
  Hit h;
  h.s = hi;
  h.normal[hi_axis] = t[hi_axis] > 0 ? 1.0 : -1.0;
  return h;
}

// The four corners of a face, as offsets (in units of the half edge) from the cube's centre.
std::array<Eigen::Vector3d, 4> faceCorners(const Face& f) {
  const int a = (f.axis + 1) % 3, b = (f.axis + 2) % 3;
  std::array<Eigen::Vector3d, 4> out;
  const double sa[4] = {-1, 1, 1, -1}, sb[4] = {-1, -1, 1, 1};
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    c[f.axis] = f.sign;
    c[a] = sa[i];
    c[b] = sb[i];
    out[i] = c;
  }
  return out;
}

// How one cube size is drawn: the face colours, the projected face polygons relative to the
// cube's centre (px), and for all but huge cubes a prerendered sprite copied row span by row span.
struct CubeLook {
  std::vector<Rgb> face_rgb;
  std::vector<std::array<Eigen::Vector2d, 4>> polygons;  // px, relative to the centre
  bool edges = false;
  double radius_px = 0.0;  // bounding half extent of the picture of the cube
  // The sprite: (2R+1)² pixels, the cube's centre at (R, R); per row the span [begin, end).
  bool sprite = false;
  int R = 0;
  cv::Mat pixels;
  cv::Mat depth;  // CV_32F, per sprite pixel: the front's depth s relative to the centre's
  std::vector<int> begin, end;
};

std::vector<cv::Point> fixedPoint(const std::array<Eigen::Vector2d, 4>& poly, double cx,
                                  double cy) {
  std::vector<cv::Point> pts;
  for (const auto& p : poly)
    pts.emplace_back(static_cast<int>(std::lround((cx + p.x()) * kSubPixel)),
                     static_cast<int>(std::lround((cy + p.y()) * kSubPixel)));
  return pts;
}

void drawCube(cv::Mat& image, const CubeLook& look, double cx, double cy, cv::Mat* mask) {
  for (std::size_t i = 0; i < look.polygons.size(); ++i) {
    const auto pts = fixedPoint(look.polygons[i], cx, cy);
    cv::fillConvexPoly(image, pts, bgr(look.face_rgb[i]), cv::LINE_8, kSubPixelShift);
    if (mask) cv::fillConvexPoly(*mask, pts, cv::Scalar(255), cv::LINE_8, kSubPixelShift);
  }
  if (!look.edges) return;
  for (std::size_t i = 0; i < look.polygons.size(); ++i) {
    const std::vector<std::vector<cv::Point>> pts{fixedPoint(look.polygons[i], cx, cy)};
    cv::polylines(image, pts, true, bgr(scaled(look.face_rgb[i], 0.5)), 1, cv::LINE_8,
                  kSubPixelShift);
    if (mask) cv::polylines(*mask, pts, true, cv::Scalar(255), 1, cv::LINE_8, kSubPixelShift);
  }
}

CubeLook makeLook(const Camera& cam, const std::vector<Face>& faces, const Rgb& base, double size_m,
                  bool allow_sprite) {
  CubeLook look;
  const double half_px = 0.5 * size_m * cam.pixels_per_m;
  look.edges = 2.0 * half_px >= kEdgeMinPx;
  // Whole-pixel placement needs the crack fill; polygons drawn in place do not.
  const double grown = half_px + (allow_sprite ? kCrackFillPx : 0.0);
  for (const auto& f : faces) {
    look.face_rgb.push_back(scaled(base, f.shade));
    std::array<Eigen::Vector2d, 4> poly;
    const auto corners = faceCorners(f);
    for (int i = 0; i < 4; ++i) {
      poly[i] = {grown * cam.right.dot(corners[i]), -grown * cam.up.dot(corners[i])};
      look.radius_px = std::max(look.radius_px, poly[i].cwiseAbs().maxCoeff());
    }
    look.polygons.push_back(poly);
  }
  look.R = static_cast<int>(std::ceil(look.radius_px)) + 2;
  if (!allow_sprite || look.R > kMaxSpriteRadiusPx) return look;

  look.sprite = true;
  const int n = 2 * look.R + 1;
  look.pixels = cv::Mat(n, n, CV_8UC3, cv::Scalar::all(0));
  cv::Mat mask(n, n, CV_8U, cv::Scalar(0));
  drawCube(look.pixels, look, look.R, look.R, &mask);
  if (cv::countNonZero(mask) == 0) {  // smaller than a pixel: one pixel of the brightest face
    const auto brightest = std::max_element(faces.begin(), faces.end(),
                                            [](auto& a, auto& b) { return a.shade < b.shade; });
    const Rgb& c = look.face_rgb[brightest - faces.begin()];
    look.pixels.at<cv::Vec3b>(look.R, look.R) = cv::Vec3b(c[2], c[1], c[0]);
    mask.at<std::uint8_t>(look.R, look.R) = 255;
  }
  // The front's depth under every pixel of the sprite, for the solids' depth test. The box is
  // grown by the crack fill and rasterization's reach so that every drawn pixel finds it.
  look.depth = cv::Mat(n, n, CV_32F, cv::Scalar(0));
  const Eigen::Vector3d grown_m =
      Eigen::Vector3d::Constant((half_px + kCrackFillPx + 1.5) / cam.pixels_per_m);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      if (!mask.at<std::uint8_t>(y, x)) continue;
      const Eigen::Vector3d o =
          ((x - look.R) * cam.right - (y - look.R) * cam.up) / cam.pixels_per_m;
      if (const auto hit = boxFront(o, cam.towards_camera, grown_m))
        look.depth.at<float>(y, x) = static_cast<float>(hit->s);
    }
  look.begin.assign(n, 0);
  look.end.assign(n, 0);
  for (int y = 0; y < n; ++y) {
    const auto* m = mask.ptr<std::uint8_t>(y);
    int b = n, e = 0;
    for (int x = 0; x < n; ++x)
      if (m[x]) {
        b = std::min(b, x);
        e = x + 1;
      }
    if (b < e) {
      look.begin[y] = b;
      look.end[y] = e;
    }
  }
  return look;
}

// Copies a sprite with its centre at pixel (cx, cy), clipped to the image.
void blit(cv::Mat& image, const CubeLook& look, int cx, int cy) {
  const int y_lo = std::max(0, cy - look.R), y_hi = std::min(image.rows - 1, cy + look.R);
  for (int y = y_lo; y <= y_hi; ++y) {
    const int row = y - cy + look.R;
    int b = look.begin[row], e = look.end[row];
    if (b >= e) continue;
    int x0 = cx - look.R + b, x1 = cx - look.R + e;
    if (x0 < 0) {
      b -= x0;
      x0 = 0;
    }
    if (x1 > image.cols) x1 = image.cols;
    if (x0 >= x1) continue;
    std::memcpy(image.ptr<std::uint8_t>(y) + 3 * x0, look.pixels.ptr<std::uint8_t>(row) + 3 * b,
                3 * static_cast<std::size_t>(x1 - x0));
  }
}

// The depth of a sprite's pixels (as blit() places them) into `depth`, the cube's centre at depth
// `s_centre`: painted back to front, the last write is the front-most.
void blitDepth(cv::Mat& depth, const CubeLook& look, int cx, int cy, double s_centre) {
  const int y_lo = std::max(0, cy - look.R), y_hi = std::min(depth.rows - 1, cy + look.R);
  for (int y = y_lo; y <= y_hi; ++y) {
    const int row = y - cy + look.R;
    const int b = look.begin[row], e = look.end[row];
    const int x0 = std::max(0, cx - look.R + b), x1 = std::min(depth.cols, cx - look.R + e);
    float* out = depth.ptr<float>(y);
    const float* in = look.depth.ptr<float>(row);
    for (int x = x0; x < x1; ++x) out[x] = static_cast<float>(s_centre) + in[x - cx + look.R];
  }
}

// The same for a cube drawn polygon by polygon (too large for a sprite): its front per pixel.
void cubeDepth(cv::Mat& depth, const Camera& cam, const Eigen::Vector3d& centre, double half_m,
               double reach_px) {
  const Eigen::Vector2d px = cam.project(centre);
  const int x_lo = std::max(0, static_cast<int>(std::floor(px.x() - reach_px)));
  const int x_hi = std::min(depth.cols - 1, static_cast<int>(std::ceil(px.x() + reach_px)));
  const int y_lo = std::max(0, static_cast<int>(std::floor(px.y() - reach_px)));
  const int y_hi = std::min(depth.rows - 1, static_cast<int>(std::ceil(px.y() + reach_px)));
  const double s_centre = cam.towards_camera.dot(centre);
  for (int y = y_lo; y <= y_hi; ++y)
    for (int x = x_lo; x <= x_hi; ++x) {
      const Eigen::Vector3d o =
          ((x - px.x()) * cam.right - (y - px.y()) * cam.up) / cam.pixels_per_m;
      if (const auto hit = boxFront(o, cam.towards_camera, Eigen::Vector3d::Constant(half_m)))
        depth.at<float>(y, x) = static_cast<float>(s_centre + hit->s);
    }
}

// What the first pass over the tree finds: occupied leaves per depth and the extent of their
// picture along the camera's right and up axes (m), for the fit.
struct Census {
  std::array<std::size_t, kMaxDepth + 1> per_depth{};
  std::size_t leaves = 0;  // all leaves, occupied or not
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
};

// Child i of an octomap node lies on the + side of x, y, z where bits 0, 1, 2 of i are set.
Eigen::Vector3d childSign(unsigned i) {
  return {(i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0};
}

void survey(const octomap::OcTree& tree, const Camera& cam, const octomap::OcTreeNode* node,
            const Eigen::Vector3d& centre, unsigned depth, Census& census) {
  if (!tree.nodeHasChildren(node)) {
    ++census.leaves;
    if (!tree.isNodeOccupied(node)) return;
    ++census.per_depth[depth];
    const double half = 0.5 * tree.getNodeSize(depth);
    const Eigen::Vector2d p(cam.right.dot(centre), cam.up.dot(centre));
    const Eigen::Vector2d reach(half * cam.right.cwiseAbs().sum(), half * cam.up.cwiseAbs().sum());
    census.lo = census.lo.cwiseMin(p - reach);
    census.hi = census.hi.cwiseMax(p + reach);
    return;
  }
  const double quarter = 0.25 * tree.getNodeSize(depth);
  for (unsigned i = 0; i < 8; ++i)
    if (tree.nodeChildExists(node, i))
      survey(tree, cam, tree.getNodeChild(node, i), centre + quarter * childSign(i), depth + 1,
             census);
}

// The second pass: leaves back to front. For an orthographic camera, visiting an octree's
// children in order of their offset along the viewing direction (farthest first) is an exact
// painter's order: along a viewing ray every coordinate changes monotonically, so a ray can meet
// a later sibling only before an earlier one.
struct Painter {
  const octomap::OcTree& tree;
  const Camera& cam;
  std::array<unsigned, 8> order{};
  std::array<std::optional<CubeLook>, kMaxDepth + 1> looks;
  std::array<double, kMaxDepth + 1> reach_px{};  // half extent of a node's picture, px
  cv::Mat& image;
  cv::Mat* depth = nullptr;  // the front's depth per pixel, when solids are to be drawn
  std::size_t drawn = 0;
  // Progress: `drawn` of `expected` leaves maps to [progress_lo, progress_hi].
  const std::function<void(double)>* progress = nullptr;
  double expected = 1.0, progress_lo = 0.0, progress_hi = 1.0;

  void paint(const octomap::OcTreeNode* node, const Eigen::Vector3d& centre, unsigned level) {
    const Eigen::Vector2d px = cam.project(centre);
    const double r = reach_px[level];
    if (px.x() + r < 0 || px.y() + r < 0 || px.x() - r > image.cols || px.y() - r > image.rows)
      return;  // the whole subtree is outside the picture
    if (!tree.nodeHasChildren(node)) {
      if (!tree.isNodeOccupied(node)) return;
      const CubeLook& look = *looks[level];
      if (look.sprite) {
        const int cx = static_cast<int>(std::lround(px.x())),
                  cy = static_cast<int>(std::lround(px.y()));
        blit(image, look, cx, cy);
        if (depth) blitDepth(*depth, look, cx, cy, cam.towards_camera.dot(centre));
      } else {
        drawCube(image, look, px.x(), px.y(), nullptr);
        if (depth) cubeDepth(*depth, cam, centre, 0.5 * tree.getNodeSize(level), r);
      }
      ++drawn;
      if (progress && *progress && drawn % 8192 == 0)
        (*progress)(progress_lo + (progress_hi - progress_lo) * std::min(1.0, drawn / expected));
      return;
    }
    const double quarter = 0.25 * tree.getNodeSize(level);
    for (unsigned i : order)
      if (tree.nodeChildExists(node, i))
        paint(tree.getNodeChild(node, i), centre + quarter * childSign(i), level + 1);
  }
};

// The front of a ball along the ray o + s t (t a unit vector).
std::optional<Hit> sphereFront(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& o,
                               const Eigen::Vector3d& t) {
  const Eigen::Vector3d w = o - c;
  const double b = w.dot(t), disc = b * b - (w.squaredNorm() - r * r);
  if (disc < 0.0) return std::nullopt;
  Hit h;
  h.s = -b + std::sqrt(disc);
  h.normal = (w + h.s * t) / r;
  return h;
}

// A solid prepared for ray casting: in the world frame, with a bounding ball for culling.
struct PreparedSolid {
  enum class Kind { Sphere, Capsule, Box, Hull } kind = Kind::Sphere;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // centre / ends
  double radius = 0.0;
  Eigen::Isometry3d T_shape_world = Eigen::Isometry3d::Identity();  // boxes: into its frame
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector4d> planes;  // hulls: n.x <= d as (n, d), n outward, world
  Eigen::Vector3d bound_centre = Eigen::Vector3d::Zero();
  double bound_radius = 0.0;
  Rgb rgb{};

  explicit PreparedSolid(const Solid& solid) : rgb(solid.rgb) {
    const Eigen::Isometry3d& T = solid.shape.pose;
    if (const auto* sphere = std::get_if<collision::Sphere>(&solid.shape.geometry)) {
      kind = Kind::Sphere;
      a = T.translation();
      radius = sphere->radius;
      bound_centre = a;
      bound_radius = radius;
    } else if (const auto* capsule = std::get_if<collision::Capsule>(&solid.shape.geometry)) {
      kind = Kind::Capsule;
      a = T * Eigen::Vector3d(0, 0, -0.5 * capsule->length);
      b = T * Eigen::Vector3d(0, 0, 0.5 * capsule->length);
      radius = capsule->radius;
      bound_centre = T.translation();
      bound_radius = 0.5 * capsule->length + radius;
    } else if (const auto* box = std::get_if<collision::Box>(&solid.shape.geometry)) {
      kind = Kind::Box;
      T_shape_world = T.inverse();
      half = 0.5 * box->size;
      bound_centre = T.translation();
      bound_radius = half.norm();
    } else {
      const auto& hull = std::get<collision::ConvexHull>(solid.shape.geometry);
      kind = Kind::Hull;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      std::vector<Eigen::Vector3d> v;
      for (const auto& p : hull.vertices) v.push_back(T * p), sum += v.back();
      bound_centre = v.empty() ? T.translation() : Eigen::Vector3d(sum / double(v.size()));
      for (const auto& p : v) bound_radius = std::max(bound_radius, (p - bound_centre).norm());
      for (const auto& f : hull.triangles) {
        const Eigen::Vector3d n = (v[f[1]] - v[f[0]]).cross(v[f[2]] - v[f[0]]);
        if (n.norm() < 1e-15) continue;  // a degenerate triangle bounds nothing
        const Eigen::Vector3d u = n.normalized();
        planes.emplace_back(u.x(), u.y(), u.z(), u.dot(v[f[0]]));
      }
    }
  }

  // The front along the ray o + s t (t unit, towards the camera).
  [[nodiscard]] std::optional<Hit> front(const Eigen::Vector3d& o, const Eigen::Vector3d& t) const {
    switch (kind) {
      case Kind::Sphere:
        return sphereFront(a, radius, o, t);
      case Kind::Capsule: {
        // The union of the two end balls and the side of the cylinder between them.
        std::optional<Hit> best = sphereFront(a, radius, o, t);
        if (const auto hb = sphereFront(b, radius, o, t); hb && (!best || hb->s > best->s))
          best = hb;
        const Eigen::Vector3d axis = b - a;
        const double length = axis.norm();
        if (length < 1e-12) return best;
        const Eigen::Vector3d d = axis / length, w = o - a;
        const Eigen::Vector3d wp = w - w.dot(d) * d, tp = t - t.dot(d) * d;
        const double A = tp.squaredNorm();
        if (A < 1e-12) return best;
        const double B = wp.dot(tp), disc = B * B - A * (wp.squaredNorm() - radius * radius);
        if (disc < 0.0) return best;
        const double s = (-B + std::sqrt(disc)) / A;
        const double h = (w + s * t).dot(d);
        if (h >= 0.0 && h <= length && (!best || s > best->s)) {
          Hit side;
          side.s = s;
          side.normal = (w + s * t - h * d) / radius;
          best = side;
        }
        return best;
      }
      case Kind::Box: {
        auto hit = boxFront(T_shape_world * o, T_shape_world.linear() * t, half);
        if (hit) hit->normal = T_shape_world.linear().transpose() * hit->normal;
        return hit;
      }
      case Kind::Hull: {
        double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        for (const auto& p : planes) {
          const Eigen::Vector3d n = p.head<3>();
          const double nt = n.dot(t), gap = p[3] - n.dot(o);
          if (std::abs(nt) < 1e-12) {
            if (gap < 0.0) return std::nullopt;
            continue;
          }
          const double bound = gap / nt;
          if (nt > 0.0 && bound < hi) hi = bound, normal = n;
          if (nt < 0.0) lo = std::max(lo, bound);
          if (lo > hi) return std::nullopt;
        }
        if (!std::isfinite(hi)) return std::nullopt;
        Hit h;
        h.s = hi;
        h.normal = normal;
        return h;
      }
    }
    return std::nullopt;
  }
};

// Draws the solids over the painted cubes: per pixel the front-most solid, where it is nearer
// the camera than the cubes' front (`map_depth`), shaded by its normal, outlined where it meets
// another solid, a voxel or the background. Returns the visible pixels per solid.
std::vector<std::size_t> drawSolids(cv::Mat& image, const cv::Mat& map_depth, const Camera& cam,
                                    const std::vector<Solid>& solids,
                                    const std::function<void(double)>& progress) {
  const Eigen::Vector3d light = lightDirection(cam), t = cam.towards_camera;
  const double s_origin = t.dot(cam.origin);
  cv::Mat depth(image.rows, image.cols, CV_64F,
                cv::Scalar(-std::numeric_limits<double>::infinity()));
  cv::Mat id(image.rows, image.cols, CV_32S, cv::Scalar(-1));
  for (std::size_t k = 0; k < solids.size(); ++k) {
    if (progress) progress(double(k) / double(solids.size()));
    const PreparedSolid solid(solids[k]);
    const Eigen::Vector2d c = cam.project(solid.bound_centre);
    const double r = solid.bound_radius * cam.pixels_per_m + 1.0;
    const int x_lo = std::max(0, static_cast<int>(std::floor(c.x() - r)));
    const int x_hi = std::min(image.cols - 1, static_cast<int>(std::ceil(c.x() + r)));
    const int y_lo = std::max(0, static_cast<int>(std::floor(c.y() - r)));
    const int y_hi = std::min(image.rows - 1, static_cast<int>(std::ceil(c.y() + r)));
    for (int y = y_lo; y <= y_hi; ++y)
      for (int x = x_lo; x <= x_hi; ++x) {
        const Eigen::Vector3d o =
            cam.origin + ((x - cam.centre_px.x()) * cam.right - (y - cam.centre_px.y()) * cam.up) /
                             cam.pixels_per_m;
        const auto hit = solid.front(o, t);
        if (!hit) continue;
        const double s = s_origin + hit->s;
        if (s <= map_depth.at<float>(y, x) || s <= depth.at<double>(y, x)) continue;
        depth.at<double>(y, x) = s;
        id.at<int>(y, x) = static_cast<int>(k);
        const Rgb c_px = scaled(solid.rgb, shadeOf(hit->normal, light));
        image.at<cv::Vec3b>(y, x) = cv::Vec3b(c_px[2], c_px[1], c_px[0]);
      }
  }
  std::vector<std::size_t> visible(solids.size(), 0);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const int k = id.at<int>(y, x);
      if (k < 0) continue;
      ++visible[static_cast<std::size_t>(k)];
      const bool edge = (x == 0 || id.at<int>(y, x - 1) != k) ||
                        (x + 1 == image.cols || id.at<int>(y, x + 1) != k) ||
                        (y == 0 || id.at<int>(y - 1, x) != k) ||
                        (y + 1 == image.rows || id.at<int>(y + 1, x) != k);
      if (edge) image.at<cv::Vec3b>(y, x) *= 0.6;
    }
  return visible;
}

std::string thousands(std::size_t n) {
  std::string digits = std::to_string(n), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kTextColour(40, 40, 40);

// Pixels of a rectangle that are not background.
std::size_t inkIn(const cv::Mat& image, const cv::Rect& rect) {
  const cv::Mat roi = image(rect & cv::Rect(0, 0, image.cols, image.rows));
  cv::Mat background;
  cv::inRange(roi, bgr(kBackgroundRgb), bgr(kBackgroundRgb), background);
  return roi.total() - static_cast<std::size_t>(cv::countNonZero(background));
}

// The legend box: per voxel size a small shaded cube, the size and the leaf count; then the path,
// if drawn. Laid out first (its size decides where it goes), drawn last.
struct Legend {
  double font = 0.5;
  int thick = 1, row_h = 0, pad = 0, swatch = 0, gap = 0, w_size = 0, w_count = 0;
  std::vector<std::pair<std::string, std::string>> rows;  // size, leaf count
  std::string path_label;                                 // empty without a path
  cv::Size size;

  Legend(const std::vector<VoxelSize>& sizes, std::size_t waypoints, double font_scale)
      : font(font_scale), thick(std::max(1, static_cast<int>(std::lround(font_scale * 1.6)))) {
    const cv::Size em = textSize("0");
    row_h = static_cast<int>(em.height * 2.1);
    pad = em.height;
    swatch = row_h * 3 / 4;
    gap = em.width * 2;
    rows.emplace_back("voxel size", "leaves");
    for (const auto& s : sizes) rows.emplace_back(formatSizeMm(s.size_m), thousands(s.leaves));
    for (const auto& [a, b] : rows) {
      w_size = std::max(w_size, textSize(a).width);
      w_count = std::max(w_count, textSize(b).width);
    }
    int content_w = swatch + gap + w_size + gap + w_count;
    if (waypoints > 0) {
      path_label = "path, " + thousands(waypoints) + (waypoints == 1 ? " waypoint" : " waypoints");
      content_w = std::max(content_w, swatch + gap + textSize(path_label).width);
    }
    const int n_rows = static_cast<int>(rows.size()) + (path_label.empty() ? 0 : 1);
    size = {content_w + 2 * pad, n_rows * row_h + pad};
  }

  [[nodiscard]] cv::Size textSize(const std::string& s) const {
    int baseline = 0;
    return cv::getTextSize(s, kFont, font, thick, &baseline);
  }

  void draw(cv::Mat& image, const cv::Point& at, const Camera& cam, const std::vector<Face>& faces,
            const std::vector<VoxelSize>& sizes, double path_width_px) const {
    const cv::Rect box(at, size);
    cv::Mat roi = image(box & cv::Rect(0, 0, image.cols, image.rows));
    cv::addWeighted(roi, 0.15, cv::Mat(roi.size(), roi.type(), cv::Scalar::all(255)), 0.85, 0, roi);
    cv::rectangle(image, box, cv::Scalar::all(160), 1, cv::LINE_AA);

    const int x_swatch = box.x + pad, x_size = x_swatch + swatch + gap,
              x_count_right = x_size + w_size + gap + w_count;
    const int em_h = textSize("0").height;
    auto text = [&](const std::string& s, int x, int y_row, bool right_aligned) {
      const int y = y_row + (row_h + em_h) / 2;
      cv::putText(image, s, {right_aligned ? x - textSize(s).width : x, y}, kFont, font,
                  kTextColour, thick, cv::LINE_AA);
    };
    int y = box.y + pad / 2;
    for (std::size_t i = 0; i < rows.size(); ++i, y += row_h) {
      if (i > 0) {
        // The swatch: a cube of this size's colours seen by the same camera, scaled to the row.
        Camera icon = cam;
        icon.pixels_per_m = 1.0;
        CubeLook look = makeLook(icon, faces, sizes[i - 1].rgb, 1.0, false);
        const double fit = 0.5 * swatch / std::max(1e-9, look.radius_px);
        for (auto& poly : look.polygons)
          for (auto& p : poly) p *= fit;
        look.edges = true;
        drawCube(image, look, x_swatch + 0.5 * swatch, y + 0.5 * row_h, nullptr);
      }
      text(rows[i].first, x_size, y, false);
      text(rows[i].second, x_count_right, y, true);
    }
    if (!path_label.empty()) {
      const int yc = y + row_h / 2;
      const int lw = std::max(2, static_cast<int>(std::lround(path_width_px)));
      cv::line(image, {x_swatch, yc}, {x_swatch + swatch, yc}, bgr(kPathRgb), lw, cv::LINE_AA);
      cv::circle(image, {x_swatch + swatch / 2, yc}, lw, bgr(kPathRgb), cv::FILLED, cv::LINE_AA);
      text(path_label, x_size, y, false);
    }
  }
};

// The axis triad (world x, y, z as the camera sees them, red, green and blue, labelled) beside a
// scale bar of a round length, in a box. Laid out first (its size decides where it goes), drawn
// last.
struct AxesBox {
  double font = 0.5;
  int thick = 1, pad = 0, arm = 0, square = 0, bar_max_px = 0;
  cv::Size size;

  AxesBox(int width, int height, double font_scale)
      : font(font_scale), thick(std::max(1, static_cast<int>(std::lround(font_scale * 1.6)))) {
    int baseline = 0;
    const cv::Size em = cv::getTextSize("0", kFont, font, thick, &baseline);
    pad = em.height;
    arm = std::max(16, static_cast<int>(0.04 * std::min(width, height)));
    square = 2 * arm + 3 * em.height;
    bar_max_px = static_cast<int>(0.15 * width);
    size = {square + pad + bar_max_px + pad, square};
  }

  // The bar: the longest round length of at most 15 % of the picture's width.
  [[nodiscard]] double barLength(const Camera& cam) const {
    return roundLength(bar_max_px / cam.pixels_per_m);
  }

  void draw(cv::Mat& image, const cv::Point& at, const Camera& cam) const {
    const double bar_m = barLength(cam);
    const int bar_px = static_cast<int>(std::lround(bar_m * cam.pixels_per_m));
    const std::string bar_label = formatLength(bar_m);
    int label_baseline = 0;
    const int label_w = cv::getTextSize(bar_label, kFont, font, thick, &label_baseline).width;
    const cv::Rect box(at, size);
    cv::Mat roi = image(box & cv::Rect(0, 0, image.cols, image.rows));
    cv::addWeighted(roi, 0.15, cv::Mat(roi.size(), roi.type(), cv::Scalar::all(255)), 0.85, 0, roi);
    cv::rectangle(image, box, cv::Scalar::all(160), 1, cv::LINE_AA);

    // The triad, the axis that points away from the camera first.
    const cv::Point2d o(box.x + 0.5 * square, box.y + 0.5 * square);
    std::array<int, 3> order{0, 1, 2};
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return cam.towards_camera[a] < cam.towards_camera[b]; });
    const int lw = std::max(2, arm / 10);
    int baseline = 0;
    const cv::Size em = cv::getTextSize("x", kFont, font, thick, &baseline);
    for (const int k : order) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(k);
      const cv::Point2d d(cam.right.dot(axis), -cam.up.dot(axis));
      const cv::Scalar colour = bgr(kAxisRgb[static_cast<std::size_t>(k)]);
      const double len = std::hypot(d.x, d.y);
      const cv::Point tip(static_cast<int>(std::lround(o.x + arm * d.x)),
                          static_cast<int>(std::lround(o.y + arm * d.y)));
      if (len * arm >= 4.0)
        cv::arrowedLine(image, o, tip, colour, lw, cv::LINE_AA, 0,
                        std::min(0.35, 8.0 / (len * arm)));
      else  // along the viewing direction: a dot towards the camera, a ring away from it
        cv::circle(image, o, 2 * lw, colour, cam.towards_camera[k] > 0 ? cv::FILLED : lw,
                   cv::LINE_AA);
      // The label beyond the tip (or beside the dot).
      const cv::Point2d u = len > 0.2 ? cv::Point2d(d.x / len, d.y / len) : cv::Point2d(0.7, -0.7);
      const cv::Point2d c = cv::Point2d(o.x + arm * d.x, o.y + arm * d.y) + 1.2 * em.height * u;
      const std::string name(1, static_cast<char>('x' + k));
      cv::putText(image, name,
                  {static_cast<int>(std::lround(c.x - 0.5 * em.width)),
                   static_cast<int>(std::lround(c.y + 0.5 * em.height))},
                  kFont, font, colour, thick + 1, cv::LINE_AA);
    }

    // The scale bar, its length above it.
    const int x0 = box.x + square + (bar_max_px + 2 * pad - bar_px) / 2;
    const int y = box.y + square / 2 + em.height;
    const int tick = std::max(4, em.height / 2);
    cv::line(image, {x0, y}, {x0 + bar_px, y}, kTextColour, std::max(2, lw), cv::LINE_AA);
    cv::line(image, {x0, y - tick}, {x0, y + tick}, kTextColour, std::max(1, lw / 2), cv::LINE_AA);
    cv::line(image, {x0 + bar_px, y - tick}, {x0 + bar_px, y + tick}, kTextColour,
             std::max(1, lw / 2), cv::LINE_AA);
    cv::putText(image, bar_label, {x0 + (bar_px - label_w) / 2, y - tick - em.height / 2}, kFont,
                font, kTextColour, thick, cv::LINE_AA);
  }
};

void requirePngName(const std::filesystem::path& file) {
  if (lowerExtension(file) != ".png")
    throw ConfigError("the picture is written as PNG: the file name must end in .png, got \"" +
                          file.extension().string() + "\"",
                      Location{file.string(), std::nullopt, {}});
}

}  // namespace

void RenderOptions::validate() const {
  auto fail = [](const std::string& key, const std::string& rule, double got) {
    std::ostringstream msg;
    msg << rule << ", got " << got;
    throw ConfigError(msg.str(), Location{{}, {}, key});
  };
  if (width < 16 || width > 16384) fail("width", "must be in [16, 16384] px", width);
  if (height < 16 || height > 16384) fail("height", "must be in [16, 16384] px", height);
  if (!std::isfinite(azimuth_deg)) fail("azimuth_deg", "must be finite", azimuth_deg);
  if (!(elevation_deg >= -90.0 && elevation_deg <= 90.0))
    fail("elevation_deg", "must be in [-90, 90] deg", elevation_deg);
  if (!(zoom > 0.0) || !std::isfinite(zoom)) fail("zoom", "must be > 0", zoom);
  if (!(path_width_px > 0.0) || !std::isfinite(path_width_px))
    fail("path_width_px", "must be > 0", path_width_px);
  if (!(point_px > 0.0) || !std::isfinite(point_px)) fail("point_px", "must be > 0", point_px);
  for (const Eigen::Vector3d& p : points)
    if (!p.allFinite())
      throw ConfigError("a point to draw is not finite", Location{"", std::nullopt, "points"});
  if (look_at && !look_at->allFinite())
    throw ConfigError("must be finite", Location{{}, {}, "look_at"});
  for (std::size_t i = 0; i < solids.size(); ++i) {
    const collision::Shape& shape = solids[i].shape;
    const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
    bool ok = shape.pose.matrix().allFinite();
    if (const auto* sphere = std::get_if<collision::Sphere>(&shape.geometry))
      ok = ok && positive(sphere->radius);
    else if (const auto* capsule = std::get_if<collision::Capsule>(&shape.geometry))
      ok = ok && positive(capsule->radius) && std::isfinite(capsule->length) &&
           capsule->length >= 0.0;
    else if (const auto* box = std::get_if<collision::Box>(&shape.geometry))
      ok = ok && box->size.allFinite() && box->size.minCoeff() > 0.0;
    else {
      const auto& hull = std::get<collision::ConvexHull>(shape.geometry);
      ok = ok && hull.vertices.size() >= 4 && !hull.triangles.empty();
      for (const auto& v : hull.vertices) ok = ok && v.allFinite();
      for (const auto& f : hull.triangles)
        for (const int j : f) ok = ok && j >= 0 && j < static_cast<int>(hull.vertices.size());
    }
    if (!ok)
      throw ConfigError("solid " + std::to_string(i) +
                            ": a shape needs a finite pose and finite, positive sizes (a hull: "
                            "at least 4 vertices and triangles indexing them)",
                        Location{{}, {}, "solids"});
  }
}

std::string formatSizeMm(double size_m) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", size_m * 1000.0);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s + " mm";
}

std::string formatLength(double length_m) {
  char buf[64];
  if (std::abs(length_m) < 1.0)
    std::snprintf(buf, sizeof buf, "%g mm", length_m * 1000.0);
  else
    std::snprintf(buf, sizeof buf, "%g m", length_m);
  return buf;
}

double roundLength(double at_most_m) {
  if (!(at_most_m > 0.0) || !std::isfinite(at_most_m)) return 0.0;
  const double decade = std::pow(10.0, std::floor(std::log10(at_most_m)));
  for (const double m : {5.0, 2.0, 1.0})
    if (m * decade <= at_most_m * (1.0 + 1e-9)) return m * decade;
  return decade;
}

RenderResult render(const octomap::OcTree& tree, const ProcessPath* path,
                    const RenderOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  options.validate();
  if (path && path->frame == ProcessPath::Frame::Part)
    throw InputError(
        "the process path is in the part frame; move it into the world first "
        "(a localization stage writes it as path_world.yaml)",
        Location{{}, {}, "path"});

  // Survey: occupied leaves per depth and the extent of their picture.
  Camera cam = orientCamera(options.azimuth_deg, options.elevation_deg);
  Census census;
  if (tree.getRoot()) survey(tree, cam, tree.getRoot(), Eigen::Vector3d::Zero(), 0, census);
  std::size_t occupied = 0;
  for (auto n : census.per_depth) occupied += n;
  if (occupied == 0)
    throw InputError("no occupied voxel to draw: the map has " + thousands(census.leaves) +
                     " leaves, none of them occupied");

  RenderResult out;
  out.width = options.width;
  out.height = options.height;
  out.stats.leaves_occupied = occupied;
  int rank = 0;
  for (int d = static_cast<int>(kMaxDepth); d >= 0; --d) {
    if (census.per_depth[d] == 0) continue;
    VoxelSize vs;
    vs.depth = static_cast<unsigned>(d);
    vs.size_m = tree.getNodeSize(vs.depth);
    vs.leaves = census.per_depth[d];
    vs.rgb = kPalette[rank++ % kPalette.size()];  // finest first
    out.stats.sizes.push_back(vs);
  }
  std::vector<Eigen::Vector3d> waypoints;
  if (path)
    for (const auto& w : path->waypoints)
      if (w.position.allFinite()) waypoints.push_back(w.position);
  out.stats.waypoints_drawn = waypoints.size();

  // Layout: a title band on top, a margin all round, the legend in a corner.
  const double font = std::max(0.4, 0.75 * std::min(options.width, options.height) / 1200.0);
  const int margin = static_cast<int>(0.04 * std::min(options.width, options.height));
  int title_h = 0;
  if (!options.title.empty()) {
    int baseline = 0;
    title_h = static_cast<int>(
        cv::getTextSize(options.title, kFont, 1.4 * font, 2, &baseline).height * 2.2);
  }
  const Legend legend(out.stats.sizes, waypoints.size(), font);
  const int legend_gap = margin / 2;

  // The picture of everything drawn, along the camera's right and up axes (m): the occupied
  // leaves (not the free or unknown space), the path, the solids and the points; or the points
  // alone with a margin.
  Eigen::Vector2d lo = census.lo, hi = census.hi;
  std::vector<std::string> framed{"the occupied voxels"};
  const auto include = [&](const Eigen::Vector3d& q, double radius) {
    const Eigen::Vector2d p(cam.right.dot(q), cam.up.dot(q));
    lo = lo.cwiseMin(p - Eigen::Vector2d::Constant(radius));
    hi = hi.cwiseMax(p + Eigen::Vector2d::Constant(radius));
  };
  if (options.frame_points && !options.points.empty()) {
    lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    hi = -lo;
    for (const Eigen::Vector3d& q : options.points) include(q, 0.0);
    const Eigen::Vector2d margin = 0.5 * (hi - lo);
    lo -= margin;
    hi += margin;
    framed = {"the part's dots with a margin of half their extent"};
  } else {
    for (const auto& w : waypoints) include(w, 0.0);
    for (const Solid& solid : options.solids) {
      const PreparedSolid ps(solid);
      include(ps.bound_centre, ps.bound_radius);
    }
    for (const Eigen::Vector3d& q : options.points) include(q, 0.0);
    if (!waypoints.empty()) framed.emplace_back("the path");
    if (!options.solids.empty()) framed.emplace_back("the robot");
    if (!options.points.empty()) framed.emplace_back("the part's dots");
  }
  for (std::size_t i = 0; i < framed.size(); ++i)
    out.stats.framed += (i == 0 ? "" : i + 1 == framed.size() ? " and " : ", ") + framed[i];
  if (options.look_at) out.stats.framed += ", centred at --look-at";
  if (options.zoom != 1.0) out.stats.framed += ", zoomed";
  // The fit spans at least a voxel (the points alone: a micrometre).
  const double smallest =
      options.frame_points && !options.points.empty() ? 1e-6 : tree.getResolution();
  const Eigen::Vector2d extent_m = (hi - lo).cwiseMax(Eigen::Vector2d::Constant(smallest));
  const std::vector<Face> faces = visibleFaces(cam);

  out.bgr.resize(static_cast<std::size_t>(options.width) * options.height * 3);
  cv::Mat image(options.height, options.width, CV_8UC3, out.bgr.data());

  // Fits the scene into the picture less a strip kept free on the left or the top, and paints the
  // leaves back to front, then the path on top.
  auto paint = [&](int keep_left, int keep_top, int keep_bottom, double progress_lo,
                   double progress_hi) {
    image.setTo(bgr(kBackgroundRgb));
    const double top = title_h + keep_top;
    const double avail_w = std::max(1, options.width - 2 * margin - keep_left);
    const double avail_h = std::max(1.0, options.height - 2 * margin - top - keep_bottom);
    cam.pixels_per_m = options.zoom * std::min(avail_w / extent_m.x(), avail_h / extent_m.y());
    // The world point at the picture's centre; any point along the viewing direction would do.
    cam.origin = options.look_at ? *options.look_at
                                 : Eigen::Vector3d(0.5 * (lo.x() + hi.x()) * cam.right +
                                                   0.5 * (lo.y() + hi.y()) * cam.up);
    cam.centre_px = {keep_left + 0.5 * (options.width - keep_left - 1),
                     top + 0.5 * (options.height - top - keep_bottom - 1)};

    // One look per size present: all cubes of a size have the same picture.
    Painter painter{tree, cam, {}, {}, {}, image};
    painter.progress = &options.progress;
    painter.expected = static_cast<double>(occupied);
    const double solid_share = options.solids.empty() ? 0.0 : 0.5;
    painter.progress_lo = progress_lo;
    painter.progress_hi = progress_hi - solid_share * (progress_hi - progress_lo);
    for (auto& vs : out.stats.sizes) {
      painter.looks[vs.depth] = makeLook(cam, faces, vs.rgb, vs.size_m, true);
      vs.face_rgb = painter.looks[vs.depth]->face_rgb;
    }
    const double reach_per_m =
        0.5 * cam.pixels_per_m * std::max(cam.right.cwiseAbs().sum(), cam.up.cwiseAbs().sum());
    for (unsigned d = 0; d <= kMaxDepth; ++d)
      painter.reach_px[d] = reach_per_m * tree.getNodeSize(d) + kCrackFillPx + 2.0;
    for (unsigned i = 0; i < 8; ++i) painter.order[i] = i;
    std::stable_sort(painter.order.begin(), painter.order.end(), [&](unsigned a, unsigned b) {
      return childSign(a).dot(cam.towards_camera) < childSign(b).dot(cam.towards_camera);
    });
    cv::Mat map_depth;
    if (!options.solids.empty()) {
      map_depth = cv::Mat(options.height, options.width, CV_32F,
                          cv::Scalar(-std::numeric_limits<float>::infinity()));
      painter.depth = &map_depth;
    }
    painter.paint(tree.getRoot(), Eigen::Vector3d::Zero(), 0);
    out.stats.leaves_drawn = painter.drawn;

    // The solids among the cubes, depth-tested against their fronts.
    out.stats.solids_drawn = out.stats.solid_pixels = 0;
    if (!options.solids.empty())
      for (const std::size_t n : drawSolids(image, map_depth, cam, options.solids, [&](double f) {
             if (options.progress)
               options.progress(painter.progress_hi + f * (progress_hi - painter.progress_hi));
           })) {
        out.stats.solids_drawn += n > 0;
        out.stats.solid_pixels += n;
      }

    // The points on top of the map.
    const int radius =
        std::max(1, static_cast<int>(std::lround(0.5 * options.point_px * kSubPixel)));
    out.stats.points_drawn = 0;
    Eigen::Vector2d points_lo = Eigen::Vector2d::Constant(options.width + options.height),
                    points_hi = -points_lo;
    for (const Eigen::Vector3d& q : options.points) {
      const Eigen::Vector2d p = cam.project(q);
      if (p.x() < 0 || p.y() < 0 || p.x() >= options.width || p.y() >= options.height) continue;
      points_lo = points_lo.cwiseMin(p);
      points_hi = points_hi.cwiseMax(p);
      cv::circle(image,
                 cv::Point(static_cast<int>(std::lround(p.x() * kSubPixel)),
                           static_cast<int>(std::lround(p.y() * kSubPixel))),
                 radius, bgr(kPointsRgb), cv::FILLED, cv::LINE_AA, kSubPixelShift);
      ++out.stats.points_drawn;
    }
    out.stats.points_share = out.stats.points_drawn == 0
                                 ? 0.0
                                 : std::max((points_hi.x() - points_lo.x() + 1.0) / options.width,
                                            (points_hi.y() - points_lo.y() + 1.0) / options.height);

    // The path on top: a white halo, the line, a dot per waypoint.
    if (waypoints.empty()) return;
    std::vector<cv::Point> pts;
    for (const auto& w : waypoints) {
      const Eigen::Vector2d p = cam.project(w);
      pts.emplace_back(static_cast<int>(std::lround(p.x() * kSubPixel)),
                       static_cast<int>(std::lround(p.y() * kSubPixel)));
    }
    const int lw = std::max(1, static_cast<int>(std::lround(options.path_width_px)));
    const std::vector<std::vector<cv::Point>> line{pts};
    cv::polylines(image, line, false, bgr(kBackgroundRgb), lw + 4, cv::LINE_AA, kSubPixelShift);
    cv::polylines(image, line, false, bgr(kPathRgb), lw, cv::LINE_AA, kSubPixelShift);
    const int dot = static_cast<int>(std::lround(0.9 * lw * kSubPixel)) + (2 << kSubPixelShift);
    for (const auto& p : pts) {
      cv::circle(image, p, dot + (1 << kSubPixelShift), bgr(kBackgroundRgb), cv::FILLED,
                 cv::LINE_AA, kSubPixelShift);
      cv::circle(image, p, dot, bgr(kPathRgb), cv::FILLED, cv::LINE_AA, kSubPixelShift);
    }
  };
  paint(0, 0, 0, 0.0, 0.6);

  // The legend, and the axis triad with the scale bar, each go into the corner where they hide
  // the least (not the same one). If that would hide more than a trace of the map, paint again
  // with strips kept free for them: one on the left holding both, or one at the top for the
  // legend and one at the bottom for the axes, whichever costs the less scale. (Not when the
  // picture shows a part of the scene only: the rest of it fills the strips anyway.)
  const int y_top = title_h + legend_gap;
  const auto cornerOf = [&](const cv::Size& size, int i) {
    const int x = (i % 2 == 0) ? legend_gap : options.width - legend_gap - size.width;
    const int y = (i < 2) ? y_top : options.height - legend_gap - size.height;
    return cv::Point(x, y);
  };
  // Of the corners (0 top left, 1 top right, 2 bottom left, 3 bottom right) in `order`, the first
  // where a box hides the least, away from `taken`; sets `ink`.
  const auto place = [&](const cv::Size& size, const std::array<int, 4>& order,
                         const cv::Rect& taken, std::size_t& ink) {
    std::optional<cv::Point> best;
    ink = std::numeric_limits<std::size_t>::max();
    for (const int i : order) {
      const cv::Rect r(cornerOf(size, i), size);
      if ((r & taken).area() > 0) continue;
      const std::size_t n = inkIn(image, r);
      if (n < ink) ink = n, best = r.tl();
    }
    return best;
  };
  const AxesBox axes(options.width, options.height, font);
  // In a small picture the triad and the bar would crowd out the map.
  const bool draw_axes = options.axes && std::min(options.width, options.height) >= kMinAxesPx;
  std::optional<cv::Point> legend_at, axes_at;
  std::size_t legend_ink = 0, axes_ink = 0;
  if (options.legend) legend_at = place(legend.size, {0, 1, 2, 3}, cv::Rect(), legend_ink);
  const cv::Rect legend_box = legend_at ? cv::Rect(*legend_at, legend.size) : cv::Rect();
  if (draw_axes) axes_at = place(axes.size, {2, 3, 1, 0}, legend_box, axes_ink);
  const bool crowded =
      (legend_at && legend_ink > static_cast<std::size_t>(legend.size.area()) / 100) ||
      (draw_axes && (!axes_at || axes_ink > static_cast<std::size_t>(axes.size.area()) / 100));
  if (crowded && !options.look_at && options.zoom <= 1.0 && !options.frame_points) {
    const cv::Size l = options.legend ? legend.size : cv::Size();
    const cv::Size a = draw_axes ? axes.size : cv::Size();
    const int keep_left = std::max(l.width, a.width) + legend_gap;
    const int keep_top = l.height > 0 ? l.height + legend_gap : 0;
    const int keep_bottom = a.height > 0 ? a.height + legend_gap : 0;
    const double avail_w = options.width - 2.0 * margin,
                 avail_h = options.height - 2.0 * margin - title_h;
    const bool left_holds_both = l.height + a.height + 3 * legend_gap <= options.height - title_h;
    const double scale_left =
        left_holds_both ? std::min((avail_w - keep_left) / extent_m.x(), avail_h / extent_m.y())
                        : 0.0;
    const double scale_strips =
        std::min(avail_w / extent_m.x(), (avail_h - keep_top - keep_bottom) / extent_m.y());
    if (scale_left >= scale_strips)
      paint(keep_left, 0, 0, 0.6, 1.0);
    else
      paint(0, keep_top, keep_bottom, 0.6, 1.0);
    if (options.legend) legend_at = cornerOf(legend.size, 0);
    if (draw_axes) axes_at = cornerOf(axes.size, 2);
  }
  out.camera = cam;
  if (axes_at) {
    out.stats.axes_px = {axes_at->x, axes_at->y, axes.size.width, axes.size.height};
    out.stats.scale_bar_m = axes.barLength(cam);
  }

  // Title, legend, axes.
  if (!options.title.empty()) {
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(options.title, kFont, 1.4 * font, 2, &baseline);
    cv::putText(image, options.title, {(options.width - ts.width) / 2, margin / 2 + ts.height},
                kFont, 1.4 * font, kTextColour, 2, cv::LINE_AA);
  }
  if (legend_at) {
    legend.draw(image, *legend_at, cam, faces, out.stats.sizes, options.path_width_px);
    out.stats.legend_px = {legend_at->x, legend_at->y, legend.size.width, legend.size.height};
  }
  if (axes_at) axes.draw(image, *axes_at, cam);
  if (options.progress) options.progress(1.0);

  out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

void writePng(const RenderResult& picture, const std::filesystem::path& file) {
  requirePngName(file);
  if (picture.width <= 0 || picture.height <= 0 ||
      picture.bgr.size() != static_cast<std::size_t>(picture.width) * picture.height * 3)
    throw Error("the picture is empty or inconsistent: " + std::to_string(picture.width) + "x" +
                    std::to_string(picture.height) + " px with " +
                    std::to_string(picture.bgr.size()) + " bytes",
                Location{file.string(), std::nullopt, {}});
  const cv::Mat image(picture.height, picture.width, CV_8UC3,
                      const_cast<std::uint8_t*>(picture.bgr.data()));
  // Encoded in memory and written with plain system calls: a failed write says why.
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 3}))
    throw Error("OpenCV could not encode the picture", Location{file.string(), std::nullopt, {}});
  writeAtomically(file, [&](const std::filesystem::path& tmp) {
    writeFileBytes(tmp, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    return true;
  });
}

RenderStats renderToPng(const octomap::OcTree& tree, const ProcessPath* path,
                        const RenderOptions& options, const std::filesystem::path& file) {
  requirePngName(file);  // before the work, not after
  RenderResult picture = render(tree, path, options);
  writePng(picture, file);
  return picture.stats;
}

}  // namespace cellmap::render
