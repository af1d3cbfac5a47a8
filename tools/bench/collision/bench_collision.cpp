// bench_collision [--map MAP.bt|.ot] [--states N] [--runs R] [--seed S] [--step M]
//                 [--robots NAME,NAME,...]
//
// Collision queries of real robots side by side in one run, the same robot states for every
// engine and map:
//   FCL   fcl::collide() of each link's and the tool's fcl geometry against fcl::OcTree over the
//         map (geometries made once per robot, moved per state, as a planner does; one contact,
//         libccd), stopping at the first colliding shape: one descent from the root per shape
//   FCLb  FCL's broadphase: the state's shapes in an fcl::DynamicAABBTreeCollisionManagerd (made
//         once per robot; per state setTransform + computeAABB per shape, manager.update()) and
//         one manager.collide() of the fcl::OcTree against it, the octree walked node by node
//         against the manager's AABB tree (octree_as_geometry_collide = false), stopping at the
//         first contact (collision::FclShapeSet)
//   ours  OctreeCollider::collides() of the state's shapes (prepared once per robot, placed per
//         state; a robot state in one descent)
// on the full-resolution map and, per test case, on its Multimaps: the paper's three
// parametrizations (M1-M3, 25.6 mm innermost voxels) and M1 with its innermost area at the map's
// own resolution (M1f). Robots (tests/stages/collision/robot_workloads.hpp): cellmap_arm, the
// KUKA KR 16-2 and the ABB IRB 2400 of ../shared/data/robots (skipped when absent), all standing
// where datasets/robots/cellmap_arm/robot.yaml puts cellmap_arm, with its torch. Workloads:
//   arm states  N joint vectors (default 10^4) uniform within the limits, kept when the TCP lies
//               in the box around both test cases' paths grown by 0.25 m and the arm does not
//               collide with itself
//   path sweep  a tool pose every M (default 1 mm) along the case's world path, torch down, IK
//               nearest to the previous state (self-colliding solutions dropped)
// Every query runs R times (default 3) and keeps its fastest time; the runs are interleaved (run r
// of every engine on every map of the workload before run r + 1). Per engine and map: queries/s
// (from the sum of those times), median and p99 per query, boxes tested (ours), agreement with
// FCL (per shape) on the same map, misses and false collisions against the full map, the false
// collisions of ours split by where the obstacle it found lies (inside / outside the innermost
// area), and two ratios of total time: FCL-full (per shape) / this row, and the same engine on
// the full map / this row (for FCLb on M1: FCL's broadphase on the full map against FCL's
// broadphase on Multimap 1). Without --map the map is built as config/paper_case1.yaml builds it
// (datasets/box_on_pallet, 3.2 mm). Release build only.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/process_path_io.hpp"
#include "stages/collision/fcl_reference.hpp"
#include "stages/collision/octree_collider.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/multimap/multimap.hpp"
#include "tests/stages/collision/collision_test_maps.hpp"
#include "tests/stages/collision/robot_workloads.hpp"
#include "tests/support/test_support.hpp"

namespace col = cellmap::collision;
namespace mm = cellmap::multimap;
using cellmap::Pose;

namespace {

struct Args {
  std::string map;
  std::size_t states = 10000;
  int runs = 3;
  unsigned seed = 20261213;
  double step_m = 0.001;
  std::vector<std::string> robots{"cellmap_arm", "kuka_kr16_2", "abb_irb2400"};
};

Args parseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 < argc && arg == "--map") {
      a.map = argv[++i];
    } else if (i + 1 < argc && arg == "--states") {
      a.states = static_cast<std::size_t>(std::max(1, std::atoi(argv[++i])));
    } else if (i + 1 < argc && arg == "--runs") {
      a.runs = std::max(1, std::atoi(argv[++i]));
    } else if (i + 1 < argc && arg == "--seed") {
      a.seed = static_cast<unsigned>(std::atoi(argv[++i]));
    } else if (i + 1 < argc && arg == "--step") {
      a.step_m = std::max(1e-4, std::atof(argv[++i]));
    } else if (i + 1 < argc && arg == "--robots") {
      a.robots.clear();
      std::stringstream list(argv[++i]);
      for (std::string name; std::getline(list, name, ',');) a.robots.push_back(name);
    } else {
      std::fprintf(stderr,
                   "usage: bench_collision [--map MAP.bt|.ot] [--states N] [--runs R] [--seed S] "
                   "[--step M] [--robots cellmap_arm,kuka_kr16_2,abb_irb2400]\n");
      std::exit(2);
    }
  }
  return a;
}

using col::test::Workload;

struct Timing {
  std::vector<double> seconds;  // per query
  std::vector<bool> verdicts;
  std::vector<col::Voxel> voxels;  // ours: the obstacle found, per query
  std::size_t boxes = 0;
  [[nodiscard]] double total() const {
    double t = 0;
    for (double s : seconds) t += s;
    return t;
  }
  [[nodiscard]] double quantile(double q) const {
    std::vector<double> s = seconds;
    std::sort(s.begin(), s.end());
    return s[std::min(s.size() - 1, static_cast<std::size_t>(q * static_cast<double>(s.size())))];
  }
};

// One engine's query of state i: its verdict; `boxes` and `voxel` are ours' counters.
using Query = std::function<bool(std::size_t i, std::size_t& boxes, col::Voxel& voxel)>;

// One run of every query, each query's time kept when it is the fastest so far (the machine is
// shared: the minimum over runs is the least disturbed measurement of the same work).
void timeRun(std::size_t n, const Query& query, Timing& t) {
  if (t.seconds.empty()) {
    t.seconds.assign(n, std::numeric_limits<double>::infinity());
    t.verdicts.resize(n);
    t.voxels.resize(n);
  }
  std::size_t boxes = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool verdict = query(i, boxes, t.voxels[i]);
    t.seconds[i] = std::min(
        t.seconds[i], std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    t.verdicts[i] = verdict;
  }
  t.boxes = boxes;
}

Query fclQuery(const octomap::OcTree& tree, const Workload& w) {
  auto octree = std::make_shared<const col::FclOctree>(tree);
  auto fcl = std::make_shared<std::vector<col::FclShape>>(w.shapes.begin(), w.shapes.end());
  return [octree, fcl, &w](std::size_t i, std::size_t&, col::Voxel&) {
    for (std::size_t k = 0; k < fcl->size(); ++k) {
      (*fcl)[k].setPose(w.poses[i][k]);
      if (octree->collides((*fcl)[k])) return true;
    }
    return false;
  };
}

Query fclBroadphaseQuery(const octomap::OcTree& tree, const Workload& w) {
  auto octree = std::make_shared<const col::FclOctree>(tree);
  auto set = std::make_shared<col::FclShapeSet>(w.shapes);
  return [octree, set, &w](std::size_t i, std::size_t&, col::Voxel&) {
    set->setPoses(w.poses[i]);
    return octree->collides(*set);
  };
}

Query oursQuery(const octomap::OcTree& tree, const Workload& w) {
  auto prepared = std::make_shared<std::vector<col::PreparedGeometry>>();
  for (const auto& s : w.shapes) prepared->push_back(col::prepare(s.geometry));
  auto collider = std::make_shared<const col::OctreeCollider>(tree);
  auto placed = std::make_shared<std::vector<col::PlacedShape>>();
  return [prepared, collider, placed, &w](std::size_t i, std::size_t& boxes, col::Voxel& voxel) {
    placed->clear();
    for (std::size_t k = 0; k < prepared->size(); ++k)
      placed->push_back(col::place((*prepared)[k], w.poses[i][k]));
    const col::CollisionResult r = collider->collides(*placed);
    boxes += r.boxes_tested;
    voxel = r.voxel;
    return r.collides;
  };
}

std::size_t count(const std::vector<bool>& a, const std::vector<bool>& b, bool va, bool vb) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += a[i] == va && b[i] == vb;
  return n;
}

struct Map {
  std::string name;
  const octomap::OcTree* tree;
  const mm::Multimap* multimap;  // null for the full map
};

void printRow(const Map& map, const char* engine, const Timing& t, const Timing& fcl_same_map,
              const Timing& fcl_full, const Timing& own_full, bool ours) {
  const std::size_t n = t.seconds.size();
  const std::size_t agree = count(t.verdicts, fcl_same_map.verdicts, true, true) +
                            count(t.verdicts, fcl_same_map.verdicts, false, false);
  const std::size_t false_collisions = count(fcl_full.verdicts, t.verdicts, false, true);
  std::string split = "-";
  if (ours && map.multimap != nullptr) {
    std::size_t inside = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (fcl_full.verdicts[i] || !t.verdicts[i]) continue;
      const double h = t.voxels[i].size_m / 2;
      inside += col::test::inInnermostArea(*map.multimap, t.voxels[i].center.array() - h,
                                           t.voxels[i].center.array() + h);
    }
    split = std::to_string(inside) + "/" + std::to_string(false_collisions - inside);
  }
  std::printf("%-4s %-4s %9zu %10.0f %8.1f %8.1f %8s %6zu/%-6zu %7zu %6zu %6zu %11s %8.2f %8.2f\n",
              map.name.c_str(), engine, map.tree->size(), static_cast<double>(n) / t.total(),
              t.quantile(0.5) * 1e6, t.quantile(0.99) * 1e6,
              ours ? std::to_string(t.boxes / n).c_str() : "-", agree, n,
              count(t.verdicts, t.verdicts, true, true),
              count(fcl_full.verdicts, t.verdicts, true, false), false_collisions, split.c_str(),
              fcl_full.total() / t.total(), own_full.total() / t.total());
}

void runWorkload(const Workload& w, const std::vector<Map>& maps, int runs) {
  std::printf("\n-- %s: %zu states of %zu shapes, fastest of %d runs each\n", w.name.c_str(),
              w.poses.size(), w.shapes.size(), runs);
  std::printf("%-4s %-4s %9s %10s %8s %8s %8s %13s %7s %6s %6s %11s %8s %8s\n", "map", "eng.",
              "nodes", "queries/s", "med us", "p99 us", "boxes/q", "agree w/ FCL", "collide",
              "misses", "false", "false in/out", "vs FCL-full", "vs own full");
  // Per map (the full map first): FCL, FCLb, ours; the runs interleaved (run r of every engine on
  // every map before run r + 1), so that a disturbance of the shared machine does not bias one
  // row's minimum.
  std::vector<Query> queries;
  for (const Map& m : maps) {
    queries.push_back(fclQuery(*m.tree, w));
    queries.push_back(fclBroadphaseQuery(*m.tree, w));
    queries.push_back(oursQuery(*m.tree, w));
  }
  std::vector<Timing> t(queries.size());
  for (int run = 0; run < runs; ++run)
    for (std::size_t q = 0; q < queries.size(); ++q) timeRun(w.poses.size(), queries[q], t[q]);
  for (std::size_t m = 0; m < maps.size(); ++m) {
    const Timing &f = t[3 * m], &b = t[3 * m + 1], &o = t[3 * m + 2];
    printRow(maps[m], "FCL", f, f, t[0], t[0], false);
    printRow(maps[m], "FCLb", b, f, t[0], t[1], false);
    printRow(maps[m], "ours", o, f, t[0], t[2], true);
  }
}

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parseArgs(argc, argv);
#ifndef NDEBUG
  std::printf("WARNING: not a Release build; times are not meaningful\n");
#endif
  auto t0 = std::chrono::steady_clock::now();
  const std::unique_ptr<octomap::OcTree> source =
      args.map.empty()
          ? col::test::boxOnPalletMap(CELLMAP_SOURCE_DIR, Eigen::Vector3d(-0.9, -0.7, -0.05),
                                      Eigen::Vector3d(0.9, 0.7, 1.0))
          : cellmap::readOctree(args.map);
  std::printf(
      "map %s: res %.4f m, %zu nodes (%.1f s to get it)\n",
      args.map.empty() ? "box_on_pallet as config/paper_case1.yaml builds it" : args.map.c_str(),
      source->getResolution(), source->size(), seconds(t0));

  const std::string paths_dir = std::string(CELLMAP_SOURCE_DIR) + "/datasets/box_on_pallet/paths/";
  const std::pair<const char*, cellmap::ProcessPath> cases[] = {
      {"case 1 (edge)", cellmap::readProcessPath(paths_dir + "case1_edge_world.yaml")},
      {"case 2 (into the box)", cellmap::readProcessPath(paths_dir + "case2_into_box_world.yaml")}};
  Eigen::Vector3d box_min, box_max;
  col::test::boxAroundPaths({cases[0].second, cases[1].second}, 0.25, box_min, box_max);

  // The robots and their states (the same for every map).
  const cellmap::test::TempDir dir;
  struct RobotWorkloads {
    Workload arm;
    std::vector<Workload> sweeps;  // per case
  };
  std::vector<RobotWorkloads> robots;
  for (const std::string& name : args.robots) {
    t0 = std::chrono::steady_clock::now();
    const auto robot = col::test::cellRobot(name, dir.path());
    if (!robot) {
      std::printf("%s: skipped, ../shared/data/robots/%s is absent\n", name.c_str(), name.c_str());
      continue;
    }
    std::mt19937 rng(args.seed);
    const col::test::Sampled arm =
        col::test::armStatesAround(*robot, rng, box_min, box_max, args.states);
    if (arm.q.empty()) {
      std::printf("%s: no state with its TCP around the part in %zu draws; skipped\n", name.c_str(),
                  arm.tried);
      continue;
    }
    RobotWorkloads r{col::test::workload(name + " arm states", *robot, arm.q), {}};
    std::printf(
        "%s: %zu shapes; %zu arm states with the TCP in [%.2f %.2f %.2f]..[%.2f %.2f %.2f] from "
        "%zu draws (%zu self-colliding dropped)",
        name.c_str(), r.arm.shapes.size(), arm.q.size(), box_min.x(), box_min.y(), box_min.z(),
        box_max.x(), box_max.y(), box_max.z(), arm.tried, arm.self_colliding);
    for (const auto& [case_name, path] : cases) {
      const col::test::Sweep sweep =
          col::test::sweepAlong(*robot, col::test::toolPosesAlong(path, args.step_m));
      std::printf("; %s sweep %zu poses, %zu unreachable", case_name, sweep.poses,
                  sweep.unreachable);
      if (sweep.q.empty()) continue;
      r.sweeps.push_back(col::test::workload(name + " path sweep, " + case_name, *robot, sweep.q));
    }
    std::printf(" (%.1f s)\n", seconds(t0));
    robots.push_back(std::move(r));
  }

  const auto parametrization = [](std::vector<double> radii, double min_v, double max_v) {
    mm::MultimapConfig c;
    c.radii_m = std::move(radii);
    c.min_voxel_m = min_v;
    c.max_voxel_m = max_v;
    return c;
  };
  const std::pair<const char*, mm::MultimapConfig> params[] = {
      {"M1", parametrization({0.07, 0.14, 0.25}, 0.04, 0.30)},
      {"M2", parametrization({0.14}, 0.04, 0.30)},
      {"M3", parametrization({0.10, 0.25}, 0.04, 0.15)},
      {"M1f", parametrization({0.07, 0.14, 0.25}, source->getResolution(), 0.30)}};
  for (std::size_t c = 0; c < 2; ++c) {
    const auto& [case_name, path] = cases[c];
    std::vector<mm::Multimap> multimaps;
    for (const auto& [name, config] : params) multimaps.push_back(mm::build(*source, path, config));
    std::vector<Map> maps{{"full", source.get(), nullptr}};
    std::printf("\n==== %s: Multimaps", case_name);
    for (std::size_t i = 0; i < multimaps.size(); ++i) {
      maps.push_back({params[i].first, multimaps[i].tree.get(), &multimaps[i]});
      std::printf(" %s innermost %.1f mm,", params[i].first,
                  multimaps[i].plan.voxelSize(multimaps[i].plan.area_depths.front()) * 1e3);
    }
    std::printf(" source %zu nodes\n", source->size());
    for (const RobotWorkloads& r : robots) {
      runWorkload(r.arm, maps, args.runs);
      if (c < r.sweeps.size()) runWorkload(r.sweeps[c], maps, args.runs);
    }
  }
  std::printf(
      "\nagree: verdicts equal to FCL's on the same map; misses / false: against FCL on the full "
      "map (misses must be 0); false in/out (ours): the obstacle found lies in / outside the "
      "innermost area; vs FCL-full: total time of FCL (per shape) on the full map / this row's; "
      "vs own full: total time of this row's engine on the full map / this row's\n");
  return 0;
}
