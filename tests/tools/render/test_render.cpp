// The picture of an octree: sizes and colours, the painter's order, the path on top, the
// legend, errors that name the key or the file, and real maps.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/core/error.hpp"
#include "tests/support/test_support.hpp"
#include "tools/render/render.hpp"

namespace cellmap::render {
namespace {

using cellmap::test::TempDir;
using Eigen::Vector3d;
using Rgb = std::array<std::uint8_t, 3>;

constexpr double kRes = 0.1;

void occupy(octomap::OcTree& tree, const Vector3d& p) {
  for (int i = 0; i < 4; ++i) tree.updateNode(octomap::point3d(p.x(), p.y(), p.z()), true);
}

/// Occupies the aligned 2x2x2 block of finest voxels [0, 0.2)^3 + offset and prunes it into one
/// leaf of depth 15 (200 mm).
void occupyBlock(octomap::OcTree& tree, const Vector3d& corner) {
  for (int i = 0; i < 8; ++i)
    occupy(tree,
           corner + Vector3d((i & 1) ? 0.15 : 0.05, (i & 2) ? 0.15 : 0.05, (i & 4) ? 0.15 : 0.05));
}

/// One 200 mm leaf and three 100 mm leaves, plus a free voxel that must not be drawn.
octomap::OcTree twoSizeTree() {
  octomap::OcTree tree(kRes);
  occupyBlock(tree, Vector3d::Zero());
  occupy(tree, {0.55, 0.05, 0.05});
  occupy(tree, {0.45, 0.45, 0.05});
  occupy(tree, {0.05, 0.55, 0.25});
  tree.updateNode(octomap::point3d(-0.35f, -0.35f, 0.05f), false);
  tree.updateInnerOccupancy();
  tree.prune();
  return tree;
}

std::size_t countPixels(const RenderResult& r, const Rgb& c) {
  std::size_t n = 0;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) n += r.rgbAt(x, y) == c;
  return n;
}

std::size_t countAnyFace(const RenderResult& r, const VoxelSize& s) {
  std::size_t n = 0;
  for (const auto& c : s.face_rgb) n += countPixels(r, c);
  return n;
}

bool nearColour(const RenderResult& r, const Eigen::Vector2d& px, const Rgb& c, int radius) {
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int x = static_cast<int>(std::lround(px.x())) + dx;
      const int y = static_cast<int>(std::lround(px.y())) + dy;
      if (x >= 0 && y >= 0 && x < r.width && y < r.height && r.rgbAt(x, y) == c) return true;
    }
  return false;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

/// Occupied leaves whose centre projects into the legend box.
std::size_t leavesUnder(const octomap::OcTree& tree, const RenderResult& r) {
  const auto [x, y, w, h] = r.stats.legend_px;
  std::size_t n = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const Eigen::Vector2d p = r.camera.project({it.getX(), it.getY(), it.getZ()});
    n += p.x() >= x && p.x() < x + w && p.y() >= y && p.y() < y + h;
  }
  return n;
}

TEST(Render, TwoSizesAreCountedColouredAndDrawn) {
  const auto tree = twoSizeTree();
  RenderOptions opt;
  opt.width = 640;
  opt.height = 480;
  const RenderResult r = render(tree, nullptr, opt);

  ASSERT_EQ(r.width, 640);
  ASSERT_EQ(r.height, 480);
  ASSERT_EQ(r.bgr.size(), 640u * 480u * 3u);
  EXPECT_EQ(r.stats.leaves_occupied, 4u);
  EXPECT_EQ(r.stats.leaves_drawn, 4u);
  ASSERT_EQ(r.stats.sizes.size(), 2u);
  EXPECT_EQ(r.stats.sizes[0].depth, 16u);  // finest first
  EXPECT_NEAR(r.stats.sizes[0].size_m, 0.1, 1e-9);
  EXPECT_EQ(r.stats.sizes[0].leaves, 3u);
  EXPECT_EQ(r.stats.sizes[1].depth, 15u);
  EXPECT_NEAR(r.stats.sizes[1].size_m, 0.2, 1e-9);
  EXPECT_EQ(r.stats.sizes[1].leaves, 1u);
  EXPECT_NE(r.stats.sizes[0].rgb, r.stats.sizes[1].rgb);
  EXPECT_EQ(r.stats.sizes[0].face_rgb.size(), 3u);  // an oblique view shows three faces

  // Both sizes show up in their own colours, and each of the three faces is distinct.
  for (const auto& s : r.stats.sizes) {
    EXPECT_GT(countAnyFace(r, s), 200u) << formatSizeMm(s.size_m);
    EXPECT_NE(s.face_rgb[0], s.face_rgb[1]);
    EXPECT_NE(s.face_rgb[1], s.face_rgb[2]);
    EXPECT_NE(s.face_rgb[0], s.face_rgb[2]);
  }
  // The big cube is drawn where the centre of its top face projects.
  const auto& big = r.stats.sizes[1];
  const Eigen::Vector2d c = r.camera.project({0.1, 0.1, 0.2});
  const Rgb at =
      r.rgbAt(static_cast<int>(std::lround(c.x())), static_cast<int>(std::lround(c.y())));
  EXPECT_TRUE(at == big.face_rgb[0] || at == big.face_rgb[1] || at == big.face_rgb[2]);

  // The background dominates the corners away from the legend (top left).
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{639, 0}, {0, 479}, {639, 479}})
    EXPECT_EQ(r.rgbAt(x, y), kBackgroundRgb) << x << "," << y;
  EXPECT_GT(countPixels(r, kBackgroundRgb), r.width * r.height / 3u);
  // The free voxel is not drawn: the scene fits the occupied leaves only, so it is off the picture
  // or background where it would be.
  const Eigen::Vector2d free_px = r.camera.project({-0.35, -0.35, 0.05});
  if (free_px.x() >= 0 && free_px.y() >= 0 && free_px.x() < r.width && free_px.y() < r.height) {
    EXPECT_EQ(r.rgbAt(static_cast<int>(free_px.x()), static_cast<int>(free_px.y())),
              kBackgroundRgb);
  }
}

TEST(Render, DefaultViewFitsTheMapWithAMargin) {
  const auto tree = twoSizeTree();
  RenderOptions opt;
  opt.width = 800;
  opt.height = 600;
  opt.legend = false;
  const RenderResult r = render(tree, nullptr, opt);
  int x_lo = r.width, x_hi = -1, y_lo = r.height, y_hi = -1;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x)
      if (r.rgbAt(x, y) != kBackgroundRgb) {
        x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
        y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
      }
  ASSERT_GE(x_hi, 0);
  EXPECT_GT(x_lo, 5);
  EXPECT_GT(y_lo, 5);
  EXPECT_LT(x_hi, r.width - 6);
  EXPECT_LT(y_hi, r.height - 6);
  // It fills the picture in at least one direction.
  EXPECT_TRUE(x_hi - x_lo > 0.85 * r.width || y_hi - y_lo > 0.85 * r.height);
}

TEST(Render, NearerSmallCubesCoverAFartherBigOneAndFartherOnesHide) {
  // The big 200 mm cube at [0, 0.2)^3 and one 100 mm cube on its top face near the far edge:
  // a sort by cube centres would draw the big cube last and hide it.
  RenderOptions opt;
  opt.width = 400;
  opt.height = 400;
  opt.legend = false;
  {
    octomap::OcTree tree(kRes);
    occupyBlock(tree, Vector3d::Zero());
    occupy(tree, {0.05, 0.05, 0.25});
    tree.prune();
    const RenderResult r = render(tree, nullptr, opt);
    ASSERT_EQ(r.stats.sizes.size(), 2u);
    EXPECT_GT(countAnyFace(r, r.stats.sizes[0]), 100u) << "the small cube on top is hidden";
  }
  {
    // A small cube behind the big one's far corner is hidden by it.
    octomap::OcTree tree(kRes);
    occupyBlock(tree, Vector3d::Zero());
    occupy(tree, {-0.05, -0.05, -0.05});
    tree.prune();
    opt.look_at = Vector3d(0.1, 0.1, 0.1);
    const RenderResult r = render(tree, nullptr, opt);
    ASSERT_EQ(r.stats.sizes.size(), 2u);
    EXPECT_EQ(countAnyFace(r, r.stats.sizes[0]), 0u) << "the small cube behind shows through";
    EXPECT_GT(countAnyFace(r, r.stats.sizes[1]), 1000u);
  }
}

TEST(Render, PathIsDrawnOnTopWhereItProjects) {
  const auto tree = twoSizeTree();
  ProcessPath path;
  path.frame = ProcessPath::Frame::World;
  for (const Vector3d& p : {Vector3d(0.0, -0.1, 0.1), Vector3d(0.1, 0.1, 0.1),  // through the cube
                            Vector3d(0.6, 0.5, 0.3)}) {
    Waypoint w;
    w.position = p;
    path.waypoints.push_back(w);
  }
  RenderOptions opt;
  opt.width = 640;
  opt.height = 480;
  opt.legend = false;
  const RenderResult r = render(tree, &path, opt);
  EXPECT_EQ(r.stats.waypoints_drawn, 3u);
  for (const auto& w : path.waypoints)
    EXPECT_TRUE(nearColour(r, r.camera.project(w.position), kPathRgb, 1)) << w.position.transpose();
  // Mid-segment too, even the part inside the big cube: the path is never occluded.
  for (int s = 0; s + 1 < 3; ++s)
    for (double t : {0.25, 0.5, 0.75}) {
      const Vector3d p = (1 - t) * path.waypoints[s].position + t * path.waypoints[s + 1].position;
      EXPECT_TRUE(nearColour(r, r.camera.project(p), kPathRgb, 1)) << p.transpose();
    }
  // No path, no path colour.
  EXPECT_EQ(countPixels(render(tree, nullptr, opt), kPathRgb), 0u);
}

TEST(Render, PointsAreDrawnOnTopWhereTheyProject) {
  const auto tree = twoSizeTree();
  RenderOptions opt;
  opt.width = 640;
  opt.height = 480;
  opt.legend = false;
  EXPECT_EQ(countPixels(render(tree, nullptr, opt), kPointsRgb), 0u);
  opt.points = {Vector3d(0.1, 0.1, 0.2), Vector3d(0.0, 0.05, 0.1)};  // on and in the big cube
  opt.point_px = 5.0;
  const RenderResult r = render(tree, nullptr, opt);
  EXPECT_EQ(r.stats.points_drawn, 2u);
  for (const auto& p : opt.points)
    EXPECT_TRUE(nearColour(r, r.camera.project(p), kPointsRgb, 1)) << p.transpose();
  opt.points.push_back(Vector3d(0.0, std::nan(""), 0.0));
  EXPECT_THROW((void)render(tree, nullptr, opt), ConfigError);
}

TEST(Render, LegendAndTitleAddText) {
  const auto tree = twoSizeTree();
  RenderOptions opt;
  opt.width = 640;
  opt.height = 480;
  opt.legend = false;
  const RenderResult bare = render(tree, nullptr, opt);
  EXPECT_EQ(bare.stats.legend_px, (std::array<int, 4>{0, 0, 0, 0}));
  opt.legend = true;
  opt.title = "two sizes";
  const RenderResult full = render(tree, nullptr, opt);
  auto dark = [](const RenderResult& r, int x0, int x1, int y0, int y1) {
    std::size_t n = 0;
    for (int y = std::max(0, y0); y < std::min(r.height, y1); ++y)
      for (int x = std::max(0, x0); x < std::min(r.width, x1); ++x) {
        const Rgb c = r.rgbAt(x, y);
        n += c[0] < 90 && c[1] < 90 && c[2] < 90;
      }
    return n;
  };
  // The legend sits in a corner, inside the picture, and holds dark text; the title adds text at
  // the top centre.
  const auto [x, y, w, h] = full.stats.legend_px;
  EXPECT_GT(w, 50);
  EXPECT_GT(h, 30);
  EXPECT_GE(x, 0);
  EXPECT_GE(y, 0);
  EXPECT_LE(x + w, full.width);
  EXPECT_LE(y + h, full.height);
  EXPECT_TRUE(x < full.width / 4 || x + w > 3 * full.width / 4);
  EXPECT_TRUE(y < full.height / 4 || y + h > 3 * full.height / 4);
  EXPECT_GT(dark(full, x, x + w, y, y + h), dark(bare, x, x + w, y, y + h) + 50);
  EXPECT_GT(dark(full, 240, 400, 0, 40), dark(bare, 240, 400, 0, 40) + 20);
  EXPECT_EQ(leavesUnder(tree, full), 0u);
}

TEST(Render, LegendNeverHidesTheMapInASmallPicture) {
  // At 200 x 150 px the legend is large beside the map: the map is fitted beside it instead.
  const auto tree = twoSizeTree();
  RenderOptions opt;
  opt.width = 200;
  opt.height = 150;
  const RenderResult r = render(tree, nullptr, opt);
  EXPECT_GT(r.stats.legend_px[2], 0);
  EXPECT_EQ(leavesUnder(tree, r), 0u);
  EXPECT_EQ(r.stats.leaves_drawn, 4u);
}

TEST(Render, ManyViewpointsDrawEveryLeaf) {
  const auto tree = twoSizeTree();
  RenderOptions opt;
  opt.width = 320;
  opt.height = 240;
  for (double az : {0.0, 90.0, 200.0, -30.0})
    for (double el : {-90.0, -20.0, 0.0, 60.0, 90.0}) {
      opt.azimuth_deg = az;
      opt.elevation_deg = el;
      const RenderResult r = render(tree, nullptr, opt);
      EXPECT_EQ(r.stats.leaves_drawn, 4u) << az << " " << el;
      EXPECT_GT(countAnyFace(r, r.stats.sizes[1]), 50u) << az << " " << el;
    }
}

TEST(Render, ZoomAndLookAtCullWhatIsOutside) {
  const auto tree = twoSizeTree();
  RenderOptions opt;
  opt.width = 320;
  opt.height = 240;
  opt.zoom = 8.0;
  opt.look_at = Vector3d(0.1, 0.1, 0.1);
  const RenderResult r = render(tree, nullptr, opt);
  EXPECT_EQ(r.stats.leaves_occupied, 4u);
  EXPECT_LT(r.stats.leaves_drawn, 4u);
  EXPECT_GE(r.stats.leaves_drawn, 1u);
  const Eigen::Vector2d c = r.camera.project(*opt.look_at);
  EXPECT_NEAR(c.x(), 0.5 * (opt.width - 1), 1e-6);
  EXPECT_NEAR(c.y(), 0.5 * (opt.height - 1), 1e-6);
  // Huge cubes take the polygon path rather than a sprite; the picture is still mostly cube.
  EXPECT_GT(countAnyFace(r, r.stats.sizes[1]), r.width * r.height / 2u);
}

TEST(Render, SolidSurfacesHaveNoCracks) {
  // One layer of 60 x 60 finest voxels: at a non-integer number of pixels per voxel, whole-pixel
  // sprite placement must not open background cracks between neighbours.
  octomap::OcTree tree(kRes);
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) occupy(tree, {0.05 + 0.1 * i, 0.05 + 0.1 * j, 0.05});
  RenderOptions opt;
  opt.legend = false;
  for (int width : {176, 215, 331})
    for (double el : {90.0, 35.0, 10.0}) {
      opt.width = width;
      opt.height = width * 3 / 4;
      opt.elevation_deg = el;
      const RenderResult r = render(tree, nullptr, opt);
      std::size_t cracks = 0, inside = 0;
      for (int i = 20; i < 580; ++i)  // every pixel of the top surface, away from its rim
        for (int j = 20; j < 580; ++j) {
          const Eigen::Vector2d p = r.camera.project({0.01 * i, 0.01 * j, 0.1});
          const int x = static_cast<int>(std::lround(p.x()));
          const int y = static_cast<int>(std::lround(p.y()));
          if (x < 0 || y < 0 || x >= r.width || y >= r.height) continue;
          ++inside;
          cracks += r.rgbAt(x, y) == kBackgroundRgb;
        }
      EXPECT_GT(inside, 100000u);
      EXPECT_EQ(cracks, 0u) << "width " << width << ", elevation " << el;
    }
}

TEST(Render, AMillionLeavesInWellUnderAMinute) {
  // A 3-D checkerboard of finest voxels never prunes: 127^3 / 2 = 1,024,192 occupied leaves.
  octomap::OcTree tree(0.02);
  std::size_t n = 0;
  for (int x = 0; x < 127; ++x)
    for (int y = 0; y < 127; ++y)
      for (int z = 0; z < 127; ++z)
        if ((x + y + z) % 2 == 0) {
          tree.updateNode(octomap::OcTreeKey(32768 + x, 32768 + y, 32768 + z), true, true);
          ++n;
        }
  tree.updateInnerOccupancy();
  const RenderResult r = render(tree, nullptr, {});
  EXPECT_EQ(r.stats.leaves_drawn, n);
  std::cout << n << " occupied leaves drawn in " << r.stats.seconds
            << " s (measured, not asserted)\n";
}

/// True if the pixel is `c` shaded (scaled by some factor): zero where c is zero, not elsewhere.
bool shadeOf(const Rgb& px, const Rgb& c) {
  for (int i = 0; i < 3; ++i)
    if ((c[i] == 0) != (px[i] == 0)) return false;
  return true;
}

/// The pixel where p projects; the background outside the picture.
Rgb at(const RenderResult& r, const Vector3d& p) {
  const Eigen::Vector2d px = r.camera.project(p);
  const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
  return x >= 0 && y >= 0 && x < r.width && y < r.height ? r.rgbAt(x, y) : kBackgroundRgb;
}

std::size_t countShaded(const RenderResult& r, const Rgb& c) {
  std::size_t n = 0;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) n += shadeOf(r.rgbAt(x, y), c);
  return n;
}

Solid solid(collision::Geometry g, const Vector3d& at, const Rgb& rgb,
            const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Solid s;
  s.shape.geometry = std::move(g);
  s.shape.pose.linear() = R;
  s.shape.pose.translation() = at;
  s.rgb = rgb;
  return s;
}

collision::ConvexHull cubeHull(double half) {
  collision::ConvexHull h;
  for (int i = 0; i < 8; ++i)
    h.vertices.emplace_back((i & 1) ? half : -half, (i & 2) ? half : -half, (i & 4) ? half : -half);
  // Two outward, counter-clockwise triangles per face.
  h.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return h;
}

constexpr Rgb kGreen{0, 200, 0}, kBlue{0, 0, 200}, kRed{200, 0, 0}, kYellow{200, 200, 0};

// Each kind of shape shows up, shaded, where it projects, about as large as it is, and joins the
// automatic fit (they stand beside the map, outside its extent).
TEST(Render, SolidsOfEveryKindAreDrawnWhereTheyProject) {
  octomap::OcTree tree(kRes);
  occupy(tree, {0.05, 0.05, 0.05});
  tree.updateInnerOccupancy();
  RenderOptions opt;
  opt.width = 800;
  opt.height = 600;
  opt.legend = false;
  const Eigen::Matrix3d tilted =
      Eigen::AngleAxisd(0.6, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  opt.solids = {solid(collision::Sphere{0.1}, {0.8, 0, 0}, kGreen),
                solid(collision::Capsule{0.05, 0.4}, {0, 0.8, 0}, kBlue, tilted),
                solid(collision::Box{Vector3d(0.2, 0.1, 0.3)}, {-0.8, 0, 0}, kRed, tilted),
                solid(cubeHull(0.1), {0, -0.8, 0}, kYellow, tilted)};
  const RenderResult r = render(tree, nullptr, opt);
  EXPECT_EQ(r.stats.solids_drawn, 4u);
  for (const auto& s : opt.solids) {
    EXPECT_TRUE(shadeOf(at(r, s.shape.pose.translation()), s.rgb)) << int(s.rgb[0]);
    EXPECT_FALSE(shadeOf(at(r, s.shape.pose.translation() + Vector3d(0, 0, 0.45)), s.rgb));
  }
  // The sphere's disc: pi r^2 in pixels (its outline included).
  const double disc = M_PI * std::pow(0.1 * r.camera.pixels_per_m, 2);
  EXPECT_NEAR(static_cast<double>(countShaded(r, kGreen)), disc, 0.05 * disc);
  // The hull and the box of the same pose and size cover the same pixels.
  opt.solids = {solid(collision::Box{Vector3d::Constant(0.2)}, {0, -0.8, 0}, kRed, tilted),
                solid(cubeHull(0.1), {0.8, 0, 0}, kYellow, tilted)};
  const RenderResult same = render(tree, nullptr, opt);
  const double box_px = static_cast<double>(countShaded(same, kRed));
  EXPECT_GT(box_px, 1000.0);
  EXPECT_NEAR(static_cast<double>(countShaded(same, kYellow)), box_px, 0.02 * box_px);
  // Lit from above: a sphere's top is brighter than its bottom.
  const RenderResult one = [&] {
    opt.solids = {solid(collision::Sphere{0.1}, {0.8, 0, 0}, kGreen)};
    return render(tree, nullptr, opt);
  }();
  EXPECT_GT(at(one, {0.8, 0, 0.08})[1], at(one, {0.8, 0, -0.08})[1]);
}

// Depth-correct against the cubes: a ball behind a voxel (seen from the camera) is hidden, in
// front of it covers it, and one through it shows only its near half.
TEST(Render, SolidsAreHiddenByAVoxelInFrontAndHideOnesBehind) {
  octomap::OcTree tree(kRes);
  occupyBlock(tree, Vector3d::Zero());  // one 200 mm voxel about (0.1, 0.1, 0.1)
  tree.updateInnerOccupancy();
  tree.prune();
  const Vector3d centre(0.1, 0.1, 0.1);
  RenderOptions opt;
  opt.width = 600;
  opt.height = 450;
  opt.legend = false;
  opt.look_at = centre;
  opt.zoom = 0.5;
  opt.axes = false;  // its green arrow is a shade of green
  const auto towards = [&] {
    const double az = opt.azimuth_deg * M_PI / 180, el = opt.elevation_deg * M_PI / 180;
    return Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  }();
  opt.solids = {solid(collision::Sphere{0.05}, centre - 0.4 * towards, kGreen)};
  const RenderResult behind = render(tree, nullptr, opt);
  EXPECT_EQ(behind.stats.solids_drawn, 0u);
  EXPECT_EQ(behind.stats.solid_pixels, 0u);
  EXPECT_EQ(countShaded(behind, kGreen), 0u);

  opt.solids = {solid(collision::Sphere{0.05}, centre + 0.4 * towards, kGreen)};
  const RenderResult before = render(tree, nullptr, opt);
  EXPECT_EQ(before.stats.solids_drawn, 1u);
  EXPECT_TRUE(shadeOf(at(before, centre), kGreen));
  const double disc = M_PI * std::pow(0.05 * before.camera.pixels_per_m, 2);
  EXPECT_NEAR(static_cast<double>(before.stats.solid_pixels), disc, 0.05 * disc);

  // A ball of 150 mm radius about the cube's centre pokes out through the middle of its faces
  // (100 mm away) but not at its corners (173 mm): the corners' tips hide some of it (the front
  // one where the centre projects), the bump
  // above the top face shows.
  opt.solids = {solid(collision::Sphere{0.15}, centre, kGreen)};
  const RenderResult through = render(tree, nullptr, opt);
  const double whole = M_PI * std::pow(0.15 * through.camera.pixels_per_m, 2);
  EXPECT_GT(static_cast<double>(through.stats.solid_pixels), 0.05 * whole);
  EXPECT_LT(static_cast<double>(through.stats.solid_pixels), 0.97 * whole);
  EXPECT_FALSE(shadeOf(at(through, centre + 0.1 * towards.cwiseSign()), kGreen));
  EXPECT_TRUE(shadeOf(at(through, centre + Vector3d(0, 0, 0.13)), kGreen));

  // Two solids: the nearer one wins where they overlap.
  opt.solids = {solid(collision::Sphere{0.05}, centre + 0.4 * towards, kGreen),
                solid(collision::Sphere{0.05}, centre + 0.6 * towards, kBlue)};
  EXPECT_TRUE(shadeOf(at(render(tree, nullptr, opt), centre), kBlue));
}

TEST(Render, BadSolidsNameTheKey) {
  octomap::OcTree tree(kRes);
  occupy(tree, {0.05, 0.05, 0.05});
  tree.updateInnerOccupancy();
  RenderOptions opt;
  for (const Solid& bad :
       {solid(collision::Sphere{0.0}, Vector3d::Zero(), kGreen),
        solid(collision::Capsule{0.1, std::nan("")}, Vector3d::Zero(), kGreen),
        solid(collision::Box{Vector3d(0.1, -0.1, 0.1)}, Vector3d::Zero(), kGreen),
        solid(collision::Sphere{0.1}, Vector3d(0, std::nan(""), 0), kGreen),
        solid(collision::ConvexHull{}, Vector3d::Zero(), kGreen)}) {
    opt.solids = {bad};
    const std::string e = errorOf([&] { (void)render(tree, nullptr, opt); });
    EXPECT_NE(e.find("solids"), std::string::npos) << e;
  }
}

TEST(Render, EmptyTreeIsAnError) {
  octomap::OcTree none(kRes);
  EXPECT_NE(errorOf([&] { (void)render(none, nullptr, {}); }).find("no occupied voxel to draw"),
            std::string::npos);
  octomap::OcTree free_only(kRes);
  free_only.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), false);
  const std::string msg = errorOf([&] { (void)render(free_only, nullptr, {}); });
  EXPECT_NE(msg.find("no occupied voxel to draw"), std::string::npos) << msg;
  EXPECT_THROW((void)render(free_only, nullptr, {}), InputError);
}

TEST(Render, BadOptionsNameTheKey) {
  const auto tree = twoSizeTree();
  auto expectKey = [&](RenderOptions opt, const std::string& key) {
    const std::string msg = errorOf([&] { (void)render(tree, nullptr, opt); });
    EXPECT_EQ(msg.rfind(key + ":", 0), 0u) << msg;
    EXPECT_THROW(opt.validate(), ConfigError);
  };
  RenderOptions o;
  o.width = 0;
  expectKey(o, "width");
  o = {};
  o.height = -3;
  expectKey(o, "height");
  o = {};
  o.elevation_deg = 91;
  expectKey(o, "elevation_deg");
  o = {};
  o.elevation_deg = std::nan("");
  expectKey(o, "elevation_deg");
  o = {};
  o.zoom = 0;
  expectKey(o, "zoom");
  o = {};
  o.azimuth_deg = INFINITY;
  expectKey(o, "azimuth_deg");
  o = {};
  o.path_width_px = 0;
  expectKey(o, "path_width_px");
  EXPECT_NO_THROW(RenderOptions{}.validate());
}

TEST(Render, PartFramePathIsRefused) {
  const auto tree = twoSizeTree();
  ProcessPath path;
  path.frame = ProcessPath::Frame::Part;
  path.waypoints.resize(2);
  const std::string msg = errorOf([&] { (void)render(tree, &path, {}); });
  EXPECT_NE(msg.find("part frame"), std::string::npos) << msg;
}

TEST(Render, PngReadsBackAtTheRequestedSizeAndOtherNamesAreRefused) {
  const TempDir dir;
  const auto tree = twoSizeTree();
  RenderOptions opt;
  opt.width = 300;
  opt.height = 200;
  const auto file = dir / "out/map.png";
  const RenderStats stats = renderToPng(tree, nullptr, opt, file);
  EXPECT_EQ(stats.leaves_drawn, 4u);
  const cv::Mat back = cv::imread(file.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, 300);
  EXPECT_EQ(back.rows, 200);
  // Lossless: the file holds exactly the pixels rendered.
  const RenderResult r = render(tree, nullptr, opt);
  ASSERT_TRUE(back.isContinuous());
  EXPECT_EQ(std::vector<std::uint8_t>(back.data, back.data + back.total() * 3), r.bgr);
  // No temporary is left beside it.
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "out"))
    files += e.is_regular_file();
  EXPECT_EQ(files, 1u);

  for (const std::string name : {"map.jpg", "map", "map.png.tmp"}) {
    const std::string msg = errorOf([&] { writePng(r, dir / name); });
    EXPECT_NE(msg.find(name), std::string::npos) << msg;
    EXPECT_NE(msg.find(".png"), std::string::npos) << msg;
    EXPECT_FALSE(std::filesystem::exists(dir / name));
    EXPECT_THROW(renderToPng(tree, nullptr, opt, dir / name), ConfigError);
  }
  EXPECT_NO_THROW(writePng(r, dir / "UPPER.PNG"));
}

TEST(Render, SizesAreWrittenInMillimetres) {
  EXPECT_EQ(formatSizeMm(0.0256), "25.6 mm");
  EXPECT_EQ(formatSizeMm(0.2048), "204.8 mm");
  EXPECT_EQ(formatSizeMm(0.05), "50 mm");
  EXPECT_EQ(formatSizeMm(0.0032), "3.2 mm");
  EXPECT_EQ(formatSizeMm(0.00125), "1.25 mm");
}

TEST(Render, LengthsAreWrittenInMillimetresBelowAMetreAndRoundedOneTwoFive) {
  EXPECT_EQ(formatLength(0.0005), "0.5 mm");
  EXPECT_EQ(formatLength(0.2), "200 mm");
  EXPECT_EQ(formatLength(2.0), "2 m");
  EXPECT_DOUBLE_EQ(roundLength(0.37), 0.2);
  EXPECT_DOUBLE_EQ(roundLength(0.6), 0.5);
  EXPECT_DOUBLE_EQ(roundLength(0.19), 0.1);
  EXPECT_DOUBLE_EQ(roundLength(2.0), 2.0);
  EXPECT_NEAR(roundLength(0.00042), 0.0002, 1e-15);
  EXPECT_EQ(formatLength(roundLength(0.00042)), "0.2 mm");
}

/// The bounding box of the pixels in `rect` that are not background, as {x_lo, y_lo, x_hi, y_hi}.
std::array<int, 4> inkBox(const RenderResult& r, const std::array<int, 4>& skip) {
  std::array<int, 4> box{r.width, r.height, -1, -1};
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const bool skipped =
          x >= skip[0] && x < skip[0] + skip[2] && y >= skip[1] && y < skip[1] + skip[3];
      if (skipped || r.rgbAt(x, y) == kBackgroundRgb) continue;
      box = {std::min(box[0], x), std::min(box[1], y), std::max(box[2], x), std::max(box[3], y)};
    }
  return box;
}

TEST(Render, TheOccupiedBoxFillsThePictureAndTheAxesAndScaleBarSitInACorner) {
  // A small part (a 60 mm block of 10 mm voxels) far from the origin, in a map whose free space
  // reaches 2 m: the picture fits the occupied voxels, not the known space or the origin.
  octomap::OcTree tree(0.01);
  for (double x = 1.5; x < 1.56; x += 0.01)
    for (double y = -0.8; y < -0.74; y += 0.01)
      for (double z = 0.3; z < 0.36; z += 0.01)
        tree.updateNode(octomap::point3d(float(x + 0.005), float(y + 0.005), float(z + 0.005)),
                        true);
  for (double x = -0.5; x < 2.0; x += 0.1)
    tree.updateNode(octomap::point3d(float(x), 1.0f, 0.0f), false);
  tree.updateInnerOccupancy();
  RenderOptions opt;
  opt.width = 640;
  opt.height = 480;
  opt.legend = false;
  const RenderResult r = render(tree, nullptr, opt);
  EXPECT_EQ(r.stats.framed, "the occupied voxels");
  const auto [ax, ay, aw, ah] = r.stats.axes_px;
  ASSERT_GT(aw, 0);
  ASSERT_GT(ah, 0);
  // (a) the drawn voxels (outside the axes' box) span at least half the width or the height.
  const auto box = inkBox(r, r.stats.axes_px);
  ASSERT_GE(box[2], 0);
  const double w_share = double(box[2] - box[0] + 1) / r.width,
               h_share = double(box[3] - box[1] + 1) / r.height;
  EXPECT_TRUE(w_share >= 0.5 || h_share >= 0.5) << w_share << " x " << h_share;
  // (b) the triad's red, green and blue arrows and the dark scale bar in the axes' box, a corner.
  EXPECT_TRUE(ax < r.width / 4 || ax + aw > 3 * r.width / 4);
  EXPECT_TRUE(ay < r.height / 4 || ay + ah > 3 * r.height / 4);
  std::array<std::size_t, 3> axis_px{};
  std::size_t dark = 0;
  for (int y = ay; y < ay + ah; ++y)
    for (int x = ax; x < ax + aw; ++x) {
      const Rgb c = r.rgbAt(x, y);
      for (std::size_t k = 0; k < 3; ++k) axis_px[k] += c == kAxisRgb[k];
      dark += c[0] < 90 && c[1] < 90 && c[2] < 90;
    }
  for (std::size_t k = 0; k < 3; ++k) EXPECT_GT(axis_px[k], 20u) << "axis " << k;
  EXPECT_GT(dark, 60u);  // the bar and its label
  // The bar is a round length of at most 15 % of the width: the block is 60 mm, so mm.
  EXPECT_GT(r.stats.scale_bar_m, 0.0);
  EXPECT_LE(r.stats.scale_bar_m * r.camera.pixels_per_m, 0.15 * r.width + 1);
  EXPECT_GE(r.stats.scale_bar_m * r.camera.pixels_per_m, 0.05 * r.width);
  EXPECT_DOUBLE_EQ(roundLength(r.stats.scale_bar_m), r.stats.scale_bar_m);

  opt.axes = false;
  const RenderResult bare = render(tree, nullptr, opt);
  EXPECT_EQ(bare.stats.axes_px, (std::array<int, 4>{0, 0, 0, 0}));
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(countPixels(bare, kAxisRgb[k]), 0u);
}

TEST(Render, ThePointsEnterTheFitAndCanBeFramedAlone) {
  const auto tree = twoSizeTree();  // within [0, 0.6]^2 x [0, 0.3]
  RenderOptions opt;
  opt.width = 640;
  opt.height = 480;
  opt.legend = false;
  // Points 3 m away: the default fit takes them in, so they are all drawn.
  opt.points = {Vector3d(3.0, 3.0, 0.0), Vector3d(3.3, 3.0, 0.3)};
  const RenderResult all = render(tree, nullptr, opt);
  EXPECT_EQ(all.stats.points_drawn, 2u);
  EXPECT_EQ(all.stats.leaves_drawn, 4u);
  EXPECT_EQ(all.stats.framed, "the occupied voxels and the part's dots");
  EXPECT_LT(all.stats.points_share, 0.2);
  // Framed alone (with a margin of half their extent), they span about half the picture.
  opt.frame_points = true;
  const RenderResult part = render(tree, nullptr, opt);
  EXPECT_EQ(part.stats.points_drawn, 2u);
  EXPECT_GT(part.stats.points_share, 0.4);
  EXPECT_LT(part.stats.points_share, 0.6);
  EXPECT_EQ(part.stats.leaves_drawn, 0u);
}

TEST(Render, ProgressIsReportedUpToTheEnd) {
  const auto tree = twoSizeTree();
  RenderOptions opt;
  opt.width = 320;
  opt.height = 240;
  std::vector<double> seen;
  opt.progress = [&](double f) { seen.push_back(f); };
  (void)render(tree, nullptr, opt);
  ASSERT_FALSE(seen.empty());
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);
  for (double f : seen) {
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
  }
}

std::unique_ptr<octomap::OcTree> readTree(const std::filesystem::path& file) {
  auto tree = std::make_unique<octomap::OcTree>(0.1);
  if (!tree->readBinary(file.string())) return nullptr;
  return tree;
}

TEST(RenderRealMap, Geb079IsDrawn) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "octomaps");
  const auto tree = readTree(data / "geb079.bt");
  ASSERT_TRUE(tree);
  const TempDir dir;
  const RenderStats s = renderToPng(*tree, nullptr, {}, dir / "geb079.png");
  EXPECT_GT(s.leaves_drawn, 0u);
  EXPECT_EQ(s.leaves_drawn, s.leaves_occupied);  // the default view fits the whole map
  EXPECT_TRUE(std::filesystem::exists(dir / "geb079.png"));
  std::cout << "geb079.bt: " << tree->size() << " nodes, " << s.leaves_drawn
            << " occupied leaves drawn in " << s.seconds << " s\n";
}

TEST(RenderRealMap, Fr078TidyupTime) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "octomaps");
  const auto tree = readTree(data / "fr_078_tidyup.bt");
  ASSERT_TRUE(tree);
  const RenderResult r = render(*tree, nullptr, {});
  EXPECT_GT(r.stats.leaves_drawn, 0u);
  std::cout << "fr_078_tidyup.bt: " << tree->size() << " nodes, " << r.stats.leaves_drawn
            << " occupied leaves drawn in " << r.stats.seconds << " s (measured, not asserted)\n";
}

}  // namespace
}  // namespace cellmap::render
