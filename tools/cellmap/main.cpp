// cellmap: the command line. Every subcommand is a thin shell over the library; errors are one
// message naming the file, line or key, and a non-zero exit.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "pipeline/core/error.hpp"
#include "pipeline/progress.hpp"
#include "pipeline/runner.hpp"
#include "stages/all_stages.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/mapping/octree_stats.hpp"
#include "tools/simulator/simulate.hpp"

namespace {

namespace fs = std::filesystem;

void setUpLogging(bool quiet) {
  auto logger = spdlog::stderr_color_mt("cellmap");
  logger->set_pattern("%^%l%$ %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(quiet ? spdlog::level::warn : spdlog::level::info);
}

std::string padRight(std::string s, std::size_t n) {
  if (s.size() < n) s.append(n - s.size(), ' ');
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
  for (const auto& f : result.outputs) spdlog::info("wrote {}", f.string());
  spdlog::info("wrote {} ({:.2f} s in all)", result.report_file.string(),
               result.report["seconds"].get<double>());
  return 0;
}

int printStats(const fs::path& map, bool json) {
  const auto tree = cellmap::readOctree(map);
  const auto stats = cellmap::octreeStats(*tree);
  if (json) {
    auto j = cellmap::toJson(stats);
    j["file"] = map.string();
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << map.string() << "\n" << cellmap::formatStatsTable(stats);
  }
  return 0;
}

int simulate(const fs::path& scene, const fs::path& out, bool quiet) {
  cellmap::ProgressLine line("simulate", !quiet);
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
  stats->add_option("MAP", map, "an OctoMap file (.bt or .ot)")->required();
  stats->add_flag("--json", stats_json, "as JSON");

  auto* sim = app.add_subcommand("simulate", "record a synthetic line-laser dataset from a scene");
  std::string scene;
  std::string sim_out;
  sim->add_option("SCENE", scene, "the scene (YAML)")->required();
  sim->add_option("-o,--output", sim_out, "the dataset folder to write")->required();
  sim->add_flag("-q,--quiet", quiet, "only warnings and errors; no progress bars");

  CLI11_PARSE(app, argc, argv);
  setUpLogging(quiet);
  try {
    if (*run) return runPipeline(config, sets, output, quiet);
    if (*stages) return listStages(stages_json);
    if (*stats) return printStats(map, stats_json);
    if (*sim) return simulate(scene, sim_out, quiet);
  } catch (const cellmap::Error& e) {
    spdlog::error("{}", e.what());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    spdlog::error("{}", e.what());
    return 1;
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return 3;
  }
  return 2;
}
