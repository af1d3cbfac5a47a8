// bench_check [--map MAP.bt] [--states N] [--sample S] [--seed S] [--robots NAME,...]
//             [--queries collision,all] [--keep DIR]
//
// `cellmap check` measured where users meet it: the command line, run as a child process,
//   cellmap check MAP --robot ROBOT.yaml --states STATES.txt --query Q --json
// on the default map (out/default/map.bt, as `cellmap run config/default.yaml` makes it) and on
// its Multimap 1 (made by `cellmap multimap MAP --path case1 --radii 70mm,140mm,250mm
// --min-voxel 40mm --max-voxel 300mm`, the paper's parametrization around test case 1), against
// FCL in this process on the same states of the same trees:
//   FCL   fcl::collide() per link and tool shape against fcl::OcTree of the tree read from the
//         same file (geometries made once per robot, moved per state; forward kinematics
//         included), stopping at the first colliding shape
//   ours  the same states through check::StateChecker in this process (the command's engine,
//         without the command), for where the command's time goes
//   CLI   per state after loading: the command's own time of its check phase (the line
//         `check: map read in R s; N states checked in T s (M ms each)` it logs), and the whole
//         command's wall time (reading the robot, the states and the map, writing the JSON)
// Robots: cellmap_arm, the KUKA KR 16-2 and the ABB IRB 2400 of ../shared/data/robots (skipped
// with a message when absent), with cellmap_arm's torch and base orientation. N states (default
// 10^4) uniform within the joint limits (self-colliding ones kept: a user's states are not
// filtered either). The base: where cellmap_arm stands (1.2 m before the pallet) few random
// states reach the part, and moved towards it the base itself collides (all do); so the robot
// hangs from the ceiling (cellmap_arm's base orientation turned by 180 deg about world x) above
// the middle of the map's known space, its height found by bisection until
// 45-55 % of the first S states (default 1000) collide with the full map by our engine (in this
// process); the base is printed. The verdicts of the command are compared with FCL's on the same
// map, state by state. Release build only.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "stages/check/prepared_robot.hpp"
#include "stages/check/state_check.hpp"
#include "stages/collision/fcl_reference.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/robot/robot_yaml.hpp"
#include "tests/stages/collision/robot_workloads.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"
#include "tests/support/test_support.hpp"

namespace fs = std::filesystem;
using cellmap::Pose;
namespace check = cellmap::check;
namespace col = cellmap::collision;
namespace robot = cellmap::robot;

namespace {

struct Args {
  std::string map = std::string(CELLMAP_SOURCE_DIR) + "/out/default/map.bt";
  std::size_t states = 10000, sample = 1000;
  unsigned seed = 20261222;
  std::vector<std::string> robots{"cellmap_arm", "kuka_kr16_2", "abb_irb2400"};
  std::vector<std::string> queries{"collision", "all"};
  std::string keep;
};

std::vector<std::string> list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

Args parseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool value = i + 1 < argc;
    if (value && arg == "--map") {
      a.map = argv[++i];
    } else if (value && arg == "--states") {
      a.states = static_cast<std::size_t>(std::max(1, std::atoi(argv[++i])));
    } else if (value && arg == "--sample") {
      a.sample = static_cast<std::size_t>(std::max(1, std::atoi(argv[++i])));
    } else if (value && arg == "--seed") {
      a.seed = static_cast<unsigned>(std::atoi(argv[++i]));
    } else if (value && arg == "--robots") {
      a.robots = list(argv[++i]);
    } else if (value && arg == "--queries") {
      a.queries = list(argv[++i]);
    } else if (value && arg == "--keep") {
      a.keep = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: bench_check [--map MAP.bt] [--states N] [--sample S] [--seed S] "
                   "[--robots cellmap_arm,kuka_kr16_2,abb_irb2400] [--queries collision,all] "
                   "[--keep DIR]\n");
      std::exit(2);
    }
  }
  return a;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string readText(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs a command line through the shell; its wall time, or a message and exit on failure.
double run(const std::string& command, int allowed_code = 0) {
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(command.c_str());
  const double s = secondsSince(t0);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code != 0 && code != allowed_code) {
    std::fprintf(stderr, "failed (exit %d): %s\n", code, command.c_str());
    std::exit(1);
  }
  return s;
}

/// The robot's ROBOT.yaml text (absolute URDF path), cellmap_arm's base pose in it to be moved.
struct RobotText {
  std::string yaml;
  std::string base_line;  ///< the line to replace
};

std::optional<RobotText> robotText(const std::string& name, const fs::path& dir) {
  if (!col::test::cellRobot(name, dir)) return std::nullopt;
  RobotText r;
  if (name == "cellmap_arm") {
    const fs::path folder = fs::path(CELLMAP_SOURCE_DIR) / "datasets/robots/cellmap_arm";
    r.yaml = readText(folder / "robot.yaml");
    r.yaml = std::regex_replace(r.yaml, std::regex("urdf: arm.urdf"),
                                "urdf: " + (folder / "arm.urdf").string());
  } else {
    r.yaml = readText(dir / (name + ".yaml"));
  }
  r.base_line =
      "position: [0.0, -1.2, 0.0], orientation: [0, 0, 0.7071067811865476, 0.7071067811865476]";
  if (r.yaml.find(r.base_line) == std::string::npos) {
    std::fprintf(stderr, "%s: no base line '%s' to move\n", name.c_str(), r.base_line.c_str());
    std::exit(1);
  }
  return r;
}

fs::path writeRobot(const RobotText& r, const fs::path& file, const Eigen::Vector3d& base) {
  // Hanging from the ceiling: cellmap_arm's orientation turned by 180 deg about world x.
  char line[160];
  std::snprintf(line, sizeof line,
                "position: [%.4f, %.4f, %.4f], orientation: [0.7071067811865476, "
                "-0.7071067811865476, 0, 0]",
                base.x(), base.y(), base.z());
  std::string yaml = r.yaml;
  yaml.replace(yaml.find(r.base_line), r.base_line.size(), line);
  std::ofstream(file) << yaml;
  return file;
}

double collidingFraction(const robot::RobotModel& robot, const octomap::OcTree& map,
                         const std::vector<robot::JointVector>& states, std::size_t n) {
  check::StateCheckOptions o;
  o.query = check::Query{true, false, false};
  const check::StateChecker checker(robot, map, o);
  std::size_t hit = 0;
  for (std::size_t i = 0; i < n; ++i) hit += checker.check(states[i]).collides;
  return static_cast<double>(hit) / static_cast<double>(n);
}

struct Verdicts {
  std::vector<bool> collides;
  double seconds = 0.0;  // per state
};

Verdicts fclPerLink(const robot::RobotModel& robot, const octomap::OcTree& tree,
                    const std::vector<robot::JointVector>& states) {
  const check::PreparedRobot prepared(robot);
  const col::FclOctree octree(tree);
  std::vector<col::FclShape> shapes;
  for (const auto& part : prepared.parts()) shapes.emplace_back(part.shape);
  Verdicts v;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& q : states) {
    const std::vector<Pose> T_world_shape = prepared.poses(q);
    bool hit = false;
    for (std::size_t k = 0; k < shapes.size() && !hit; ++k) {
      shapes[k].setPose(T_world_shape[k]);
      hit = octree.collides(shapes[k]);
    }
    v.collides.push_back(hit);
  }
  v.seconds = secondsSince(t0) / static_cast<double>(states.size());
  return v;
}

Verdicts oursInProcess(const robot::RobotModel& robot, const octomap::OcTree& tree,
                       const std::vector<robot::JointVector>& states, const check::Query& query) {
  check::StateCheckOptions o;
  o.query = query;
  const check::StateChecker checker(robot, tree, o);
  Verdicts v;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& q : states) v.collides.push_back(checker.check(q).collides);
  v.seconds = secondsSince(t0) / static_cast<double>(states.size());
  return v;
}

struct CliResult {
  Verdicts verdicts;
  double command_s = 0.0, read_s = 0.0, check_s = 0.0;
  std::size_t self_colliding = 0;
};

CliResult cellmapCheck(const fs::path& map, const fs::path& robot_yaml, const fs::path& states,
                       const std::string& query, const fs::path& dir) {
  const fs::path out = dir / "check.json", err = dir / "check.err";
  CliResult r;
  r.command_s = run(std::string(CELLMAP_EXE) + " check " + map.string() + " --robot " +
                        robot_yaml.string() + " --states " + states.string() + " --query " + query +
                        " --json > " + out.string() + " 2> " + err.string(),
                    1);
  const std::string log = readText(err);
  std::smatch m;
  if (!std::regex_search(log, m,
                         std::regex("map read in ([0-9.]+) s; [0-9]+ states checked in ([0-9.]+) "
                                    "s"))) {
    std::fprintf(stderr, "no timing line in the command's log:\n%s\n", log.c_str());
    std::exit(1);
  }
  r.read_s = std::stod(m[1]);
  r.check_s = std::stod(m[2]);
  const nlohmann::json j = nlohmann::json::parse(readText(out));
  for (const auto& s : j) {
    r.verdicts.collides.push_back(s.value("collides", false));
    r.self_colliding += s.contains("self_collision") && !s["self_collision"].is_null();
  }
  r.verdicts.seconds = r.check_s / static_cast<double>(j.size());
  return r;
}

std::size_t agreeing(const std::vector<bool>& a, const std::vector<bool>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) n += a[i] == b[i];
  return n;
}

std::size_t count(const std::vector<bool>& a) {
  return static_cast<std::size_t>(std::count(a.begin(), a.end(), true));
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parseArgs(argc, argv);
#ifndef NDEBUG
  std::printf("WARNING: not a Release build; times are not meaningful\n");
#endif
  if (!fs::exists(args.map)) {
    std::fprintf(stderr,
                 "%s is absent: make it with `cellmap run config/default.yaml` (or give --map)\n",
                 args.map.c_str());
    return 2;
  }
  const cellmap::test::TempDir temp;
  const fs::path dir = args.keep.empty() ? temp.path() : fs::path(args.keep);
  fs::create_directories(dir);

  // The maps, each as the command reads it, and Multimap 1 made by the command line.
  const fs::path path =
      fs::path(CELLMAP_SOURCE_DIR) / "datasets/box_on_pallet/paths/case1_edge_world.yaml";
  const fs::path m1 = dir / "multimap1.bt";
  const double multimap_s =
      run(std::string(CELLMAP_EXE) + " multimap " + args.map + " --path " + path.string() +
          " --radii 70mm,140mm,250mm --min-voxel 40mm --max-voxel 300mm -o " + m1.string() +
          " > /dev/null");
  auto t0 = std::chrono::steady_clock::now();
  const auto full = cellmap::readOctree(args.map);
  const double read_full_s = secondsSince(t0);
  const auto multimap = cellmap::readOctree(m1);
  std::printf(
      "map %s: %zu nodes, read in %.2f s in this process; Multimap 1 (cellmap multimap, "
      "%.1f s): %zu nodes\n",
      args.map.c_str(), full->size(), read_full_s, multimap_s, multimap->size());
  struct Map {
    const char* name;
    fs::path file;
    const octomap::OcTree* tree;
  };
  const Map maps[] = {{"full", args.map, full.get()}, {"M1", m1, multimap.get()}};
  double x0, y0, z0, x1, y1, z1;
  full->getMetricMin(x0, y0, z0);
  full->getMetricMax(x1, y1, z1);
  const Eigen::Vector3d middle(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0);
  const double top = z1;
  const Eigen::Vector3d cell_base(0.0, -1.2, 0.0);  // cellmap_arm's

  std::printf("\n%-12s %-4s %9s %-9s %6s %10s %10s %10s %9s %9s %8s %8s %11s %11s %9s\n", "robot",
              "map", "nodes", "query", "coll.%", "FCL ms/st", "ours ms/st", "CLI ms/st",
              "CLI cmd s", "map rd s", "agree", "self %", "FCL/CLI", "FCLfull/CLI", "FCL/ours");
  for (const std::string& name : args.robots) {
    const auto text = robotText(name, dir);
    if (!text) {
      std::printf("%s: skipped, ../shared/data/robots/%s is absent\n", name.c_str(), name.c_str());
      continue;
    }
    // The states, within the joint limits (the base does not change them).
    const fs::path yaml = dir / (name + "_bench.yaml");
    robot::RobotModel model = robot::loadRobot(writeRobot(*text, yaml, cell_base));
    std::mt19937 rng(args.seed);
    std::vector<robot::JointVector> drawn;
    for (std::size_t i = 0; i < args.states; ++i)
      drawn.push_back(cellmap::test::randomJoints(model, rng));
    // The base: standing where cellmap_arm stands, few random states reach the part (and moved
    // towards it, the base itself collides: all do). So it hangs from the ceiling above the
    // middle of the map's known space, its height found by bisection: lower, more of the states
    // reach down into the map (and at the lowest the base itself collides).
    double low = top, high = top + 3.0, fraction = 0.0;
    Eigen::Vector3d base(middle.x(), middle.y(), top + 1.0);
    const std::size_t sample = std::min(args.sample, drawn.size());
    for (int step = 0; step < 30; ++step) {
      model = robot::loadRobot(writeRobot(*text, yaml, base));
      fraction = collidingFraction(model, *full, drawn, sample);
      if (fraction >= 0.45 && fraction <= 0.55) break;
      (fraction > 0.5 ? low : high) = base.z();
      base.z() = 0.5 * (low + high);
    }
    // The states file the command reads, and the states as it parses them.
    const fs::path states_file = dir / (name + "_states.txt");
    {
      std::ofstream out(states_file);
      for (const auto& q : drawn) {
        for (Eigen::Index j = 0; j < q.size(); ++j)
          out << (j ? "," : "") << std::to_string(q[j] * 180.0 / M_PI);
        out << "\n";
      }
    }
    std::vector<robot::JointVector> states;
    for (const auto& s :
         check::readStatesFile(states_file.string(), model.dof(), model.name(), args.states))
      states.push_back(s.q);
    std::printf(
        "%s: base at [%.3f, %.3f, %.3f] m, %.0f %% of the first %zu states collide with "
        "the full map; %zu states in %s\n",
        name.c_str(), base.x(), base.y(), base.z(), 100.0 * fraction, sample, states.size(),
        states_file.c_str());

    std::vector<Verdicts> fcl;
    for (const Map& m : maps) fcl.push_back(fclPerLink(model, *m.tree, states));
    for (std::size_t k = 0; k < std::size(maps); ++k) {
      const Map& m = maps[k];
      for (const std::string& query : args.queries) {
        const check::Query q = check::Query::parse(query, {});
        const Verdicts ours = oursInProcess(model, *m.tree, states, q);
        const CliResult cli = cellmapCheck(m.file, yaml, states_file, query, dir);
        const double n = static_cast<double>(states.size());
        std::printf(
            "%-12s %-4s %9zu %-9s %6.1f %10.4f %10.4f %10.4f %9.2f %9.2f %8zu %8s %11.1f %11.1f "
            "%9.1f\n",
            name.c_str(), m.name, m.tree->size(), query.c_str(),
            100.0 * static_cast<double>(count(cli.verdicts.collides)) / n, fcl[k].seconds * 1e3,
            ours.seconds * 1e3, cli.verdicts.seconds * 1e3, cli.command_s, cli.read_s,
            agreeing(cli.verdicts.collides, fcl[k].collides),
            q.self ? std::to_string(100.0 * static_cast<double>(cli.self_colliding) / n)
                         .substr(0, 4)
                         .c_str()
                   : "-",
            fcl[k].seconds / cli.verdicts.seconds, fcl[0].seconds / cli.verdicts.seconds,
            fcl[k].seconds / ours.seconds);
      }
    }
  }
  std::printf(
      "\ncoll.%%: states the command found colliding with the map; FCL / ours / CLI ms/st: per "
      "state after loading (CLI: the command's own check phase); CLI cmd s: the whole command "
      "(robot, states, map read, check, JSON); map rd s: its map read (and the checker's set-up); "
      "agree: the command's verdicts equal to FCL's on the same map (of N); FCL/CLI: FCL on "
      "the same map per state / the command's per state; FCLfull/CLI: FCL on the full map / "
      "the command's; FCL/ours: FCL on the same map / our engine in this process\n");
  return 0;
}
