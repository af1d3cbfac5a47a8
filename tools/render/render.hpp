#pragma once
/// The picture of an octree (the paper's Fig. 3): every occupied leaf as a flat-shaded cube
/// coloured by its voxel size, a legend of the sizes with their leaf counts, solids (collision
/// shapes: a robot at a joint vector) among the cubes, depth-correct, and the process path drawn
/// on top, an x/y/z axis triad and a scale bar in a corner. Orthographic camera from an azimuth
/// and an elevation, fitted by default to everything drawn: the occupied leaves (not the free or
/// unknown space), the path, the solids and the points. Used by `cellmap render`.
#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/process_path.hpp"
#include "stages/collision/shapes.hpp"

namespace cellmap::render {

/// A collision shape drawn into the picture (placed in the world: its pose is T_world_shape),
/// shaded per pixel from its surface normal, hidden where a voxel or another solid lies in front
/// of it, outlined where it meets something else.
struct Solid {
  collision::Shape shape;
  std::array<std::uint8_t, 3> rgb{170, 176, 188};  ///< base colour, {R, G, B}
};

/// Where the camera looks from and what goes into the picture. The defaults give an oblique view
/// from the front right, above, that fits the whole map.
struct RenderOptions {
  int width = 1600;   ///< picture width, px (16 … 16384)
  int height = 1200;  ///< picture height, px (16 … 16384)
  /// Direction the camera looks from, about the world z axis (z up), degrees; 0 looks from +x
  /// towards -x, 90 from +y.
  double azimuth_deg = 45.0;
  /// Height of the camera direction above the x-y plane, degrees in [-90, 90]; 90 looks straight
  /// down.
  double elevation_deg = 35.0;
  /// The world point (m) put at the picture's centre; by default the centre of the fitted scene.
  std::optional<Eigen::Vector3d> look_at;
  /// Magnification over the automatic fit (> 0): 2 shows half the extent, twice as large.
  double zoom = 1.0;
  bool legend = true;          ///< draw the box of voxel sizes, colours and leaf counts
  std::string title;           ///< drawn at the top when not empty (ASCII)
  double path_width_px = 4.0;  ///< width of the path's line, px (> 0)
  /// World points (m) drawn on top of the map as dots, under the path: e.g. a localized part's
  /// surface samples, to show how it sits in the scan. They enter the automatic fit.
  std::vector<Eigen::Vector3d> points;
  /// Fit the points alone (with a margin of half their extent all round) instead of everything
  /// drawn: a small part in a large scan. Needs points.
  bool frame_points = false;
  bool axes = true;       ///< draw the x/y/z axis triad and the scale bar in a corner
  double point_px = 2.0;  ///< diameter of those dots, px (> 0)
  /// Solids drawn among the cubes (e.g. RobotModel::worldShapes at some joint vectors), under
  /// the points and the path. They enter the automatic fit.
  std::vector<Solid> solids;
  /// Called now and then with the fraction of the work done, in [0, 1] (may be empty).
  std::function<void(double)> progress;

  /// Throws ConfigError naming the key and the rule.
  void validate() const;
};

/// One voxel size present among the occupied leaves, finest first.
struct VoxelSize {
  unsigned depth = 0;                 ///< octree depth of the leaves (16 = the map's resolution)
  double size_m = 0.0;                ///< edge length of the cube
  std::size_t leaves = 0;             ///< occupied leaves of this size
  std::array<std::uint8_t, 3> rgb{};  ///< their base colour, {R, G, B}; faces are shaded from it
  /// The colours the cube faces facing the camera are drawn in (up to 3), {R, G, B}.
  std::vector<std::array<std::uint8_t, 3>> face_rgb;
};

/// What was drawn, for the report and the tests.
struct RenderStats {
  std::size_t leaves_occupied = 0;  ///< occupied leaves in the tree
  std::size_t leaves_drawn = 0;     ///< of those, the ones that fall (partly) inside the picture
  std::vector<VoxelSize> sizes;     ///< finest first; the legend lists exactly these
  std::size_t waypoints_drawn = 0;  ///< waypoints of the path drawn on top
  std::size_t points_drawn = 0;     ///< RenderOptions::points that fall inside the picture
  /// The box of those points' pixels, as a share of the picture: the larger of its width over the
  /// picture's width and its height over the picture's height (0 without points).
  double points_share = 0.0;
  std::size_t solids_drawn = 0;  ///< RenderOptions::solids with at least one visible pixel
  std::size_t solid_pixels = 0;  ///< pixels showing a solid
  /// The legend's box in the picture, {x, y, width, height} px (all 0 without a legend). It sits
  /// in the corner where it covers the fewest drawn pixels.
  std::array<int, 4> legend_px{};
  /// The box of the axis triad and the scale bar, {x, y, width, height} px (all 0 without).
  std::array<int, 4> axes_px{};
  double scale_bar_m = 0.0;  ///< the scale bar's length (1, 2 or 5 times a power of ten), m
  /// What the automatic fit framed, for people ("the occupied voxels and the path"; ", centred
  /// at --look-at" when a look-at point centred the picture).
  std::string framed;
  double seconds = 0.0;  ///< wall time of render()
};

/// The orthographic camera that made the picture: pixel = centre_px + pixels_per_m *
/// (right·(p - origin), -up·(p - origin)); `towards_camera` is the viewing direction reversed.
struct Camera {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();           ///< world point at centre_px, m
  Eigen::Vector3d right = Eigen::Vector3d::UnitY();           ///< unit, world frame
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();              ///< unit, world frame
  Eigen::Vector3d towards_camera = Eigen::Vector3d::UnitX();  ///< unit, world frame
  double pixels_per_m = 1.0;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();

  /// The pixel (x right, y down; pixel centres at integers) a world point projects to.
  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector3d& p_world) const {
    const Eigen::Vector3d v = p_world - origin;
    return {centre_px.x() + pixels_per_m * right.dot(v), centre_px.y() - pixels_per_m * up.dot(v)};
  }
};

/// A rendered picture: rows top to bottom, 3 bytes per pixel in B, G, R order.
struct RenderResult {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> bgr;  ///< width * height * 3 bytes
  Camera camera;
  RenderStats stats;

  /// The pixel at column x, row y as {R, G, B}.
  [[nodiscard]] std::array<std::uint8_t, 3> rgbAt(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                           static_cast<std::size_t>(x)) *
                          3;
    return {bgr[i + 2], bgr[i + 1], bgr[i]};
  }
};

/// The colour of the path's line and waypoint dots, {R, G, B}.
inline constexpr std::array<std::uint8_t, 3> kPathRgb{228, 26, 28};
/// The colour of RenderOptions::points, {R, G, B}.
inline constexpr std::array<std::uint8_t, 3> kPointsRgb{214, 0, 214};
/// The colours of the axis triad's x, y and z arrows, {R, G, B}.
inline constexpr std::array<std::array<std::uint8_t, 3>, 3> kAxisRgb{
    {{220, 0, 0}, {0, 160, 0}, {0, 0, 230}}};
/// The background, {R, G, B}.
inline constexpr std::array<std::uint8_t, 3> kBackgroundRgb{255, 255, 255};

/// Draws the occupied leaves of `tree` (painter's order from an exact back-to-front octree
/// traversal, so no sorting), the solids among them (ray cast per pixel against a depth buffer
/// of the cubes' fronts, kept only when there are solids), and `path` on top (may be null; its
/// waypoints must be in the world frame). Throws InputError when the tree has no occupied leaf ("no
/// occupied voxel to draw") or the path is in the part frame; ConfigError for bad options.
[[nodiscard]] RenderResult render(const octomap::OcTree& tree, const ProcessPath* path,
                                  const RenderOptions& options);

/// Writes the picture as PNG, atomically. Throws ConfigError naming the file if its extension is
/// not .png, Error naming the file if it cannot be written.
void writePng(const RenderResult& picture, const std::filesystem::path& file);

/// render() then writePng(); returns what was drawn.
RenderStats renderToPng(const octomap::OcTree& tree, const ProcessPath* path,
                        const RenderOptions& options, const std::filesystem::path& file);

/// A voxel size for people: "25.6 mm", "204.8 mm", "50 mm".
[[nodiscard]] std::string formatSizeMm(double size_m);

/// A length for people, in mm below 1 m and in m from 1 m: "0.5 mm", "200 mm", "2 m".
[[nodiscard]] std::string formatLength(double length_m);

/// The longest 1, 2 or 5 times a power of ten that is at most `at_most_m` (> 0).
[[nodiscard]] double roundLength(double at_most_m);

}  // namespace cellmap::render
