// bench_multimap [MAP.bt|.ot ...] [--path "x,y,z;x,y,z;..."] [--runs N]
//
// For each map (default: ../shared/data/octomaps/fr_078_tidyup.bt and geb079.bt where present)
// and each of the paper's three parametrizations, side by side in one run:
//   build      median wall time of multimap::build(source, path, config)
//   leaf iter  median time of one full octomap leaf_iterator pass over the source
//   core       median time of the builder alone (areas given; no validation, no bounding box)
//   bbox       median time of the known-space bounding box to the tolerance build() uses
//   reference  median time of the plain reference (Algorithm 1 over the whole tree, Algorithm 2)
// with the ratios build / leaf iteration (target <= 0.1) and reference / build (target >= 20),
// and the memory of both trees (OcTree::memoryUsage). The parametrizations run twice: in metres
// as the paper gives them, and scaled by res / 3.2 mm (the paper's map resolution), which gives
// the paper's depth plans on any map. Without --path the path has 4 waypoints on the diagonal of
// the occupied leaves' bounding box at mid-height, each moved to the nearest occupied leaf.
//
// Then the density experiment: a synthetic source, and the same source 8x denser outside the
// areas; the build time must stay flat while the leaf iteration and the reference grow.
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "stages/mapping/octree_io.hpp"
#include "stages/multimap/guarantees.hpp"
#include "stages/multimap/multimap.hpp"
#include "stages/multimap/path_through_map.hpp"
#include "stages/multimap/reference.hpp"

namespace mm = cellmap::multimap;

namespace {

volatile double g_sink = 0.0;  // keeps timed work from being optimized away

double medianSeconds(int runs, const std::function<void()>& work) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    work();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

double leafIterationSeconds(const octomap::OcTree& tree, int runs) {
  return medianSeconds(runs, [&] {
    double sum = 0.0;
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
      sum += it->getLogOdds() + it.getDepth();
    g_sink = g_sink + sum;
  });
}

struct Parametrization {
  std::string name;
  mm::MultimapConfig config;
};

std::vector<Parametrization> paperParametrizations(double scale) {
  auto make = [&](std::string name, std::vector<double> radii, double min_v, double max_v) {
    Parametrization p{std::move(name), {}};
    for (double& r : radii) r *= scale;
    p.config.radii_m = radii;
    p.config.min_voxel_m = min_v * scale;
    p.config.max_voxel_m = max_v * scale;
    return p;
  };
  return {make("M1", {0.07, 0.14, 0.25}, 0.04, 0.30), make("M2", {0.14}, 0.04, 0.30),
          make("M3", {0.10, 0.25}, 0.04, 0.15)};
}

std::string planText(const mm::DepthPlan& plan) {
  std::ostringstream s;
  for (std::size_t i = 0; i < plan.area_depths.size(); ++i)
    s << (i ? "/" : "") << plan.area_depths[i];
  s << " out " << plan.d_out;
  return s.str();
}

void printHeader() {
  std::printf("%-18s %-6s %-16s %9s %9s %9s %9s %9s %9s %10s %9s %9s %9s %6s\n", "map", "params",
              "depths", "mm nodes", "build ms", "core ms", "bbox ms", "leaf ms", "b/leaf", "ref ms",
              "ref/b", "src MB", "mm MB", "guar.");
}

void benchmark(const std::string& label, const octomap::OcTree& source,
               const cellmap::ProcessPath& path, const Parametrization& p, double leaf_s,
               int runs) {
  mm::Multimap result = mm::build(source, path, p.config);
  const double build_s = medianSeconds(runs, [&] {
    const mm::Multimap m = mm::build(source, path, p.config);
    g_sink = g_sink + static_cast<double>(m.tree->size());
  });
  const double core_s = medianSeconds(runs, [&] {
    const mm::Multimap m =
        mm::build(source, result.areas, result.plan.d_out, p.config.area_test, p.config.unknown);
    g_sink = g_sink + static_cast<double>(m.tree->size());
  });
  const double bbox_s = medianSeconds(runs, [&] {
    g_sink =
        g_sink +
        mm::knownBoundingBox(source, mm::voxelSizeAtDepth(source.getResolution(), 12)).volume();
  });
  const double ref_s = medianSeconds(std::max(1, runs / 3), [&] {
    const auto r = mm::buildReference(source, result.areas, result.plan.d_out, p.config.area_test,
                                      p.config.unknown);
    g_sink = g_sink + static_cast<double>(r->size());
  });
  const mm::GuaranteeReport g = mm::checkGuarantees(source, *result.tree, result.areas,
                                                    result.plan.d_out, p.config.area_test);
  mm::addSourceStats(result.stats, source, *result.tree);
  std::printf("%-18s %-6s %-16s %9zu %9.3f %9.3f %9.3f %9.2f %9.4f %10.1f %9.0f %9.2f %9.3f %6s\n",
              label.c_str(), p.name.c_str(), planText(result.plan).c_str(), result.tree->size(),
              build_s * 1e3, core_s * 1e3, bbox_s * 1e3, leaf_s * 1e3, build_s / leaf_s,
              ref_s * 1e3, ref_s / build_s,
              static_cast<double>(result.stats.source_memory_bytes) / 1e6,
              static_cast<double>(result.stats.multimap_memory_bytes) / 1e6,
              g.ok(p.config.area_test) ? "ok" : "FAIL");
}

cellmap::ProcessPath parsePath(const std::string& text) {
  cellmap::ProcessPath path;
  std::stringstream points(text);
  std::string point;
  while (std::getline(points, point, ';')) {
    cellmap::Waypoint w;
    if (std::sscanf(point.c_str(), "%lf,%lf,%lf", &w.position.x(), &w.position.y(),
                    &w.position.z()) != 3) {
      std::fprintf(stderr, "--path: cannot read '%s' as x,y,z\n", point.c_str());
      std::exit(2);
    }
    path.waypoints.push_back(w);
  }
  return path;
}

// The synthetic source of the density experiment: a 1.6 x 1.6 x 0.32 m slab at 1 cm, occupied on
// a lattice of every other cell; `dense` adds the 7 other cells of every 2x2x2 block as free
// (unprunable: their values differ from the occupied one) wherever the block is more than 0.5 m
// from the path segment, so the source has 8x the leaves outside the areas.
std::unique_ptr<octomap::OcTree> syntheticSource(bool dense, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b) {
  constexpr double kRes = 0.01;
  auto tree = std::make_unique<octomap::OcTree>(kRes);
  for (int x = 0; x < 160; ++x)
    for (int y = 0; y < 160; ++y)
      for (int z = 0; z < 32; ++z) {
        const bool lattice = x % 2 == 0 && y % 2 == 0 && z % 2 == 0;
        const Eigen::Vector3d p((x + 0.5) * kRes, (y + 0.5) * kRes, (z + 0.5) * kRes);
        if (lattice) {
          tree->updateNode(octomap::point3d(p.x(), p.y(), p.z()), true, true);
        } else if (dense && mm::pointSegmentDistanceSquared(p, a, b) > 0.25) {
          tree->updateNode(octomap::point3d(p.x(), p.y(), p.z()), false, true);
        }
      }
  tree->updateInnerOccupancy();
  return tree;
}

void densityExperiment(int runs) {
  const Eigen::Vector3d a(0.10, 0.10, 0.16), b(0.40, 0.10, 0.16);
  cellmap::ProcessPath path;
  for (const auto& p : {a, b}) {
    cellmap::Waypoint w;
    w.position = p;
    path.waypoints.push_back(w);
  }
  Parametrization p{"syn", {}};
  p.config.radii_m = {0.02, 0.04, 0.08};
  p.config.min_voxel_m = 0.02;
  p.config.max_voxel_m = 0.16;
  std::printf(
      "\nDensity: synthetic slab 1.6 x 1.6 x 0.32 m at 1 cm, path (0.1,0.1,0.16)-(0.4,"
      "0.1,0.16), radii 20/40/80 mm, voxels 20-160 mm; 'dense' has 8x the leaves "
      "farther than 0.5 m from the path\n");
  printHeader();
  double build_ms[2] = {0, 0};
  for (const bool dense : {false, true}) {
    const auto source = syntheticSource(dense, a, b);
    const double leaf_s = leafIterationSeconds(*source, runs);
    benchmark(dense ? "synthetic dense" : "synthetic", *source, path, p, leaf_s, runs);
    build_ms[dense] = medianSeconds(runs,
                                    [&] {
                                      const mm::Multimap m = mm::build(*source, path, p.config);
                                      g_sink = g_sink + static_cast<double>(m.tree->size());
                                    }) *
                      1e3;
    std::printf("%-18s source nodes %zu, leaves %zu\n", "", source->size(),
                source->getNumLeafNodes());
  }
  std::printf("build time dense / sparse: %.2f (flat = 1)\n", build_ms[1] / build_ms[0]);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> maps;
  std::string path_text;
  int runs = 7;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--path" && i + 1 < argc) {
      path_text = argv[++i];
    } else if (arg == "--runs" && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "-h" || arg == "--help") {
      std::printf("bench_multimap [MAP.bt|.ot ...] [--path \"x,y,z;x,y,z;...\"] [--runs N]\n");
      return 0;
    } else {
      maps.push_back(arg);
    }
  }
  if (maps.empty()) {
    for (const char* name : {"fr_078_tidyup.bt", "geb079.bt"}) {
      const auto p = std::filesystem::path(CELLMAP_SHARED_DATA) / "octomaps" / name;
      if (std::filesystem::exists(p)) maps.push_back(p.string());
    }
  }
#ifndef NDEBUG
  std::printf("WARNING: not a Release build; times are not meaningful\n");
#endif
  std::printf("median of %d runs (reference: %d); targets: build/leaf <= 0.1, ref/build >= 20\n",
              runs, std::max(1, runs / 3));
  for (const auto& file : maps) {
    const auto source = cellmap::readOctree(file);
    const cellmap::ProcessPath path =
        path_text.empty() ? mm::pathThroughOccupiedSpace(*source, 4) : parsePath(path_text);
    const double res = source->getResolution();
    std::printf("\n%s: res %.3f m, %zu nodes; path", file.c_str(), res, source->size());
    for (const auto& w : path.waypoints)
      std::printf(" (%.2f, %.2f, %.2f)", w.position.x(), w.position.y(), w.position.z());
    std::printf("\n");
    const double leaf_s = leafIterationSeconds(*source, runs);
    printHeader();
    const std::string name = std::filesystem::path(file).stem().string().substr(0, 12);
    for (const auto& p : paperParametrizations(1.0))
      benchmark(name + " m", *source, path, p, leaf_s, runs);
    for (const auto& p : paperParametrizations(res / 0.0032))
      benchmark(name + " scaled", *source, path, p, leaf_s, runs);
  }
  densityExperiment(runs);
  return 0;
}
