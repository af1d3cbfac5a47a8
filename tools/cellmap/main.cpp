// cellmap: the command line. Every subcommand is a thin shell over the library; errors are one
// message naming the file, line or key, and a non-zero exit.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/core/units.hpp"
#include "pipeline/mpi/ranks.hpp"
#include "pipeline/process_path_io.hpp"
#include "pipeline/progress.hpp"
#include "pipeline/runner.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/all_stages.hpp"
#include "stages/export/octree_writer.hpp"
#include "stages/localization/model.hpp"
#include "stages/localization/stage/localization_stages.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/mapping/octree_stats.hpp"
#include "stages/mapping/tile_folder.hpp"
#include "stages/multimap/stage/multimap_stages.hpp"
#include "stages/multimap/stage/tile_multimap.hpp"
#include "stages/profiles/point_file.hpp"
#include "tools/cellmap/batch_command.hpp"
#include "tools/cellmap/check_command.hpp"
#include "tools/cellmap/cli_progress.hpp"
#include "tools/cellmap/cli_units.hpp"
#include "tools/cellmap/import_command.hpp"
#include "tools/cellmap/init_command.hpp"
#include "tools/cellmap/merge_command.hpp"
#include "tools/cellmap/render_command.hpp"
#include "tools/simulator/simulate.hpp"

namespace {

namespace fs = std::filesystem;

void setUpLogging(bool quiet) {
  auto logger = cellmap::makeStderrLogger("cellmap");
  logger->set_pattern("%^%l%$ %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(quiet ? spdlog::level::warn : spdlog::level::info);
}

/// Pads to n columns, and always leaves at least two spaces before the next column.
std::string padRight(std::string s, std::size_t n) {
  s.append(s.size() + 2 < n ? n - s.size() : 2, ' ');
  return s;
}

int listStages(bool json) {
  cellmap::Registry registry;
  cellmap::registerAllStages(registry);
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : registry.all()) {
      nlohmann::json stage{{"name", s.name}, {"doc", s.doc}};
      const auto made = s.make_default();
      for (const auto& p : made->inputs())
        stage["inputs"].push_back({{"name", p.name}, {"type", p.type}});
      for (const auto& p : made->outputs())
        stage["outputs"].push_back({{"name", p.name}, {"type", p.type}});
      stage["keys"] = nlohmann::json::array();
      for (const auto& f : s.describe())
        stage["keys"].push_back({{"key", f.key},
                                 {"type", f.type},
                                 {"default", f.default_value},
                                 {"range", f.range},
                                 {"doc", f.doc}});
      out.push_back(stage);
    }
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::cout << "The top level of a pipeline config:\n";
  for (const auto& f : cellmap::describeConfig<cellmap::PipelineConfig>())
    std::cout << "    " << padRight(f.key, 22) << padRight(f.type, 24) << f.doc << "\n";
  std::cout << "    " << padRight("stages", 22) << padRight("list", 24)
            << "the stages in order, each '- stage: <name>' with its keys:\n\n";
  for (const auto& s : registry.all()) {
    const auto made = s.make_default();
    std::string in, out;
    for (const auto& p : made->inputs())
      in += (in.empty() ? "" : ", ") + p.name + " (" + p.type + ")";
    for (const auto& p : made->outputs())
      out += (out.empty() ? "" : ", ") + p.name + " (" + p.type + ")";
    std::cout << s.name << " — " << s.doc << "\n";
    std::cout << "  reads: " << (in.empty() ? "-" : in) << "; writes: " << (out.empty() ? "-" : out)
              << "\n";
    for (const auto& f : s.describe()) {
      std::string def =
          f.default_value.is_string() ? f.default_value.get<std::string>() : f.default_value.dump();
      if (def.empty() || def == "\"\"") def = "(none)";
      std::cout << "    " << padRight(f.key, 22) << padRight(f.type, 24)
                << padRight("default " + def, 26) << "  " << f.doc
                << (f.range.empty() ? "" : " [" + f.range + "]") << "\n";
    }
    std::cout << "\n";
  }
  return 0;
}

int runPipeline(const fs::path& config, const std::vector<std::string>& sets,
                const std::string& output, bool quiet) {
  cellmap::Registry registry;
  cellmap::registerAllStages(registry);
  std::optional<fs::path> out;
  if (!output.empty()) out = fs::path(output);
  cellmap::Plan plan = cellmap::loadPlan(registry, config, sets, out);
  spdlog::info("cellmap {}: {} stages, output {}", cellmap::version(), plan.stages.size(),
               plan.output.string());
  const auto result = cellmap::runPlan(plan, cellmap::RunOptions{!quiet});
  if (cellmap::ranks::rank() != 0) return 0;  // rank 0 reports the run
  for (const auto& f : result.outputs) spdlog::info("wrote {}", f.string());
  spdlog::info("wrote {} ({:.2f} s in all)", result.report_file.string(),
               result.report["seconds"].get<double>());
  // The last line says whether the result is fit for use, as far as the config's checks tell.
  std::string why;
  for (const auto& j : result.judgements) why += (why.empty() ? "" : "; ") + j;
  switch (result.verdict) {
    case cellmap::Verdict::Fail:
      spdlog::warn("verdict: fail ({}); exit code 5", why);
      return static_cast<int>(cellmap::Exit::VerdictFail);
    case cellmap::Verdict::Pass:
      spdlog::info("verdict: pass ({})", why);
      break;
    case cellmap::Verdict::Unchecked:
      spdlog::info("verdict: unchecked (no stage of this config checks the result)");
      break;
  }
  return 0;
}

/// A folder given for a map is a tile folder, unless it is named as an OctoMap file (then the map
/// reader says what is wrong with it).
bool isTileFolder(const fs::path& map) {
  const std::string ext = cellmap::lowerExtension(map);
  return ext != ".bt" && ext != ".ot" && fs::is_directory(map);
}

int printStats(const fs::path& map, bool json) {
  // A tile folder is counted one tile at a time: the merged map's statistics.
  const auto stats = isTileFolder(map)
                         ? cellmap::tiles::tileFolderStats(cellmap::tiles::TileFolder::open(map))
                         : cellmap::octreeStats(*cellmap::cli::readMapShowingProgress(
                               map, "stats: reading the map"));
  if (json) {
    auto j = cellmap::toJson(stats);
    j["file"] = map.string();
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << map.string() << "\n" << cellmap::formatStatsTable(stats);
  }
  return 0;
}

/// "70 mm,140 mm,250 mm" (or bare numbers with --units) -> metres; throws naming the option.
std::vector<double> parseList(const std::string& text, const char* option,
                              const std::string& units) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    out.push_back(cellmap::cli::length(
        {item}, option, "--radii 70mm,140mm,250mm (or --units mm --radii 70,140,250)", units));
  return out;
}

struct MultimapArgs {
  std::string map, path, out, radii = "70 mm,140 mm,250 mm", min_voxel = "40 mm",
                              max_voxel = "300 mm", units, area_test = "intersects",
                              unknown = "keep";
  bool json = false, allow_outside = false;
};

int multimapCommand(const MultimapArgs& a) {
  cellmap::multimap::MultimapConfig config;
  config.radii_m = parseList(a.radii, "--radii", a.units);
  config.min_voxel_m = cellmap::cli::length({a.min_voxel}, "--min-voxel",
                                            "--min-voxel 40 mm (or --units mm)", a.units);
  config.max_voxel_m = cellmap::cli::length({a.max_voxel}, "--max-voxel",
                                            "--max-voxel 300 mm (or --units mm)", a.units);
  config.area_test = a.area_test == "center" ? cellmap::multimap::AreaTest::Center
                                             : cellmap::multimap::AreaTest::Intersects;
  config.unknown = a.unknown == "occupied" ? cellmap::multimap::UnknownPolicy::Occupied
                                           : cellmap::multimap::UnknownPolicy::Keep;
  config.allow_path_outside_map = a.allow_outside;
  config.allow_path_outside_map_name = "--allow-outside";
  try {
    config.validate();
  } catch (const cellmap::ConfigError& e) {
    throw cellmap::ConfigError(e.message(),
                               cellmap::Location{"--" + e.where().key, std::nullopt, {}});
  }
  const fs::path out(a.out);
  const auto ext = cellmap::lowerExtension(out);
  if (ext != ".bt" && ext != ".ot")
    throw cellmap::ConfigError("the output must end in .bt or .ot",
                               cellmap::Location{a.out, std::nullopt, "-o"});
  cellmap::checkWritable(out, "-o");
  const cellmap::ProcessPath path = cellmap::readProcessPath(a.path);
  if (path.frame != cellmap::ProcessPath::Frame::World)
    throw cellmap::InputError(
        "the path is in the part frame; the map is in the world: give a "
        "frame: world path (or localize the part first)",
        cellmap::Location{a.path, std::nullopt, "frame"});
  cellmap::multimap::Multimap m;
  if (isTileFolder(a.map)) {
    // A tile folder, one tile at a time: the Multimap of the merged map (tested).
    const cellmap::tiles::TileFolder folder = cellmap::tiles::TileFolder::open(a.map);
    cellmap::ProgressLine building("multimap: building", cellmap::cli::showProgress());
    building.start();
    m = cellmap::multimap::buildFromTiles(folder, path, config, building.callback());
    building.finish();
  } else if (cellmap::lowerExtension(fs::path(a.map)) == ".bt") {
    // Straight from the file's node records, never holding the source tree (the same Multimap
    // and statistics as from the read tree: tested).
    cellmap::BinaryOctree binary;
    {
      cellmap::ProgressLine reading("multimap: reading the map", cellmap::cli::showProgress());
      reading.start();
      binary = cellmap::readBinaryOctree(a.map);
    }
    cellmap::ProgressLine building("multimap: building", cellmap::cli::showProgress());
    building.start();
    m = cellmap::multimap::buildFromBinary(binary.data(), binary.resolution_m, path, config);
    cellmap::multimap::addSourceStatsFromBinary(m.stats, binary.data(), binary.resolution_m,
                                                binary.nodes, *m.tree, building.callback());
    building.finish();
  } else {
    const auto tree = cellmap::cli::readMapShowingProgress(a.map, "multimap: reading the map");
    cellmap::ProgressLine building("multimap: building", cellmap::cli::showProgress());
    building.start();
    m = cellmap::multimap::build(*tree, path, config, building.callback());
    cellmap::multimap::addSourceStats(m.stats, *tree, *m.tree, building.callback());
    building.finish();
  }
  for (const auto& w : m.warnings) spdlog::warn("{}", w);
  {
    cellmap::ProgressLine writing("multimap: writing", cellmap::cli::showProgress());
    writing.start();
    cellmap::writeOctree(*m.tree, out, writing.callback());
  }
  if (a.json) {
    auto j = cellmap::toJson(m);
    j["source"] = a.map;
    j["path"] = a.path;
    j["output"] = a.out;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << cellmap::multimap::formatMultimapTable(m.stats);
  }
  return 0;
}

struct LocalizeArgs {
  std::string scene, mesh, initial, nominal, config, out, units = "m";
  std::vector<std::string> viewpoint;
  bool units_given = false, json = false;
};

int localizeCommand(const LocalizeArgs& a) {
  cellmap::checkWritable(a.out, "-o");
  // One line from the first read to the pose: the search's segments or runs, ICP's iterations.
  cellmap::ProgressLine line("localize", cellmap::cli::showProgress());
  line.start();
  const double scale = a.units == "mm" ? 1e-3 : 1.0;
  cellmap::LocalizeIcpConfig config;
  if (!a.config.empty()) {
    const cellmap::YamlNode node = cellmap::YamlNode::loadFile(a.config);
    const cellmap::ConfigSource source(a.config);
    cellmap::ConfigReader reader(node, source, "", "", fs::absolute(a.config).parent_path());
    config = cellmap::readConfig<cellmap::LocalizeIcpConfig>(reader);
  }
  std::optional<cellmap::Pose> nominal;
  if (a.initial == "global") {
    config.initial = "global";
    if (!a.nominal.empty()) nominal = cellmap::readPartPose(a.nominal, scale);
  } else {
    if (!a.nominal.empty())
      throw cellmap::ConfigError("is only for --initial global (the start pose is the nominal)",
                                 cellmap::Location{"--nominal", std::nullopt, {}});
    config.initial = "nominal";
    nominal = cellmap::readPartPose(a.initial, scale);
  }
  cellmap::PointFile file = cellmap::readPointFile(a.scene, scale);
  cellmap::LocalizationScan scan;
  scan.points = std::move(file.points);
  scan.origins = std::move(file.origins);
  if (!a.viewpoint.empty()) {
    // Three bare numbers are in the declared --units; otherwise each carries its unit.
    auto tokens = a.viewpoint;
    if (tokens.size() == 3 && a.units_given) tokens.push_back(a.units);
    const auto v = cellmap::cli::lengths(tokens, 3, "--viewpoint", "--viewpoint 0 0 1.5 m");
    scan.viewpoint = Eigen::Vector3d(v[0], v[1], v[2]);
    // One sensor there, looking at the scene: the direction visible_only samples the faces for.
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& p : scan.points) centre += p;
    if (!scan.points.empty()) {
      const Eigen::Vector3d d = centre / static_cast<double>(scan.points.size()) - scan.viewpoint;
      if (d.norm() > 0.0) scan.view_directions.push_back(d.normalized());
    }
  } else {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& p : scan.points) centre += p;
    scan.viewpoint = centre / static_cast<double>(scan.points.size()) + Eigen::Vector3d(0, 0, 1);
  }
  const auto model = cellmap::loadModel(a.mesh, scale);
  nlohmann::json stats;
  cellmap::PartPose pose =
      cellmap::localizePart(scan, model, nominal, config, &stats, line.callback());
  line.finish();
  const cellmap::Localization& r = pose.result;
  const auto failure = cellmap::gateFailure(r, config);
  pose.accepted = !failure;
  if (!failure || config.on_failure == "warn")
    cellmap::writePartPose(r.T_world_part, a.out, a.units);
  if (a.json) {
    auto j = cellmap::toJson(pose);
    for (const auto& [k, v] : stats.items()) j[k] = v;
    j["accepted"] = pose.accepted;
    std::cout << j.dump(2) << "\n";
  } else {
    const cellmap::Pose& T_start = pose.T_world_part_initial;
    if (pose.global) {
      std::string refined;  // the near-best poses' fine results, where the fine stage chose
      for (const cellmap::Hypothesis& h : pose.global->hypotheses)
        if (h.fine_fitness && h.fine_inliers) {
          char value[64];
          std::snprintf(value, sizeof value, "%s%zu points (fitness %.3f)",
                        refined.empty() ? "" : ", ", *h.fine_inliers, *h.fine_fitness);
          refined += value;
        }
      std::string verdict;
      if (pose.global->ambiguous)
        verdict = ", " +
                  cellmap::describeAmbiguity(*pose.global, r.T_world_part, nominal.has_value()) +
                  (refined.empty() ? "" : "; refined, they explain " + refined);
      else if (!refined.empty())
        verdict = ", the near-best refined (" + refined + ") and the best taken";
      std::printf("global search: fitness %.4f, %zu distinct poses%s, %.2f s\n",
                  pose.global->fitness, pose.global->hypotheses.size(), verdict.c_str(),
                  pose.global->seconds);
    }
    const Eigen::Vector3d p = r.T_world_part.translation() / scale;
    const Eigen::Vector4d q = cellmap::quaternionXYZW(r.T_world_part);
    std::printf(
        "T_world_part: position [%.6f, %.6f, %.6f] %s, orientation [%.6f, %.6f, %.6f, %.6f]\n",
        p.x(), p.y(), p.z(), a.units.c_str(), q[0], q[1], q[2], q[3]);
    std::printf("moved %.2f mm and %.3f deg from the start; converged %s after %d iterations\n",
                cellmap::translationDistance(T_start, r.T_world_part) * 1e3,
                cellmap::rotationAngle(T_start, r.T_world_part) * 180.0 / M_PI,
                r.converged ? "yes" : "no", r.iterations);
    std::printf("fitness %.4f, inlier RMSE %.3f mm, overlap %.3f, %.2f s\n", r.fitness,
                r.inlier_rmse_m * 1e3, r.overlap, r.seconds);
  }
  if (failure) {
    if (config.on_failure == "stop") throw cellmap::Error(*failure + "; nothing written");
    spdlog::warn("{}", *failure);
  }
  return 0;
}

int simulate(const fs::path& scene, const fs::path& out, bool quiet) {
  cellmap::checkWritable(out, "-o", true);
  cellmap::ProgressLine line("simulate", !quiet);
  line.start();
  const auto summary = cellmap::sim::simulate(scene, out, [&line](double f) { line.update(f); });
  spdlog::info(
      "simulated {} passes, {} profiles, {} points ({} dropouts, {} outliers) in {:.2f} s -> {}",
      summary.passes, summary.profiles, summary.points, summary.dropouts, summary.outliers,
      summary.seconds, out.string());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "cellmap: recorded line-laser scans of a robot cell -> the maps a path planner collides "
      "against"};
  app.set_version_flag("--version", "cellmap " + cellmap::version());
  app.require_subcommand(1);
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "only warnings and errors; no progress bars");

  auto* run = app.add_subcommand("run", "run a pipeline config end to end");
  std::string config;
  std::vector<std::string> sets;
  std::string output;
  run->add_option("CONFIG", config, "the pipeline config (YAML)")->required();
  run->add_option("--set", sets,
                  "override a config key: stage.key=value, stages[N].key=value, dataset=, output= "
                  "(repeatable)");
  run->add_option("--output,-o", output, "the output folder (instead of the config's)");
  run->add_flag("-q,--quiet", quiet, "only warnings and errors; no progress bars");

  auto* stages =
      app.add_subcommand("stages", "every stage with its keys, types, defaults and docs");
  bool stages_json = false;
  stages->add_flag("--json", stages_json, "as JSON");

  auto* stats = app.add_subcommand(
      "stats", "an octree's resolution, extent, nodes and leaves per depth, memory");
  std::string map;
  bool stats_json = false;
  stats->add_option("MAP", map, "an OctoMap file (.bt or .ot) or a tile folder")->required();
  stats->add_flag("--json", stats_json, "as JSON");

  auto* sim = app.add_subcommand("simulate", "record a synthetic line-laser dataset from a scene");
  std::string scene;
  std::string sim_out;
  sim->add_option("SCENE", scene, "the scene (YAML)")->required();
  sim->add_option("-o,--output", sim_out, "the dataset folder to write")->required();
  sim->add_flag("-q,--quiet", quiet, "only warnings and errors; no progress bars");

  auto* mm = app.add_subcommand(
      "multimap", "one planning request on an existing map: the paper's Multimap around a path");
  MultimapArgs margs;
  mm->add_option("MAP", margs.map, "the source OctoMap (.bt or .ot) or a tile folder")->required();
  mm->add_option("--path", margs.path, "the process path (YAML, frame: world)")->required();
  mm->add_option("--radii", margs.radii, "area radii, innermost first, comma-separated")
      ->capture_default_str();
  mm->add_option("--min-voxel", margs.min_voxel,
                 "requested voxel of the innermost area; the Multimap uses the largest "
                 "resolution x 2^k not above it (40 mm on a 3.2 mm map: 25.6 mm; on 5 mm: 40 mm)")
      ->capture_default_str();
  mm->add_option("--max-voxel", margs.max_voxel,
                 "requested voxel outside every area, rounded down the same way (300 mm on "
                 "3.2 mm: 204.8 mm)")
      ->capture_default_str();
  mm->add_option("--units", margs.units,
                 "the unit of bare numbers in --radii, --min-voxel and --max-voxel (without it "
                 "each carries its own: 70mm,140mm)")
      ->check(CLI::IsMember({"m", "mm"}));
  mm->add_option("--area-test", margs.area_test,
                 "intersects (guarantees the tube) or center (the paper's point test)")
      ->check(CLI::IsMember({"intersects", "center"}))
      ->capture_default_str();
  mm->add_option("--unknown", margs.unknown,
                 "keep, or occupied: cut voxels over unscanned space are occupied")
      ->check(CLI::IsMember({"keep", "occupied"}))
      ->capture_default_str();
  mm->add_flag("--allow-outside", margs.allow_outside,
               "a path outside the map is a warning, not an error");
  mm->add_option("-o,--output", margs.out, "the Multimap to write (.bt or .ot)")->required();
  mm->add_flag("--json", margs.json, "statistics as JSON instead of the table");

  auto* lc = app.add_subcommand("localize", "find a part in a cloud by ICP against its CAD mesh");
  LocalizeArgs largs;
  lc->add_option("SCENE", largs.scene, "the scan (.pcd or .ply)")->required();
  lc->add_option("MESH", largs.mesh, "the part's mesh (STL/PLY/OBJ)")->required();
  lc->add_option("--initial", largs.initial,
                 "the start pose (YAML with T_world_part), or global: search the whole scene")
      ->required();
  lc->add_option("--nominal", largs.nominal,
                 "with --initial global: a pose (YAML) that picks among equally good fits");
  lc->add_option("--viewpoint", largs.viewpoint,
                 "where the sensor was, X Y Z with units (0 0 1.5 m; bare numbers in --units if "
                 "given): the global search turns normals towards it (for a scene without vp_x "
                 "vp_y vp_z fields; default: 1 m above the scene's centroid), and visible_only "
                 "samples the faces seen from it")
      ->expected(3, 4);
  lc->add_option("--config", largs.config,
                 "the keys of localize.icp (a YAML map), see `cellmap stages`");
  lc->add_option("--units", largs.units,
                 "units of the scene, the mesh and the poses (a pose file's own units: win); the "
                 "found pose is written and printed in them")
      ->check(CLI::IsMember({"m", "mm"}))
      ->capture_default_str();
  lc->add_option("-o,--output", largs.out, "the found pose (YAML)")->required();
  lc->add_flag("--json", largs.json, "the result as JSON");

  const cellmap::cli::ImportCommand import_command(app);
  const cellmap::cli::CheckCommand check_command(app);
  const cellmap::cli::InitCommand init_command(app);
  const cellmap::cli::BatchCommand batch_command(app);
  const cellmap::cli::RenderCommand render_command(app);
  const cellmap::cli::MergeCommand merge_command(app);

  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      setUpLogging(false);
      spdlog::error("unknown command '{}'; the commands are: {} (see cellmap --help)", argv[1],
                    names);
      return static_cast<int>(cellmap::Exit::BadInput);
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" of exit code 0; every other one is a usage error.
    if (e.get_exit_code() == 0) return app.exit(e);
    setUpLogging(false);
    spdlog::error("{} (see cellmap --help, or cellmap COMMAND --help)", e.what());
    return static_cast<int>(cellmap::Exit::BadInput);
  }
  setUpLogging(quiet);
  // Under mpirun every rank runs this; only rank 0 speaks, and only errors come from the others.
  std::optional<cellmap::ranks::Session> session;
  try {
    session.emplace();
  } catch (const cellmap::Error& e) {
    spdlog::error("{}", e.what());
    return static_cast<int>(cellmap::Exit::BadInput);
  }
  const bool as_ranks = cellmap::ranks::size() > 1;
  if (cellmap::ranks::rank() != 0) spdlog::set_level(spdlog::level::err);
  if (as_ranks && !*run && !batch_command.chosen()) {
    if (cellmap::ranks::rank() == 0)
      spdlog::error(
          "only cellmap run and cellmap batch run on the ranks of mpirun; start "
          "cellmap {} without mpirun",
          app.get_subcommands().front()->get_name());
    return static_cast<int>(cellmap::Exit::BadInput);
  }
  // A rank that stops on an error while others may still wait on it ends them all; rank 0 has
  // the first word (another rank waits a moment, so that an error every rank meets, in the
  // config or the dataset, is said once, by rank 0).
  const auto fail = [as_ranks](const std::string& message, int code) {
    if (as_ranks && cellmap::ranks::released()) {
      if (cellmap::ranks::rank() == 0) spdlog::error("{}", message);
      return code;  // the others have finished with this rank; rank 0 has the message
    }
    if (as_ranks && cellmap::ranks::rank() != 0)
      std::this_thread::sleep_for(std::chrono::seconds(2));
    spdlog::error("{}{}",
                  as_ranks && cellmap::ranks::rank() != 0
                      ? cellmap::ranks::name(cellmap::ranks::rank()) + ": "
                      : std::string(),
                  message);
    cellmap::ranks::abortAll(code);
    return code;
  };
  try {
    const int code = [&] {
      if (*run) return runPipeline(config, sets, output, quiet);
      if (*stages) return listStages(stages_json);
      if (*stats) return printStats(map, stats_json);
      if (*sim) return simulate(scene, sim_out, quiet);
      if (*mm) return multimapCommand(margs);
      if (render_command.chosen()) return render_command.run();
      largs.units_given = lc->count("--units") > 0;
      if (*lc) return localizeCommand(largs);
      if (import_command.chosen()) return import_command.run();
      if (check_command.chosen()) return check_command.run();
      if (init_command.chosen()) return init_command.run();
      if (batch_command.chosen()) return batch_command.run();
      if (merge_command.chosen()) return merge_command.run();
      return static_cast<int>(cellmap::Exit::BadInput);
    }();
    // What a command prints (stats, --json) is an output too: lost to a full disk behind a
    // redirection, the command has failed.
    errno = 0;
    if (!(std::cout << std::flush) || std::fflush(stdout) != 0 || std::ferror(stdout))
      throw cellmap::OutputError(std::string("cannot write the standard output: ") +
                                 std::strerror(errno != 0 ? errno : EIO));
    return code;
  } catch (const cellmap::Error& e) {
    return fail(e.what(), cellmap::exitCode(e));
  } catch (const std::filesystem::filesystem_error& e) {
    return fail(e.what(), static_cast<int>(cellmap::Exit::CannotWrite));
  } catch (const std::bad_alloc&) {
    return fail("out of memory: the work asked for more memory than this machine has",
                static_cast<int>(cellmap::Exit::Internal));
  } catch (const std::exception& e) {
    return fail(std::string("internal error: ") + e.what(),
                static_cast<int>(cellmap::Exit::Internal));
  }
  return static_cast<int>(cellmap::Exit::BadInput);
}
