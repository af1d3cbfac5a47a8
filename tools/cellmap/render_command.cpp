#include "tools/cellmap/render_command.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/process_path_io.hpp"
#include "pipeline/progress.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/localization/model.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/profiles/point_file.hpp"
#include "tools/cellmap/cli_units.hpp"
#include "tools/cellmap/render_robot.hpp"
#include "tools/render/render.hpp"

namespace cellmap::cli {

namespace fs = std::filesystem;

struct RenderCommand::Args {
  std::string map, path, out, model, pose, units = "m", cloud_units = "m", frame = "all";
  std::vector<std::string> cloud_voxel, model_spacing, azimuth, elevation, look_at;
  bool fill_openings = false;
  render::RenderOptions options;
  RenderRobotArgs robot;
};

namespace {

constexpr const char* kCloudVoxelDefault = "2 mm";
/// The default --model-spacing: this share of the mesh's diagonal, at most kMaxAutoSpacing_m, so
/// that a small part gets as many dots as a large one.
constexpr double kAutoSpacingShare = 1.0 / 80.0;
constexpr double kMaxAutoSpacing_m = 0.012;

/// The progress bar of a step that may take long: drawn once the step has run for a second.
class SlowProgress {
 public:
  explicit SlowProgress(std::string label) : line_(std::move(label), true) {}
  void operator()(double fraction) {
    if (std::chrono::steady_clock::now() - start_ >= std::chrono::seconds(1))
      line_.update(fraction);
  }
  void finish() { line_.finish(); }

 private:
  ProgressLine line_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// A scan as an octree: every voxel holding a point occupied (no rays: nothing is carved free).
std::unique_ptr<octomap::OcTree> scanTree(const std::string& file, double scale, double voxel_m) {
  if (!(voxel_m >= kMinResolution_m && voxel_m <= kMaxResolution_m)) {
    throw ConfigError("must be a length within [1 um, 100 m], got " + render::formatLength(voxel_m),
                      Location{"--cloud-voxel", std::nullopt, {}});
  }
  const std::vector<Eigen::Vector3d> points = readPoints(file, scale);
  // OctoMap's 16-bit keys reach +-voxel * 2^15 around the origin: a point beyond is dropped,
  // and a cloud all beyond would be drawn as nothing. Refuse, naming the voxel that fits.
  double reach = 0.0;
  for (const Eigen::Vector3d& p : points) reach = std::max(reach, p.cwiseAbs().maxCoeff());
  if (reach >= voxel_m * 32767.0) {
    char numbers[160];
    std::snprintf(numbers, sizeof numbers,
                  " reaches %.4g m from the origin; a voxel covers "
                  "+-32767 voxels): use at least %.3g mm",
                  reach, reach / 32767.0 * 1.0001 * 1e3);
    // A cloud in mm read as metres spans hundreds of "metres": name that mistake too.
    const std::string hint = scale == 1.0 && reach > 100.0
                                 ? ", or --cloud-units mm if the points are in millimetres"
                                 : "";
    throw ConfigError("a voxel of " + render::formatLength(voxel_m) +
                          " is too small for the cloud's extent (" + file + numbers + hint,
                      Location{"--cloud-voxel", std::nullopt, {}});
  }
  auto tree = std::make_unique<octomap::OcTree>(voxel_m);
  SlowProgress progress("render: voxels of the scan");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    tree->updateNode(octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                      static_cast<float>(p.z())),
                     true, true);
    if (i % 4096 == 0) progress(double(i) / double(points.size()));
  }
  progress.finish();
  tree->updateInnerOccupancy();
  return tree;
}

}  // namespace

RenderCommand::RenderCommand(CLI::App& app) : args_(std::make_unique<Args>()) {
  Args& a = *args_;
  sub_ = app.add_subcommand(
      "render",
      "a picture of a map: occupied voxels as cubes coloured by size (the paper's Fig. 3)");
  sub_->add_option("MAP", a.map,
                   "an OctoMap (.bt or .ot), or a scan (.pcd or .ply) drawn as the voxels it hits")
      ->required();
  sub_->add_option("--cloud-voxel", a.cloud_voxel,
                   std::string("a scan's voxel size, a length with its unit (default ") +
                       kCloudVoxelDefault + ")")
      ->expected(1, 2);
  sub_->add_option("--cloud-units", a.cloud_units, "units of a scan's points")
      ->check(CLI::IsMember({"m", "mm"}))
      ->capture_default_str();
  sub_->add_option("--path", a.path, "a process path to draw on top (frame: world)");
  sub_->add_option("-o,--output", a.out, "the picture (.png)")->required();
  sub_->add_option("--width", a.options.width, "px")->capture_default_str();
  sub_->add_option("--height", a.options.height, "px")->capture_default_str();
  sub_->add_option("--azimuth", a.azimuth,
                   "view direction about z, an angle with its unit (default 45 deg; 0 deg looks "
                   "from +x)")
      ->expected(1, 2);
  sub_->add_option("--elevation", a.elevation,
                   "view elevation, an angle with its unit (default 35 deg; 90 deg: from above)")
      ->expected(1, 2);
  sub_->add_option("--zoom", a.options.zoom, "magnification over the automatic fit")
      ->capture_default_str();
  sub_->add_option("--look-at", a.look_at,
                   "the world point at the picture's centre: X Y Z, lengths with units "
                   "(0 0 0.5 m, or 0m 0m 500mm), in the world whatever --cloud-units says")
      ->expected(3, 4);
  sub_->add_option("--title", a.options.title, "a title at the top");
  sub_->add_option("--model", a.model,
                   "a part's mesh (STL/PLY/OBJ) drawn as dots on top, placed by --pose");
  sub_->add_option("--pose", a.pose, "the part's pose (YAML with T_world_part, m)");
  sub_->add_option("--model-units", a.units, "units of the mesh's vertices")
      ->check(CLI::IsMember({"m", "mm"}))
      ->capture_default_str();
  sub_->add_option("--model-spacing", a.model_spacing,
                   "mean distance of the mesh's dots, a length with its unit (default: 1/80 of "
                   "the mesh's diagonal, at most 12 mm)")
      ->expected(1, 2);
  sub_->add_option("--frame", a.frame,
                   "what the picture fits: all (the occupied voxels, the path, the robot and the "
                   "part's dots) or part (the part's dots with a margin; needs --model)")
      ->check(CLI::IsMember({"all", "part"}))
      ->capture_default_str();
  sub_->add_flag("--fill-openings", a.fill_openings,
                 "close an open mesh first, as localization's fill_openings does (pieces of "
                 "twice --model-spacing)");
  addRenderRobotOptions(*sub_, a.robot);
}

RenderCommand::~RenderCommand() = default;

bool RenderCommand::chosen() const { return sub_->parsed(); }

int RenderCommand::run() const {
  Args a = *args_;
  // Every option first, before anything is read.
  const double cloud_voxel_m =
      length(a.cloud_voxel.empty() ? std::vector<std::string>{kCloudVoxelDefault} : a.cloud_voxel,
             "--cloud-voxel", "--cloud-voxel 2 mm");
  std::optional<double> model_spacing_m;
  if (!a.model_spacing.empty()) {
    model_spacing_m = length(a.model_spacing, "--model-spacing", "--model-spacing 2 mm");
    if (!(*model_spacing_m > 0.0))
      throw optionError("--model-spacing", "must be a positive length, e.g. --model-spacing 2 mm");
  }
  if (a.frame == "part" && a.model.empty())
    throw optionError("--frame", "--frame part fits the part's dots: it needs --model and --pose");
  a.options.frame_points = a.frame == "part";
  if (!a.azimuth.empty())
    a.options.azimuth_deg = angle(a.azimuth, "--azimuth", "--azimuth 30 deg") * 180.0 / M_PI;
  if (!a.elevation.empty()) {
    a.options.elevation_deg =
        angle(a.elevation, "--elevation", "--elevation 35 deg") * 180.0 / M_PI;
    if (!(std::abs(a.options.elevation_deg) <= 90.0 + 1e-9))
      throw optionError("--elevation", "must be within [-90, 90] deg (90 deg looks straight down)");
    a.options.elevation_deg = std::clamp(a.options.elevation_deg, -90.0, 90.0);  // rounding
  }
  if (!a.look_at.empty()) {
    // World metres, whatever the units of the scan's points.
    const auto v = lengths(a.look_at, 3, "--look-at", "--look-at 0 0 0.5 m");
    a.options.look_at = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  checkWritable(a.out, "-o");
  if (a.model.empty() != a.pose.empty())
    throw ConfigError("--model and --pose go together: the mesh and where it sits",
                      Location{a.model.empty() ? "--pose" : "--model", std::nullopt, {}});
  std::unique_ptr<octomap::OcTree> tree;
  std::string ext = fs::path(a.map).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".pcd" || ext == ".ply")
    tree = scanTree(a.map, a.cloud_units == "mm" ? 1e-3 : 1.0, cloud_voxel_m);
  else
    tree = readOctree(a.map);
  std::optional<ProcessPath> path;
  if (!a.path.empty()) path = readProcessPath(a.path);
  if (!a.model.empty()) {
    // The part's faces that face the camera, one sample per --model-spacing, placed by the pose.
    const double scale = a.units == "mm" ? 1e-3 : 1.0;
    const Pose T = readPartPose(a.pose);
    const double az = a.options.azimuth_deg * M_PI / 180.0;
    const double el = a.options.elevation_deg * M_PI / 180.0;
    const Eigen::Vector3d ray_world(-std::cos(el) * std::cos(az), -std::cos(el) * std::sin(az),
                                    -std::sin(el));
    TriangleModel mesh = loadModel(a.model, scale);
    if (!model_spacing_m) {
      Eigen::Vector3d lo = mesh.vertices.front(), hi = lo;
      for (const Eigen::Vector3d& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
      model_spacing_m = std::min(kMaxAutoSpacing_m, kAutoSpacingShare * (hi - lo).norm());
      spdlog::info(
          "the part's dots {:.3g} mm apart (1/80 of the mesh's {:.4g} mm diagonal, at "
          "most 12 mm; --model-spacing sets it)",
          *model_spacing_m * 1e3, (hi - lo).norm() * 1e3);
    }
    SamplingOptions seen{*model_spacing_m, 0,
                         std::vector<Eigen::Vector3d>{T.rotation().transpose() * ray_world}};
    seen.spacing_key = "--model-spacing";
    if (a.fill_openings)
      mesh = fillOpenings(mesh, 2.0 * *model_spacing_m, nullptr, "--fill-openings");
    for (const auto& p : sampleSurface(mesh, seen).points) a.options.points.push_back(T * p);
    if (a.options.points.empty())
      spdlog::warn("{}: the faces seen from the camera hold no dot at --model-spacing {:g} mm",
                   a.model, *model_spacing_m * 1e3);
  }
  a.options.solids = robotSolids(a.robot, path ? &*path : nullptr);
  SlowProgress progress("render");
  a.options.progress = [&progress](double f) { progress(f); };
  const render::RenderStats stats =
      render::renderToPng(*tree, path ? &*path : nullptr, a.options, a.out);
  progress.finish();
  spdlog::info("drew {} of {} occupied leaves in {} voxel sizes in {:.2f} s -> {}",
               stats.leaves_drawn, stats.leaves_occupied, stats.sizes.size(), stats.seconds, a.out);
  spdlog::info("framed: {}; scale bar {}", stats.framed, render::formatLength(stats.scale_bar_m));
  if (!a.model.empty()) {
    spdlog::info("drew {} of the part's {} surface dots", stats.points_drawn,
                 a.options.points.size());
    // A part that is a speck in a large scan: say how to frame it.
    if (!a.options.frame_points && stats.points_drawn > 0 && stats.points_share < 0.2)
      spdlog::info("the part spans {:.0f} % of the picture; --frame part fits it",
                   100.0 * stats.points_share);
  }
  if (!a.options.solids.empty())
    spdlog::info("drew {} of {} robot shapes ({} pixels visible)", stats.solids_drawn,
                 a.options.solids.size(), stats.solid_pixels);
  return 0;
}

}  // namespace cellmap::cli
