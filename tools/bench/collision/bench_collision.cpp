// bench_collision [--map MAP.bt|.ot] [--path PATH.yaml] [--queries N] [--runs R] [--seed S]
//
// Collision queries side by side in one run, the same queries for every engine and map:
//   FCL   fcl::collide() of fcl::Capsule/Convex/... against fcl::OcTree over the map (geometries
//         made once per query shape, as a planner would; one contact, libccd)
//   ours  OctreeCollider::collides() (geometries prepared once, placed per query; a robot state
//         in one descent)
// on the full-resolution map and on its Multimaps with the paper's three parametrizations around
// test case 1. Query sets:
//   near part   single capsules and convex hulls (20-60 mm) within 30 mm of the box's occupied
//   voxels arm states  6 shapes per state: a tool capsule and a wrist hull at a point near the box,
//   then
//               4 link capsules (r 40-60 mm, 200-400 mm) going up and away (a random arm pose)
//   path sweep  the same arm with its tool point along test case 1 (20 mm above the rim), tool
//               pointing down
// Every query runs R times (default 5) and keeps its fastest time. Per engine and map: queries/s
// (from the sum of those times), median and p99 per query, boxes tested (ours), agreement of our
// verdict with FCL's on the same map, misses and false collisions against FCL on the full map, and
// the ratios FCL-full / FCL-Multimap and FCL-full / ours (total time). Without --map the map is
// built as config/default.yaml builds it (datasets/box_on_pallet, 3.2 mm). Release build only.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "pipeline/process_path_io.hpp"
#include "stages/collision/fcl_reference.hpp"
#include "stages/collision/octree_collider.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/multimap/multimap.hpp"
#include "tests/stages/collision/collision_test_maps.hpp"
#include "tests/stages/collision/collision_test_shapes.hpp"

namespace fs = std::filesystem;
namespace col = cellmap::collision;
namespace mm = cellmap::multimap;

namespace {

using State = std::vector<col::Shape>;  // one query: any shape colliding is a collision

struct Args {
  std::string map;
  std::string path;
  std::size_t queries = 2000;
  int runs = 5;
  unsigned seed = 20261213;
};

Args parseArgs(int argc, char** argv) {
  Args a;
  a.path = std::string(CELLMAP_SOURCE_DIR) + "/datasets/box_on_pallet/paths/case1_edge_world.yaml";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 < argc && arg == "--map") {
      a.map = argv[++i];
    } else if (i + 1 < argc && arg == "--path") {
      a.path = argv[++i];
    } else if (i + 1 < argc && arg == "--queries") {
      a.queries = static_cast<std::size_t>(std::max(1, std::atoi(argv[++i])));
    } else if (i + 1 < argc && arg == "--runs") {
      a.runs = std::max(1, std::atoi(argv[++i]));
    } else if (i + 1 < argc && arg == "--seed") {
      a.seed = static_cast<unsigned>(std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr,
                   "usage: bench_collision [--map MAP.bt|.ot] [--path PATH.yaml] [--queries N] "
                   "[--runs R] [--seed S]\n");
      std::exit(2);
    }
  }
  return a;
}

Eigen::Isometry3d alongZ(const Eigen::Vector3d& from, const Eigen::Vector3d& direction,
                         double length) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), direction.normalized())
                   .toRotationMatrix();
  T.translation() = from + 0.5 * length * direction.normalized();
  return T;
}

// A random direction within `max_angle` of `axis`.
Eigen::Vector3d directionNear(std::mt19937& rng, const Eigen::Vector3d& axis, double max_angle) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Vector3d side = axis.cross(Eigen::Vector3d(g(rng), g(rng), g(rng))).normalized();
  return Eigen::AngleAxisd(max_angle * u(rng), side) * axis.normalized();
}

// A random arm pose whose tool point is `tcp`, tool pointing roughly along `tool_direction`
// (from the flange to the tool point).
State armAt(std::mt19937& rng, const Eigen::Vector3d& tcp, const Eigen::Vector3d& tool_direction) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  State s;
  const Eigen::Vector3d up = -directionNear(rng, tool_direction, 0.3);
  const double tool_length = 0.08 + 0.07 * u(rng), tool_radius = 0.01 + 0.01 * u(rng);
  col::Shape tool{col::Capsule{tool_radius, tool_length},
                  alongZ(tcp + tool_radius * up, up, tool_length)};
  s.push_back(tool);
  Eigen::Vector3d joint = tcp + (tool_length + 2 * tool_radius) * up;
  col::Shape wrist{col::test::randomHull(rng, 0.08), alongZ(joint, up, 0.08)};
  s.push_back(wrist);
  joint += 0.08 * up;
  Eigen::Vector3d direction = up;
  for (int link = 0; link < 4; ++link) {
    direction = directionNear(rng, Eigen::Vector3d(direction.x(), direction.y(), 1.0), 1.2);
    const double length = 0.2 + 0.2 * u(rng), radius = 0.04 + 0.02 * u(rng);
    s.push_back(
        {col::Capsule{radius, length}, alongZ(joint + radius * direction, direction, length)});
    joint += (length + radius) * direction;
  }
  return s;
}

struct QuerySet {
  std::string name;
  std::vector<State> states;
};

std::vector<QuerySet> makeQueries(std::mt19937& rng, const octomap::OcTree& source,
                                  const cellmap::ProcessPath& path, std::size_t n) {
  // The box: its occupied voxels above the pallet deck, within 0.3 m of the path's middle.
  const Eigen::Vector3d middle =
      0.5 * (path.waypoints.front().position + path.waypoints.back().position);
  std::vector<Eigen::Vector3d> part;
  for (const auto& c : col::test::occupiedCenters(source)) {
    if (c.z() > 0.16 && (c - middle).head<2>().norm() < 0.35) part.push_back(c);
  }
  if (part.empty()) part = col::test::occupiedCenters(source);
  std::vector<QuerySet> sets(3);
  sets[0].name = "near part";
  for (auto& s :
       col::test::shapesNear(rng, part, n, 0.04, 0.03, col::test::Kinds::CapsulesAndHulls))
    sets[0].states.push_back({s});
  sets[1].name = "arm states";
  std::uniform_int_distribution<std::size_t> pick(0, part.size() - 1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d tcp = part[pick(rng)] + 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    sets[1].states.push_back(armAt(rng, tcp, -Eigen::Vector3d::UnitZ()));
  }
  sets[2].name = "path sweep";
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(std::max<std::size_t>(1, n - 1)) *
                     static_cast<double>(path.segments());
    const std::size_t seg = std::min(static_cast<std::size_t>(t), path.segments() - 1);
    const Eigen::Vector3d tcp =
        path.waypoints[seg].position +
        (t - seg) * (path.waypoints[seg + 1].position - path.waypoints[seg].position);
    sets[2].states.push_back(armAt(rng, tcp, -Eigen::Vector3d::UnitZ()));
  }
  return sets;
}

struct Timing {
  std::vector<double> seconds;  // per query
  std::vector<bool> verdicts;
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

// Each query timed `runs` times, its fastest run kept (the machine is shared: the minimum is the
// least disturbed measurement of the same work).
template <typename Query>
Timing timeQueries(std::size_t n, int runs, const Query& query) {
  Timing t;
  t.seconds.assign(n, std::numeric_limits<double>::infinity());
  for (int run = 0; run < runs; ++run) {
    std::size_t boxes = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const bool verdict = query(i, boxes);
      t.seconds[i] =
          std::min(t.seconds[i],
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (run == 0) t.verdicts.push_back(verdict);
    }
    t.boxes = boxes;
  }
  return t;
}

Timing timeFcl(const octomap::OcTree& tree, const std::vector<std::vector<col::FclShape>>& fcl,
               int runs) {
  const col::FclOctree octree(tree);
  return timeQueries(fcl.size(), runs, [&](std::size_t i, std::size_t&) {
    for (const auto& shape : fcl[i])
      if (octree.collides(shape)) return true;
    return false;
  });
}

// Our engine with each shape's geometry prepared once (as FCL's geometries are made once) and
// placed per query.
Timing timeOurs(const octomap::OcTree& tree, const std::vector<State>& states, int runs) {
  std::vector<std::vector<col::PreparedGeometry>> prepared(states.size());
  for (std::size_t i = 0; i < states.size(); ++i)
    for (const auto& s : states[i]) prepared[i].push_back(col::prepare(s.geometry));
  const col::OctreeCollider collider(tree);
  std::vector<col::PlacedShape> placed;
  return timeQueries(states.size(), runs, [&](std::size_t i, std::size_t& boxes) {
    placed.clear();
    for (std::size_t k = 0; k < states[i].size(); ++k)
      placed.push_back(col::place(prepared[i][k], states[i][k].pose));
    const col::CollisionResult r = collider.collides(placed);
    boxes += r.boxes_tested;
    return r.collides;
  });
}

std::size_t count(const std::vector<bool>& a, const std::vector<bool>& b, bool va, bool vb) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += a[i] == va && b[i] == vb;
  return n;
}

void printRow(const char* map, const char* engine, std::size_t nodes, const Timing& t,
              const Timing& fcl_same_map, const Timing& fcl_full, bool ours) {
  const std::size_t n = t.seconds.size();
  const std::size_t agree = count(t.verdicts, fcl_same_map.verdicts, true, true) +
                            count(t.verdicts, fcl_same_map.verdicts, false, false);
  std::printf("%-5s %-5s %9zu %10.0f %9.1f %9.1f %9s %7zu/%-5zu %8zu %7zu %8zu %8.2f\n", map,
              engine, nodes, static_cast<double>(n) / t.total(), t.quantile(0.5) * 1e6,
              t.quantile(0.99) * 1e6, ours ? std::to_string(t.boxes / n).c_str() : "-", agree, n,
              count(t.verdicts, t.verdicts, true, true),
              count(fcl_full.verdicts, t.verdicts, true, false),
              count(fcl_full.verdicts, t.verdicts, false, true), fcl_full.total() / t.total());
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parseArgs(argc, argv);
#ifndef NDEBUG
  std::printf("WARNING: not a Release build; times are not meaningful\n");
#endif
  const auto t0 = std::chrono::steady_clock::now();
  const std::unique_ptr<octomap::OcTree> source =
      args.map.empty()
          ? col::test::boxOnPalletMap(CELLMAP_SOURCE_DIR, Eigen::Vector3d(-0.9, -0.7, -0.05),
                                      Eigen::Vector3d(0.9, 0.7, 1.0))
          : cellmap::readOctree(args.map);
  const cellmap::ProcessPath path = cellmap::readProcessPath(args.path);
  std::printf(
      "map %s: res %.4f m, %zu nodes (%.1f s to get it); path %s\n",
      args.map.empty() ? "box_on_pallet as config/default.yaml builds it" : args.map.c_str(),
      source->getResolution(), source->size(),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
      args.path.c_str());

  struct Map {
    const char* name;
    const octomap::OcTree* tree;
  };
  std::vector<std::unique_ptr<octomap::OcTree>> owned;
  std::vector<Map> maps{{"full", source.get()}};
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
      {"M3", parametrization({0.10, 0.25}, 0.04, 0.15)}};
  for (const auto& [name, config] : params) {
    owned.push_back(std::move(mm::build(*source, path, config).tree));
    maps.push_back({name, owned.back().get()});
  }

  std::mt19937 rng(args.seed);
  for (const QuerySet& set : makeQueries(rng, *source, path, args.queries)) {
    std::vector<std::vector<col::FclShape>> fcl(set.states.size());
    for (std::size_t i = 0; i < set.states.size(); ++i)
      for (const auto& s : set.states[i]) fcl[i].emplace_back(s);
    std::printf("\n== %s: %zu queries of %zu shape(s), fastest of %d runs each\n", set.name.c_str(),
                set.states.size(), set.states.front().size(), args.runs);
    std::printf("%-5s %-5s %9s %10s %9s %9s %9s %13s %8s %7s %8s %8s\n", "map", "eng.", "nodes",
                "queries/s", "med us", "p99 us", "boxes/q", "agree w/ FCL", "collide", "misses",
                "false", "vs FCL-full");
    Timing fcl_full;
    for (const Map& m : maps) {
      const Timing f = timeFcl(*m.tree, fcl, args.runs);
      if (m.tree == source.get()) fcl_full = f;
      const Timing o = timeOurs(*m.tree, set.states, args.runs);
      printRow(m.name, "FCL", m.tree->size(), f, f, fcl_full, false);
      printRow(m.name, "ours", m.tree->size(), o, f, fcl_full, true);
    }
  }
  std::printf(
      "\nagree: our verdicts equal to FCL's on the same map; misses / false: against FCL on the "
      "full map; vs FCL-full: total time of FCL on the full map / this row's\n");
  return 0;
}
