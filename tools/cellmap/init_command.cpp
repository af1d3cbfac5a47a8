#include "tools/cellmap/init_command.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <sstream>
#include <unordered_set>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/core/file_status.hpp"
#include "pipeline/process_path_io.hpp"
#include "pipeline/progress.hpp"
#include "stages/profiles/load.hpp"
#include "tools/cellmap/cli_units.hpp"

namespace cellmap::cli {

namespace fs = std::filesystem;

struct InitCommand::Args {
  std::string dataset, output, robot;
  bool force = false;
};

std::string shellQuoted(const std::string& text) {
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string("_./-+:=@%,").find(c) != std::string::npos;
  });
  if (plain) return text;
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string nextAfterImport(const fs::path& folder) {
  const std::string ds = shellQuoted(folder.string());
  const std::string config = shellQuoted((folder / "cellmap.yaml").string());
  return "next: cellmap init " + ds + " && cellmap run " + config;
}

namespace {

/// The data's scale, measured on the loaded cloud.
struct Scale {
  Eigen::Vector3d low = Eigen::Vector3d::Zero();   ///< m, the 0.1 % quantile per axis
  Eigen::Vector3d high = Eigen::Vector3d::Zero();  ///< m, the 99.9 % quantile per axis
  double spacing_m = 0.0;  ///< the mean distance between neighbouring points on the surfaces
  std::size_t points = 0;
};

/// The extent without the stray 0.1 % at either end, and the point spacing: the surfaces' area
/// from the voxels of a coarse grid they occupy (N voxels of edge v cover about N v^2), shared
/// by the points (spacing = sqrt(area / points)).
Scale measure(const SensorCloud& cloud) {
  Scale s;
  s.points = cloud.size();
  const std::size_t stride = std::max<std::size_t>(1, cloud.size() / 1'000'000);
  std::array<std::vector<float>, 3> axis;
  for (std::size_t i = 0; i < cloud.size(); i += stride)
    for (int k = 0; k < 3; ++k) axis[static_cast<std::size_t>(k)].push_back(cloud.points[i][k]);
  for (int k = 0; k < 3; ++k) {
    auto& a = axis[static_cast<std::size_t>(k)];
    const auto at = [&a](double q) {
      auto it = a.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(a.size() - 1));
      std::nth_element(a.begin(), it, a.end());
      return static_cast<double>(*it);
    };
    s.low[k] = at(0.001);
    s.high[k] = at(0.999);
  }
  const double extent = std::max((s.high - s.low).maxCoeff(), 1e-3);
  const double v = extent / 256.0;
  std::unordered_set<std::uint64_t> occupied;
  for (const auto& p : cloud.points) {
    const Eigen::Vector3d q = (p.cast<double>() - s.low) / v;
    if ((q.array() < 0.0).any() || (q.array() > 256.0).any()) continue;
    const auto key = static_cast<std::uint64_t>(q.x()) | (static_cast<std::uint64_t>(q.y()) << 20) |
                     (static_cast<std::uint64_t>(q.z()) << 40);
    occupied.insert(key);
  }
  const double area = static_cast<double>(occupied.size()) * v * v;
  s.spacing_m = std::sqrt(area / static_cast<double>(std::max<std::size_t>(1, s.points)));
  return s;
}

/// The smallest of 1, 1.6, 2, 2.5, 3.2, 4, 5, 6.4, 8 times a power of ten that is >= x (> 0):
/// numbers a user reads at a glance, 3.2 mm among them (the paper's).
double niceAtLeast(double x) {
  const double decade = std::pow(10.0, std::floor(std::log10(x)));
  for (const double m : {1.0, 1.6, 2.0, 2.5, 3.2, 4.0, 5.0, 6.4, 8.0, 10.0})
    if (m * decade >= x * (1.0 - 1e-9)) return m * decade;
  return 10.0 * decade;
}

/// The same, <= x.
double niceAtMost(double x) {
  const double decade = std::pow(10.0, std::floor(std::log10(x)));
  double best = decade;
  for (const double m : {1.0, 1.6, 2.0, 2.5, 3.2, 4.0, 5.0, 6.4, 8.0})
    if (m * decade <= x * (1.0 + 1e-9)) best = m * decade;
  return best;
}

/// A length with its unit, as a config takes it: mm below 1 m, else m.
std::string lengthText(double metres) {
  std::ostringstream s;
  s.precision(3);
  if (std::abs(metres) < 1.0)
    s << metres * 1e3 << " mm";
  else
    s << metres << " m";
  return s.str();
}

/// `to` relative to the folder `from` when they share a top folder (/home, /work), else absolute:
/// a config beside its data keeps working when the tree moves, and /tmp/x.yaml names /work/y
/// plainly.
std::string relativePath(const fs::path& to, const fs::path& from) {
  const fs::path a = fs::absolute(to).lexically_normal();
  const fs::path b = fs::absolute(from).lexically_normal();
  const auto top = [](const fs::path& p) {
    auto it = p.begin();
    return it == p.end() || ++it == p.end() ? fs::path() : *it;
  };
  if (top(a) != top(b) || top(a).empty()) return a.string();
  const fs::path rel = a.lexically_relative(b);
  return rel.empty() ? a.string() : rel.string();
}

/// The characters a double-quoted YAML scalar escapes.
constexpr const char* kEscaped = "\"\\";

/// A YAML scalar: as is when plain, else double-quoted.
std::string yamlText(const std::string& text) {
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string("_./-+").find(c) != std::string::npos;
  });
  if (plain) return text;
  std::string out = "\"";
  for (const char c : text)
    out += std::string(kEscaped).find(c) != std::string::npos ? std::string("\\") + c
                                                              : std::string(1, c);
  return out + "\"";
}

/// What the config is made from.
struct Facts {
  Dataset dataset;
  bool origins = false;
  Scale scale;
  double resolution_m = 0.0;
  std::optional<ProcessPath::Frame> path_frame;  ///< the dataset's process path's frame
  fs::path config_dir;                           ///< where the config goes
  std::string config_text;                       ///< the config's path as given
  fs::path robot;                                ///< --robot, or empty
};

std::string configText(const Facts& f) {
  const Dataset& d = f.dataset;
  const fs::path folder = fs::absolute(d.folder).lexically_normal();
  const std::string name = folder.filename().string();
  const Eigen::Vector3d size = f.scale.high - f.scale.low;
  const double leaf = niceAtMost(f.resolution_m / 3.0);
  const bool has_path = d.process_path.has_value();
  const bool part_frame = f.path_frame == ProcessPath::Frame::Part;
  const bool localize = d.part.has_value();
  const bool multimap = has_path && (!part_frame || localize);
  std::ostringstream y;
  y << "# The pipeline for the dataset " << d.name << ", written by `cellmap init` from its\n"
    << "# dataset.yaml. Run it: cellmap run " << shellQuoted(f.config_text) << "\n"
    << "# Keys and their defaults: `cellmap stages`; the format: config/README.md. Every length\n"
    << "# carries its unit. Paths are relative to this file.\n"
    << "name: " << yamlText(name) << "\n"
    << "dataset: " << yamlText(relativePath(folder, f.config_dir)) << "\n"
    << "# Beside the dataset folder: out/" << name << "/ (or cellmap run -o FOLDER).\n"
    << "output: " << yamlText(relativePath(folder.parent_path() / "out" / name, f.config_dir))
    << "\n"
    << "stages:\n"
    << "  # Every pass (" << d.passes.size() << ") in the world frame: " << f.scale.points
    << " points.\n"
    << "  - stage: profiles.load\n\n"
    << "  # The data spans " << lengthText(size.x()) << " x " << lengthText(size.y()) << " x "
    << lengthText(size.z()) << " (from [" << lengthText(f.scale.low.x()) << ", "
    << lengthText(f.scale.low.y()) << ", " << lengthText(f.scale.low.z()) << "] to ["
    << lengthText(f.scale.high.x()) << ", " << lengthText(f.scale.high.y()) << ", "
    << lengthText(f.scale.high.z()) << "]).\n"
    << "  # To map only part of it, add filter.crop_box here with min: and max: (three lengths\n"
    << "  # each).\n"
    << "  # One point per voxel of a third of the map's: finer points add work but no detail.\n"
    << "  - stage: filter.voxel_grid\n"
    << "    leaf_size: " << lengthText(leaf) << "\n\n"
    << "  # Stray returns (a sensor's multiple reflections): isolated points in free space, each\n"
    << "  # an occupied voxel the Multimap would keep.\n"
    << "  - stage: filter.statistical_outlier\n"
    << "    mean_k: 20\n"
    << "    stddev_mul: 3.0\n\n"
    << "  # The resolution from the data's scale: about " << lengthText(f.scale.spacing_m)
    << " between neighbouring points, so\n"
    << "  # " << lengthText(f.resolution_m)
    << " voxels hold several points each. Smaller is finer and slower (half the\n"
    << "  # voxel: about twice the time and four times the memory); e.g.\n"
    << "  # --set " << (f.origins ? "map.octomap" : "map.endpoints")
    << ".resolution=" << lengthText(2.0 * f.resolution_m) << " for a quick look.\n";
  if (f.origins) {
    y << "  # The rays have origins: free space carved along each, occupied at its end.\n"
      << "  - stage: map.octomap\n";
  } else {
    y << "  # The passes have no ray origins (origins: none in dataset.yaml), so no free space\n"
      << "  # can be carved: the voxel of every point is marked occupied. Re-import with origins\n"
      << "  # (vp_x vp_y vp_z, --trajectory or --origin) to map with map.octomap instead.\n"
      << "  - stage: map.endpoints\n";
  }
  y << "    resolution: " << lengthText(f.resolution_m) << "\n\n";

  if (has_path) {
    y << "  # The dataset's process path (" << (part_frame ? "part" : "world") << " frame).\n"
      << "  - stage: profiles.path\n\n";
  }
  if (localize) {
    y << "  # The part's pose: ICP of the scan against the dataset's part mesh, "
      << (d.part->nominal_pose ? "from its nominal pose" : "from a global search (no nominal pose)")
      << ".\n"
      << "  # Writes part_pose.yaml" << (part_frame ? " and path_world.yaml." : ".") << "\n"
      << "  - stage: localize.icp\n";
    if (!d.part->nominal_pose) y << "    initial: global\n";
    if (!part_frame) y << "    transform_path: false\n";
    y << "\n";
  } else {
    y << "  # No part: mesh in dataset.yaml, so no localize.icp (it finds the part's pose by ICP\n"
      << "  # against its CAD mesh).\n";
  }
  if (multimap) {
    y << "  # The Multimap around the path: full resolution near it, coarser away from it. The\n"
      << "  # radii and voxels are sized for a welding torch; set them from your tool.\n"
      << "  - stage: multimap.build\n"
      << "    radii: [70 mm, 140 mm, 250 mm]\n"
      << "    min_voxel: " << lengthText(std::max(0.04, f.resolution_m)) << "\n"
      << "    max_voxel: " << lengthText(std::max(0.3, 8.0 * f.resolution_m)) << "\n\n";
  } else if (has_path) {
    y << "  # The process path is in the part frame and the dataset has no part: mesh to find the\n"
      << "  # part with, so no multimap.build (add part: to dataset.yaml, then cellmap init\n"
      << "  # again).\n";
  } else {
    y << "  # No process_path in dataset.yaml, so no multimap.build (a Multimap around the path)\n"
      << "  # and no plan.check_path: add process_path: PATH.yaml there, then cellmap init "
         "again.\n";
  }
  y << "  - stage: export.cloud\n"
    << "    files: [cloud.pcd]\n\n"
    << "  - stage: export.octree\n"
    << "    files: [map.bt]\n";
  if (multimap) y << "\n  - stage: export.multimap\n";
  if (multimap && !f.robot.empty()) {
    y << "\n  # Is the path feasible for the robot? Tool poses along it, IK, and each state\n"
      << "  # against the Multimap and itself: path_check.json and the run's verdict (exit 5 if\n"
      << "  # not).\n"
      << "  - stage: plan.check_path\n"
      << "    robot: " << yamlText(relativePath(f.robot, f.config_dir)) << "\n";
  } else if (multimap) {
    y << "\n  # No plan.check_path (is the path feasible for the robot?): cellmap init --robot\n"
      << "  # ROBOT.yaml adds it (datasets/robots/README.md).\n";
  }
  return y.str();
}

}  // namespace

InitCommand::InitCommand(CLI::App& app) : args_(std::make_unique<Args>()) {
  Args& a = *args_;
  sub_ = app.add_subcommand(
      "init", "write a ready, commented pipeline config for a dataset folder (README \"init\")");
  sub_->add_option("DATASET", a.dataset, "the dataset folder (its dataset.yaml)")->required();
  sub_->add_option("-o,--output", a.output,
                   "the config to write (default DATASET/cellmap.yaml; - prints it)");
  sub_->add_option("--robot", a.robot,
                   "a ROBOT.yaml: adds plan.check_path, the path checked for this robot");
  sub_->add_flag("--force", a.force, "replace an existing config");
}

InitCommand::~InitCommand() = default;

bool InitCommand::chosen() const { return sub_->parsed(); }

int InitCommand::run() const {
  const Args& a = *args_;
  const bool to_stdout = a.output == "-";
  const fs::path config =
      a.output.empty() ? fs::path(a.dataset) / "cellmap.yaml" : fs::path(a.output);
  if (!to_stdout) {
    if (isDirectory(config))
      throw optionError("--output", "is a folder, expected a file: " + config.string());
    if (pathExists(config) && !a.force)
      throw optionError("--output", config.string() + " exists; give --force to replace it");
    checkWritable(config, "--output");
  }

  Facts f;
  f.dataset = readDataset(a.dataset);
  f.config_dir = to_stdout ? fs::current_path() : fs::absolute(config).parent_path();
  f.config_text = to_stdout ? "CONFIG" : config.string();
  if (!a.robot.empty()) {
    f.robot = fs::path(a.robot);
    if (!isRegularFile(f.robot)) throw optionError("--robot", "file does not exist: " + a.robot);
    if (!f.dataset.process_path)
      throw optionError("--robot",
                        "the dataset names no process_path, so there is no path to "
                        "check; add process_path: to its dataset.yaml");
  }
  if (f.dataset.process_path) f.path_frame = readProcessPath(*f.dataset.process_path).frame;

  // The data's scale, from the points themselves.
  ProgressLine line("init: reading the passes", stderrIsTerminal());
  const LoadResult loaded =
      loadDataset(f.dataset, {}, [&line](std::size_t done, std::size_t total) {
        line.update(total ? static_cast<double>(done) / static_cast<double>(total) : 1.0);
      });
  line.finish();
  if (loaded.cloud.empty())
    throw InputError("the dataset holds no valid point", Location{f.dataset.yaml.string(), {}, {}});
  f.origins = loaded.cloud.hasOrigins();
  f.scale = measure(loaded.cloud);
  // Several points per voxel, and at most 4096 voxels across the data (memory, time).
  const double extent = (f.scale.high - f.scale.low).maxCoeff();
  f.resolution_m = niceAtLeast(std::max({2.0 * f.scale.spacing_m, extent / 4096.0, 1e-5}));

  const std::string text = configText(f);
  if (to_stdout) {
    std::cout << text;
    return 0;
  }
  writeTextAtomically(config, text);
  std::size_t stages = 0;
  for (auto at = text.find("- stage:"); at != std::string::npos; at = text.find("- stage:", at + 1))
    ++stages;
  spdlog::info("wrote {}: {} stages, {} at {}", config.string(), stages,
               f.origins ? "map.octomap" : "map.endpoints", lengthText(f.resolution_m));
  spdlog::info("next: cellmap run {}", shellQuoted(config.string()));
  return 0;
}

}  // namespace cellmap::cli
