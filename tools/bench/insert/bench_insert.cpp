// bench_insert [--runs N] [--big-runs N] [--big-points N] [--threads N] [--tile-depth K]
//              [--no-default] [--no-big] [--no-eager] [--only-parallel]
//
// OctoMap insertion side by side in one run, on the same clouds at the paper's 3.2 mm:
//   stock eager  one OcTree::insertPointCloud per profile, lazy_eval = false (OctoMap's default)
//   stock lazy   the same with lazy_eval = true (cellmap's stock method)
//   parallel     cellmap's parallel method: ray keys on worker threads, applied in order on one
//   tiled        cellmap's tiled method: the same keys split by tile, the tiles applied on every
//                thread, then merged (with where its time goes: rays, apply, finish)
//   endpoints    map.endpoints: only the points' own voxels, no rays, no free space
// Per method: the median wall time of N builds (the final updateInnerOccupancy and prune
// included), points per second, and the ratios stock / parallel, stock / tiled, parallel / tiled
// and ray casting / endpoints. Every parallel and tiled tree is checked to be identical to the
// stock trees (node by node, .bt and .ot bytes); the endpoint tree is checked to hold every point's
// voxel occupied and nothing free.
//
// The clouds: the default pipeline's (config/default.yaml up to map.octomap: datasets/
// box_on_pallet, cropped, 1 mm voxel grid, ~593 k points), and a ~5 M-point recording simulated
// here (the same scene, 1280 points per profile, a slower sweep; written to a temporary folder,
// loaded and cropped as the default pipeline does, without the voxel grid). Release build only.
#include <octomap/OcTree.h>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/runner.hpp"
#include "pipeline/stage.hpp"
#include "stages/all_stages.hpp"
#include "stages/mapping/endpoint_insert.hpp"
#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/octree_compare.hpp"
#include "tools/simulator/scene_config.hpp"
#include "tools/simulator/simulate.hpp"

namespace fs = std::filesystem;
using cellmap::OctomapOptions;
using cellmap::OctomapResult;
using cellmap::SensorCloud;

namespace {

struct Args {
  int runs = 3;
  int big_runs = 1;
  std::size_t big_points = 5'000'000;
  int threads = 0;
  int tile_depth = -1;
  bool big = true;
  bool default_cloud = true;
  bool eager = true;
  bool only_parallel = false;  ///< for profiling: the parallel and tiled methods, nothing compared
};

Args parseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--runs") {
      a.runs = std::max(1, std::atoi(value().c_str()));
    } else if (arg == "--big-runs") {
      a.big_runs = std::max(1, std::atoi(value().c_str()));
    } else if (arg == "--big-points") {
      a.big_points = static_cast<std::size_t>(std::atof(value().c_str()));
    } else if (arg == "--threads") {
      a.threads = std::max(0, std::atoi(value().c_str()));
    } else if (arg == "--tile-depth") {
      a.tile_depth = std::atoi(value().c_str());
    } else if (arg == "--no-big") {
      a.big = false;
    } else if (arg == "--no-default") {
      a.default_cloud = false;
    } else if (arg == "--no-eager") {
      a.eager = false;
    } else if (arg == "--only-parallel") {
      a.only_parallel = true;
    } else {
      std::fprintf(stderr,
                   "usage: bench_insert [--runs N] [--big-runs N] [--big-points N] [--threads N] "
                   "[--tile-depth K] [--no-default] [--no-big] [--no-eager] [--only-parallel]\n");
      std::exit(2);
    }
  }
  return a;
}

/// A folder under the system temp dir, removed at the end.
class TempFolder {
 public:
  explicit TempFolder(const std::string& name)
      : path_(fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {
    fs::create_directories(path_);
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// Runs the stages of config/default.yaml before map.octomap (the voxel grid too, or not) with
/// the overrides, and returns their cloud.
SensorCloud pipelineCloud(const std::vector<std::string>& overrides, bool voxel_grid) {
  cellmap::Registry registry;
  cellmap::registerAllStages(registry);
  cellmap::Plan plan =
      cellmap::loadPlan(registry, fs::path(CELLMAP_SOURCE_DIR) / "config/default.yaml", overrides);
  cellmap::Artifacts artifacts;
  const TempFolder staging("bench_insert_staging");
  for (auto& planned : plan.stages) {
    if (planned.name == "map.octomap") break;
    if (planned.name == "filter.voxel_grid" && !voxel_grid) continue;
    cellmap::StageContext context(artifacts, plan.dataset, staging.path(), {});
    planned.stage->run(context);
  }
  return artifacts.get<SensorCloud>("cloud");
}

/// The default scene with 1280 points per profile and the sweeps slowed down until the recording
/// holds about `points` returns, simulated into a temporary dataset folder, loaded and cropped.
SensorCloud simulatedCloud(std::size_t points, const fs::path& folder) {
  const fs::path scene_file =
      fs::path(CELLMAP_SOURCE_DIR) / "datasets/box_on_pallet/scene/scene.yaml";
  cellmap::sim::SceneConfig scene = cellmap::sim::loadSceneConfig(scene_file);
  const double default_returns = 664'000.0 * 1280.0 / scene.sensor.points_per_profile;
  scene.sensor.points_per_profile = 1280;
  const double slow_down = static_cast<double>(points) / default_returns;
  for (auto& pass : scene.passes) pass.speed /= slow_down;
  const cellmap::sim::SimulatedDataset data = cellmap::sim::runSimulation(scene);
  cellmap::sim::writeDataset(scene, data, folder);
  return pipelineCloud({"dataset=" + folder.string()}, false);
}

double secondsOf(const std::function<void()>& work) {
  const auto t0 = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Every point's voxel occupied, and no free leaf at all.
std::string endpointProblem(const SensorCloud& cloud, const octomap::OcTree& tree) {
  for (const auto& p : cloud.points) {
    const auto* node = tree.search(p.x(), p.y(), p.z());
    if (node == nullptr || !tree.isNodeOccupied(node)) return "a point's voxel is not occupied";
  }
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    if (!tree.isNodeOccupied(*it)) return "a leaf is free";
  return "";
}

/// Which methods one table times.
struct Methods {
  bool eager = true;
  bool stock_and_endpoints = true;  ///< false: the parallel and tiled methods (for profiling)
  int tile_depth = -1;
};

/// Times the methods on one cloud and prints the table. Returns false if a tree differs.
bool benchCloud(const char* title, const SensorCloud& cloud, int runs, int threads,
                Methods methods) {
  std::size_t profiles = 0;
  {
    std::vector<bool> used(cloud.profiles.size(), false);
    for (const auto p : cloud.profile) used[p] = true;
    profiles = static_cast<std::size_t>(std::count(used.begin(), used.end(), true));
  }
  std::printf("\n== %s: %zu points in %zu profiles, 3.2 mm, %d run(s) each, median\n", title,
              cloud.size(), profiles, runs);
  std::fflush(stdout);
  bool ok = true;

  OctomapOptions lazy;
  lazy.method = cellmap::InsertMethod::Stock;
  OctomapOptions eager = lazy;
  eager.lazy_eval = false;
  OctomapOptions parallel;
  parallel.method = cellmap::InsertMethod::Parallel;
  parallel.threads = threads;
  OctomapOptions tiled = parallel;
  tiled.method = cellmap::InsertMethod::Tiled;
  tiled.tile_depth = methods.tile_depth;
  const auto check = [&](const char* what, const OctomapResult& reference,
                         const OctomapResult& result) {
    const std::string diff = cellmap::octreeDifference(*reference.tree, *result.tree);
    std::printf("   %s: %s\n", what,
                diff.empty() ? "identical (nodes, log-odds, .bt and .ot bytes)" : diff.c_str());
    std::fflush(stdout);
    ok = ok && diff.empty();
  };

  // The reference: the first stock lazy build, kept for the comparisons.
  std::vector<double> t_lazy, t_eager, t_parallel, t_tiled, t_endpoints;
  OctomapResult reference;
  if (methods.stock_and_endpoints) {
    t_lazy.push_back(secondsOf([&] { reference = cellmap::buildOctree(cloud, lazy); }));
    for (int r = 1; r < runs; ++r)
      t_lazy.push_back(secondsOf([&] { (void)cellmap::buildOctree(cloud, lazy); }));
    std::printf("   stock tree: %zu nodes, %zu leaves\n", reference.tree->size(),
                reference.tree->getNumLeafNodes());
  }
  for (int r = 0; r < runs; ++r) {
    OctomapResult result;
    t_parallel.push_back(secondsOf([&] { result = cellmap::buildOctree(cloud, parallel); }));
    if (reference.tree) check("parallel vs stock lazy", reference, result);
  }
  cellmap::OctomapInsertStats tiled_stats;
  for (int r = 0; r < runs; ++r) {
    OctomapResult result;
    t_tiled.push_back(secondsOf([&] { result = cellmap::buildOctree(cloud, tiled); }));
    if (reference.tree) check("tiled vs stock lazy", reference, result);
    if (r == 0 || t_tiled.back() < median(t_tiled)) tiled_stats = result.stats;
  }
  if (methods.stock_and_endpoints && methods.eager) {
    for (int r = 0; r < runs; ++r) {
      OctomapResult result;
      t_eager.push_back(secondsOf([&] { result = cellmap::buildOctree(cloud, eager); }));
      if (r == 0) check("stock eager vs stock lazy", reference, result);
    }
  }
  reference.tree.reset();
  if (methods.stock_and_endpoints) {
    const cellmap::EndpointOptions endpoint_options;
    for (int r = 0; r < runs; ++r) {
      OctomapResult result;
      t_endpoints.push_back(
          secondsOf([&] { result = cellmap::buildEndpointOctree(cloud, endpoint_options); }));
      if (r == 0) {
        const std::string problem = endpointProblem(cloud, *result.tree);
        std::printf(
            "   endpoints: %zu nodes; %s\n", result.tree->size(),
            problem.empty() ? "every point's voxel occupied, no free leaf" : problem.c_str());
        ok = ok && problem.empty();
      }
    }
  }

  const double points = static_cast<double>(cloud.size());
  const auto times = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2fx", x);
    return std::string(buf);
  };
  const double par_s = median(t_parallel);
  std::printf("   %-32s %9s %12s %15s %15s\n", "method", "seconds", "points/s", "vs stock lazy",
              "vs stock eager");
  const auto row = [&](const char* name, const std::vector<double>& t) {
    if (t.empty()) return;
    const double s = median(t);
    std::printf("   %-32s %9.3f %12.0f %15s %15s\n", name, s, points / s,
                t_lazy.empty() ? "" : times(median(t_lazy) / s).c_str(),
                t_eager.empty() ? "" : times(median(t_eager) / s).c_str());
  };
  row("stock eager (lazy_eval=false)", t_eager);
  row("stock lazy (lazy_eval=true)", t_lazy);
  row("parallel (ours)", t_parallel);
  row("tiled (ours)", t_tiled);
  row("endpoints (no rays, no free)", t_endpoints);
  if (!t_lazy.empty())
    std::printf("   parallel: %.2fx faster than stock lazy%s (target >= 2)\n",
                median(t_lazy) / par_s,
                t_eager.empty()
                    ? ""
                    : (", " + times(median(t_eager) / par_s) + " faster than stock eager").c_str());
  const double tiled_s = median(t_tiled);
  if (!t_lazy.empty())
    std::printf(
        "   tiled: %.2fx faster than stock lazy%s, %.2fx faster than parallel (target >= 8x "
        "stock lazy)\n",
        median(t_lazy) / tiled_s,
        t_eager.empty() ? ""
                        : (", " + times(median(t_eager) / tiled_s) + " than stock eager").c_str(),
        par_s / tiled_s);
  else
    std::printf("   tiled: %.2fx faster than parallel\n", par_s / tiled_s);
  const auto& ts = tiled_stats;
  const double n_threads = static_cast<double>(cellmap::threadCount(tiled));
  std::printf(
      "   tiled, one run: depth %d, %zu tiles, %zu voxel updates; rays and dedup %.3f s, split "
      "and apply %.3f s, inner nodes, prune and merge %.3f s; %.1f M voxel updates/s, %.1f M per "
      "thread (%g threads)\n",
      ts.tile_depth, ts.tiles, ts.voxel_updates, ts.seconds_rays, ts.seconds_apply,
      ts.seconds_finish, static_cast<double>(ts.voxel_updates) / ts.seconds / 1e6,
      static_cast<double>(ts.voxel_updates) / ts.seconds / 1e6 / n_threads, n_threads);
  if (!t_endpoints.empty())
    std::printf(
        "   endpoints: %.1fx faster than stock lazy, %.1fx faster than parallel ray casting "
        "(target >= 20)\n",
        median(t_lazy) / median(t_endpoints), par_s / median(t_endpoints));
  std::fflush(stdout);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parseArgs(argc, argv);
  try {
    const Methods methods{args.eager, !args.only_parallel, args.tile_depth};
    bool ok = !args.default_cloud ||
              benchCloud("default pipeline (config/default.yaml)", pipelineCloud({}, true),
                         args.runs, args.threads, methods);
    if (args.big) {
      const TempFolder folder("bench_insert_sim");
      std::printf("\nsimulating a recording of ~%zu points ...\n", args.big_points);
      std::fflush(stdout);
      const SensorCloud big = simulatedCloud(args.big_points, folder.path());
      ok = benchCloud("simulated recording (box_on_pallet scene, 1280 points per profile)", big,
                      args.big_runs, args.threads, methods) &&
           ok;
    }
    if (!ok) {
      std::printf("\nFAILED: a tree differs\n");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
