// bench_planning [--robot cellmap_arm|kuka_kr16_2|abb_irb2400|ROBOT.yaml]
//                [--map MAP.bt | --write-map MAP.bt] [--runs N] [--seed S] [--rrt-connect-time T]
// [--rrt-star-time T]
//                [--step M] [--case 1|2] [--remove-outliers] [--checker ours|fcl]
//                [--home Q1,...,Q6 | --home-at X,Y,Z] [--from-tree]
//
// The paper's Table 2: planning the shipped cellmap_arm (datasets/robots/cellmap_arm) along the
// box_on_pallet test cases against the full-resolution map and its Multimaps M1-M3 (the paper's
// parametrizations, built for that case's path), in one run.
//   preprocessing  the map read from a .bt file; for a Multimap the file read (checked, not made
//                  into a tree) and the Multimap built straight from its records
//                  (multimap::buildFromBinary), or with --from-tree the map read and the Multimap
//                  built from it
//   planning       home -> the first path pose with the planner (OMPL RRTConnect or RRT*); then
//                  path sample to path sample (every --step, default 5 mm; the torch pointing
//                  down at one heading), the straight joint motion where it is free and the
//                  planner only where it collides, the TCP within the segment's tolerance
//   validity       no self-collision (FCL) and the map's verdict on that map: our OctreeCollider,
//                  or with --checker fcl FCL's fcl::OcTree (the same verdicts; a planner with
//                  FCL's cost per check, as the paper's)
//   re-check       every returned path densified so that no point of the robot moves more than
//                  1 mm between states, each state checked on the full-resolution map; a path
//                  colliding there is a failure
// Home: robot.yaml's home, joints (0, 0, 0, 0, 90 deg, 0): the upper arm up, the forearm level
// towards the pallet, the torch pointing down, the wrist 1.32 m above the floor; --home (joints in
// degrees) or --home-at (the IK solution nearest that home with the TCP there, torch down at 270
// deg) override it. Torch headings (every 15 deg) are ranked by how near home their IK chain
// along the path starts (kinematics and self-collision only); each map's plan takes the first
// whose samples are all free on that map (within the planning time). OMPL is seeded once
// (--seed); each run of the same request then draws other samples. Without --map the map is built
// as config/paper_case1.yaml builds it (datasets/box_on_pallet, 3.2 mm) and written to a temporary
// .bt (or --write-map's) to be read back; --remove-outliers drops the recording's stray returns
// first (a radius outlier filter, 5 mm / 3 neighbours, after the voxel grid): the default map
// keeps them, and a few lie on the paths. Preprocessing: the median of 3 reads, plus the Multimap
// build, plus making the state checker on that map (the collider's obstacle bounds, FCL's
// objects). Release build only.
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "pipeline/process_path_io.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/multimap/multimap.hpp"
#include "stages/planning/process_planner.hpp"
#include "stages/robot/robot_yaml.hpp"
#include "tests/stages/collision/collision_test_maps.hpp"
#include "tests/stages/collision/robot_workloads.hpp"

namespace fs = std::filesystem;
namespace mm = cellmap::multimap;
namespace pl = cellmap::planning;

namespace {

struct Args {
  std::string map;
  std::string write_map;
  int runs = 6;
  unsigned seed = 20261213;
  double rrt_connect_s = 5.0;
  double rrt_star_s = 2.0;
  double step_m = 0.005;
  int only_case = 0;
  bool remove_outliers = false;
  pl::MapEngine engine = pl::MapEngine::Ours;
  std::vector<double> home_deg;       // empty: the default home
  std::vector<double> home_at;        // a TCP position (m) for home, torch down at 270 deg
  bool from_tree = false;             // Multimaps from the read map, not straight from the file
  std::string robot = "cellmap_arm";  // a name of robot_workloads.hpp or a ROBOT.yaml
};

Args parseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool value = i + 1 < argc;
    if (value && arg == "--robot") {
      a.robot = argv[++i];
    } else if (value && arg == "--map") {
      a.map = argv[++i];
    } else if (value && arg == "--write-map") {
      a.write_map = argv[++i];
    } else if (arg == "--remove-outliers") {
      a.remove_outliers = true;
    } else if (arg == "--from-tree") {
      a.from_tree = true;
    } else if (value && arg == "--checker") {
      const std::string engine = argv[++i];
      if (engine != "ours" && engine != "fcl") {
        std::fprintf(stderr, "--checker: expected ours or fcl, got '%s'\n", engine.c_str());
        std::exit(2);
      }
      a.engine = engine == "fcl" ? pl::MapEngine::Fcl : pl::MapEngine::Ours;
    } else if (value && arg == "--home-at") {
      std::stringstream list(argv[++i]);
      for (std::string v; std::getline(list, v, ',');) a.home_at.push_back(std::atof(v.c_str()));
      if (a.home_at.size() != 3) {
        std::fprintf(stderr, "--home-at: expected x,y,z in m\n");
        std::exit(2);
      }
    } else if (value && arg == "--home") {
      std::stringstream list(argv[++i]);
      for (std::string v; std::getline(list, v, ',');) a.home_deg.push_back(std::atof(v.c_str()));
      if (a.home_deg.size() != 6) {
        std::fprintf(stderr, "--home: expected 6 joint values in degrees, comma-separated\n");
        std::exit(2);
      }
    } else if (value && arg == "--runs") {
      a.runs = std::max(1, std::atoi(argv[++i]));
    } else if (value && arg == "--seed") {
      a.seed = static_cast<unsigned>(std::atoi(argv[++i]));
    } else if (value && arg == "--rrt-connect-time") {
      a.rrt_connect_s = std::atof(argv[++i]);
    } else if (value && arg == "--rrt-star-time") {
      a.rrt_star_s = std::atof(argv[++i]);
    } else if (value && arg == "--step") {
      a.step_m = std::atof(argv[++i]);
    } else if (value && arg == "--case") {
      a.only_case = std::atoi(argv[++i]);
    } else {
      std::fprintf(
          stderr,
          "usage: bench_planning [--map MAP.bt | --write-map MAP.bt] [--runs N] [--seed S] "
          "[--rrt-connect-time T] [--rrt-star-time T] [--step M] [--case 1|2] "
          "[--remove-outliers] [--checker ours|fcl] [--home Q1,...,Q6 (deg) | --home-at X,Y,Z "
          "(m)] [--from-tree]\n");
      std::exit(2);
    }
  }
  return a;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

mm::MultimapConfig parametrization(std::vector<double> radii, double min_v, double max_v) {
  mm::MultimapConfig c;
  c.radii_m = std::move(radii);
  c.min_voxel_m = min_v;
  c.max_voxel_m = max_v;
  return c;
}

/// One map's and planner's runs.
struct Row {
  std::vector<double> plan_s, joint_rad, tcp_m, checks;
  double heading_deg = 0.0;
  int successes = 0, unsolved = 0, recheck_failures = 0;
  std::string last_failure;
};

}  // namespace

int main(int argc, char** argv) {
  const Args args = parseArgs(argc, argv);
#ifndef NDEBUG
  std::printf("WARNING: not a Release build; times are not meaningful\n");
#endif
  ompl::RNG::setSeed(args.seed);
  const fs::path source_dir = CELLMAP_SOURCE_DIR;
  // The robot: cellmap_arm, the KUKA KR 16-2 or ABB IRB 2400 of ../shared/data standing where
  // cellmap_arm stands with its torch (tests/stages/collision/robot_workloads.hpp), or a
  // ROBOT.yaml.
  const fs::path robot_dir =
      fs::temp_directory_path() / ("bench_planning_" + std::to_string(getpid()));
  fs::create_directories(robot_dir);
  std::optional<cellmap::robot::RobotModel> loaded =
      fs::exists(args.robot) ? std::optional(cellmap::robot::loadRobot(args.robot))
                             : cellmap::collision::test::cellRobot(args.robot, robot_dir);
  fs::remove_all(robot_dir);
  if (!loaded) {
    std::fprintf(stderr, "--robot %s: neither a ROBOT.yaml nor a robot of ../shared/data here\n",
                 args.robot.c_str());
    return 2;
  }
  const cellmap::robot::RobotModel& arm = *loaded;
  if (!arm.home() && args.home_deg.empty() && args.home_at.empty()) {
    std::fprintf(stderr, "%s gives no home: give --home or --home-at\n", arm.name().c_str());
    return 2;
  }
  pl::Joints home = arm.home() ? *arm.home() : pl::Joints::Zero(6);
  if (!args.home_deg.empty())
    for (int j = 0; j < 6; ++j) home[j] = args.home_deg[static_cast<std::size_t>(j)] * M_PI / 180;
  if (!args.home_at.empty()) {
    const Eigen::Vector3d at(args.home_at[0], args.home_at[1], args.home_at[2]);
    const auto solutions = arm.inverse(pl::torchDown(at, 1.5 * M_PI));
    if (solutions.empty()) {
      std::fprintf(stderr, "--home-at: no IK solution with the torch down at 270 deg there\n");
      return 2;
    }
    home = cellmap::robot::nearest(solutions, home);
  }
  std::printf("home: joints (");
  for (int j = 0; j < 6; ++j) std::printf("%s%.1f", j ? ", " : "", home[j] * 180 / M_PI);
  std::printf(") deg, the TCP at (%.3f, %.3f, %.3f) m\n", arm.T_world_tcp(home).translation().x(),
              arm.T_world_tcp(home).translation().y(), arm.T_world_tcp(home).translation().z());

  // The map as a file, so that preprocessing includes reading it as a planner would.
  fs::path map_file = args.map;
  fs::path temporary;
  if (map_file.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto built = cellmap::collision::test::boxOnPalletMap(
        source_dir, Eigen::Vector3d(-0.9, -0.7, -0.05), Eigen::Vector3d(0.9, 0.7, 1.0),
        args.remove_outliers);
    if (args.write_map.empty()) {
      temporary =
          fs::temp_directory_path() / ("bench_planning_" + std::to_string(::getpid()) + ".bt");
      map_file = temporary;
    } else {
      map_file = args.write_map;
    }
    built->writeBinaryConst(map_file.string());
    std::printf(
        "map: box_on_pallet as config/paper_case1.yaml builds it%s, %zu nodes (%.1f s), as %s\n",
        args.remove_outliers ? " (+ radius outlier removal)" : "", built->size(), secondsSince(t0),
        map_file.c_str());
  }

  const std::pair<const char*, mm::MultimapConfig> params[] = {
      {"M1", parametrization({0.07, 0.14, 0.25}, 0.04, 0.30)},
      {"M2", parametrization({0.14}, 0.04, 0.30)},
      {"M3", parametrization({0.10, 0.25}, 0.04, 0.15)}};
  const std::pair<const char*, double> planners[] = {{"rrt_connect", args.rrt_connect_s},
                                                     {"rrt_star", args.rrt_star_s}};
  const char* cases[] = {"case1_edge_world.yaml", "case2_into_box_world.yaml"};

  for (int c = 0; c < 2; ++c) {
    if (args.only_case && args.only_case != c + 1) continue;
    const cellmap::ProcessPath path =
        cellmap::readProcessPath(source_dir / "datasets/box_on_pallet/paths" / cases[c]);
    std::vector<double> headings;
    for (int deg = 0; deg < 360; deg += 15) headings.push_back(deg * M_PI / 180.0);
    const std::vector<double> ranked = pl::rankHeadings(arm, path, home, args.step_m, headings);

    // The read is timed 3 times, its median kept (the machine is shared, the first read may
    // find the file out of the page cache); the last read's tree is planned on.
    std::unique_ptr<octomap::OcTree> full;
    std::vector<double> reads;
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 3; ++i) {
      full.reset();
      t0 = std::chrono::steady_clock::now();
      full = cellmap::readOctree(map_file);
      reads.push_back(secondsSince(t0));
    }
    const double load_s = median(reads);
    struct Map {
      std::string name;
      const octomap::OcTree* tree;
      double preprocessing_s;
    };
    std::vector<Map> maps{{"full", full.get(), load_s}};
    // A Multimap is built straight from the file's records (multimap::buildFromBinary: the same
    // tree as built from the read map, without the full tree in memory): the file's checked
    // read (median of 3) plus the build. --from-tree: from the read map instead (its read plus
    // the build).
    std::vector<double> file_reads;
    cellmap::BinaryOctree file;
    for (int i = 0; i < 3 && !args.from_tree; ++i) {
      t0 = std::chrono::steady_clock::now();
      file = cellmap::readBinaryOctree(map_file);
      file_reads.push_back(secondsSince(t0));
    }
    const double file_s = median(file_reads);
    std::vector<std::unique_ptr<octomap::OcTree>> owned;
    for (const auto& [name, config] : params) {
      t0 = std::chrono::steady_clock::now();
      owned.push_back(std::move(
          args.from_tree ? mm::build(*full, path, config).tree
                         : mm::buildFromBinary(file.data(), file.resolution_m, path, config).tree));
      maps.push_back(
          {name, owned.back().get(), (args.from_tree ? load_s : file_s) + secondsSince(t0)});
    }
    const pl::RobotStateChecker full_checker(arm, *full);

    std::printf(
        "\n== test case %d (%s): %zu waypoints, samples every %.1f mm, %zu torch headings; "
        "%d runs per map and planner (time limits per planned leg: RRTConnect %.1f s, RRT* %.1f "
        "s)\n",
        c + 1, cases[c], path.waypoints.size(), args.step_m * 1e3, ranked.size(), args.runs,
        args.rrt_connect_s, args.rrt_star_s);
    std::printf("%-4s %-11s %8s %9s %9s %9s %9s %7s %8s %8s %8s %7s %8s %5s\n", "map", "planner",
                "nodes", "preproc s", "plan med", "plan mean", "total s", "success", "joint rad",
                "TCP m", "checks", "rechk F", "vs full", "head");
    for (const auto& [planner, time_limit] : planners) {
      double full_total = 0.0;
      for (const Map& m : maps) {
        t0 = std::chrono::steady_clock::now();
        const pl::RobotStateChecker checker(arm, *m.tree, args.engine);
        const double preprocessing_s = m.preprocessing_s + secondsSince(t0);
        pl::ProcessPlanOptions options;
        options.planner.planner = planner;
        options.planner.time_limit_s = time_limit;
        options.sample_step_m = args.step_m;
        options.headings_rad = ranked;
        Row row;
        for (int run = 0; run < args.runs; ++run) {
          const pl::ProcessPlan p = pl::planProcessPath(arm, checker, home, path, options);
          row.plan_s.push_back(p.seconds);
          row.heading_deg = p.heading_rad * 180.0 / M_PI;
          row.checks.push_back(static_cast<double>(p.checks));
          if (!p.solved) {
            ++row.unsolved;
            row.last_failure = p.failure;
            continue;
          }
          const pl::Recheck r = pl::recheck(arm, full_checker, p.path, 0.001);
          if (!r.free) {
            ++row.recheck_failures;
            row.last_failure = "re-check: " + std::to_string(r.colliding) + " of " +
                               std::to_string(r.states) + " states collide on the full map";
            continue;
          }
          ++row.successes;
          row.joint_rad.push_back(pl::pathLength(p.path));
          row.tcp_m.push_back(r.tcp_length_m);
        }
        const double total = preprocessing_s + mean(row.plan_s);
        if (m.tree == full.get()) full_total = total;
        std::printf(
            "%-4s %-11s %8zu %9.3f %9.3f %9.3f %9.3f %4d/%-2d %8.3f %8.3f %8.0f %7d %8.2f %5.0f\n",
            m.name.c_str(), planner, m.tree->size(), preprocessing_s, median(row.plan_s),
            mean(row.plan_s), total, row.successes, args.runs, median(row.joint_rad),
            median(row.tcp_m), median(row.checks), row.recheck_failures, full_total / total,
            row.heading_deg);
        if (!row.last_failure.empty())
          std::printf("     %d unsolved, %d re-check failures; last: %s\n", row.unsolved,
                      row.recheck_failures, row.last_failure.c_str());
        std::fflush(stdout);
      }
    }
  }
  std::printf(
      "\npreproc: read the .bt (+ Multimap build); total = preproc + mean planning; success: "
      "solved and free on the full map at <= 1 mm robot motion; joint rad, TCP m, checks: "
      "medians over the successful (checks: all) runs; vs full: full map's total / this row's\n");
  if (!temporary.empty()) fs::remove(temporary);
  return 0;
}
