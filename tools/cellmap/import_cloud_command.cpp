#include "tools/cellmap/import_cloud_command.hpp"

#include <spdlog/spdlog.h>

#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/import/cloud_import.hpp"
#include "tools/cellmap/cli_progress.hpp"
#include "tools/cellmap/cli_units.hpp"
#include "tools/cellmap/init_command.hpp"

namespace cellmap::cli {

namespace fs = std::filesystem;
using namespace cellmap::import;

struct ImportCloudCommand::Args {
  std::vector<std::string> inputs, origin, range;
  std::string output, name, units = "m", trajectory, time_field = "time";
  bool force = false, quiet = false, no_origins = false;
  std::size_t max_points = kDefaultMaxPoints;
};

namespace {

/// The command as given, for the dataset's README.
std::string commandLine(const std::vector<std::string>& inputs, const CLI::App& sub) {
  std::ostringstream out;
  out << "cellmap import cloud";
  for (const auto& i : inputs) out << " " << i;
  for (const CLI::Option* o : sub.get_options()) {
    if (o->count() == 0 || o->get_lnames().empty() || o->get_name() == "--help") continue;
    out << " --" << o->get_lnames().front();
    if (o->get_expected_max() == 0) continue;  // a flag
    for (const auto& r : o->results())
      out << " " << (r.find(' ') == std::string::npos ? r : "'" + r + "'");
  }
  return out.str();
}

}  // namespace

ImportCloudCommand::ImportCloudCommand(CLI::App& import_app) : args_(std::make_unique<Args>()) {
  Args& a = *args_;
  sub_ = import_app.add_subcommand("cloud",
                                   "world-frame point clouds (.pcd, .ply) -> a dataset folder, one "
                                   "pass each (datasets/README.md)");
  sub_->add_option("INPUT", a.inputs, "the clouds, one pass each: .pcd or .ply, world frame")
      ->required();
  sub_->add_option("-o,--output", a.output, "the dataset folder to write")->required();
  sub_->add_flag("--force", a.force, "replace a non-empty output folder");
  sub_->add_flag("-q,--quiet", a.quiet, "only warnings and errors");
  sub_->add_option("--name", a.name, "the dataset's name (default: the folder's)");
  sub_->add_option("--units", a.units,
                   "units of the coordinates and vp_x vp_y vp_z: m (default) or mm");
  sub_->add_option("--trajectory", a.trajectory,
                   "the rays' origins from a TUM trajectory of T_world_sensor (m, the cloud's "
                   "clock) at each point's time (--time-field)");
  sub_->add_option("--time-field", a.time_field,
                   "with --trajectory: the per-point time field, s (default time)");
  sub_->add_option("--origin", a.origin,
                   "X Y Z: one fixed sensor position for every ray, lengths with units "
                   "(0 0 1.5 m, or 0m 0m 1500mm)")
      ->expected(3, 4);
  sub_->add_flag("--no-origins", a.no_origins,
                 "the rays' origins are unknown (even if the file has vp_x vp_y vp_z): only "
                 "map.endpoints maps the dataset");
  sub_->add_option("--range", a.range,
                   "MIN MAX: how far from its origin a point can lie, lengths with units "
                   "(default 10 mm 10 m); points outside refuse the import")
      ->expected(2, 3);
  sub_->add_option("--max-points", a.max_points,
                   "the most points the clouds may hold together (default 40000000, ~4 GB)");
}

ImportCloudCommand::~ImportCloudCommand() = default;

bool ImportCloudCommand::chosen() const { return sub_->parsed(); }

int ImportCloudCommand::run() const {
  const Args& a = *args_;
  CloudImportRequest r;
  for (const auto& i : a.inputs) r.inputs.emplace_back(i);
  r.output = a.output;
  r.units = a.units;
  if (!a.trajectory.empty()) r.trajectory = fs::path(a.trajectory);
  if (sub_->count("--time-field") > 0 && !r.trajectory)
    throw optionError("--time-field", "applies only with --trajectory");
  r.time_field = a.time_field;
  if (!a.origin.empty()) {
    const auto o = lengths(a.origin, 3, "--origin", "--origin 0 0 1.5 m");
    r.origin_m = Eigen::Vector3d(o[0], o[1], o[2]);
  }
  r.no_origins = a.no_origins;
  if (!a.range.empty()) {
    const auto w = lengths(a.range, 2, "--range", "--range 10 mm 2 m");
    r.range = RangeWindow{w[0], w[1]};
  }
  r.max_points = a.max_points;
  r.folder.force = a.force;
  r.folder.name = a.name;
  r.folder.format_name = "cloud";
  r.folder.command_line = commandLine(a.inputs, *sub_);
  if (a.quiet) spdlog::set_level(spdlog::level::warn);

  CloudImportSummary s;
  {
    ProgressLine line("import cloud", showProgress());
    line.start();
    s = importCloud(r, line.callback());
  }
  for (const auto& p : s.passes) {
    spdlog::info("pass {}: {} points ({} valid), origins: {}, {} profile(s)", p.name, p.points,
                 p.valid_points, cloudOriginsName(p.origins), p.profiles);
    if (p.origins_implied)
      spdlog::info(
          "pass {}: the file has no vp_x vp_y vp_z and neither --trajectory nor --origin was "
          "given, so the dataset says its rays' origins are unknown: map it with map.endpoints "
          "(map.octomap refuses it)",
          p.name);
  }
  spdlog::info("imported {} cloud pass(es) -> {}", s.passes.size(), s.folder.string());
  spdlog::info("{}", nextAfterImport(r.output));
  return 0;
}

}  // namespace cellmap::cli
