// Outputs that cannot be written, for every command that writes one: an output folder that is a
// file, that sits under a file, that holds the current folder or is the root, that another
// process is writing, a folder where an output file goes; single files (multimap, render,
// localize -o) under a file or where a folder is. Exit 3 where the output cannot be written, 2
// where the option itself is wrong; nothing written but a failed run's report.
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/pipeline/tiny_run.hpp"

namespace cellmap::test {
namespace {

/// The tiny pipeline's files plus `extra`.
std::map<std::string, std::string> tinyWith(std::map<std::string, std::string> extra = {}) {
  auto files = tinyRunFiles(4, 8);
  for (auto& [name, bytes] : extra) files[name] = std::move(bytes);
  return files;
}

const std::string kPath = "{src}/datasets/box_on_pallet/paths/case1_edge_world.yaml";
/// The shell line that holds out's lock (as a running writer does, its pid in the lock file)
/// while `cellmap` runs again.
std::string whileLocked(const std::string& lock, const std::string& args) {
  return "--version > /dev/null && sh -c 'echo $$ > " + lock + " && exec flock " + lock +
         " {cellmap} " + args + "'";
}

}  // namespace

CELLMAP_BAD_INPUTS(output) {
  return {
      // --- cellmap run: the output folder
      {"run_output_is_a_file",
       tinyWith({{"other", "a file"}}),
       "run tiny.yaml -o other",
       {"--output other", "is a file, not a folder"}},
      {"run_config_output_is_a_file",
       tinyWith({{"out", "a file"}}),
       "run tiny.yaml",
       {"output", "is a file, not a folder"}},
      {"run_set_output_is_a_file",
       tinyWith({{"elsewhere", "a file"}}),
       "run tiny.yaml --set output=elsewhere",
       {"output", "is a file, not a folder"}},
      {"run_output_under_a_file",
       tinyWith({{"blocker", "a file"}}),
       "run tiny.yaml -o blocker/out",
       {"blocker", "Not a directory"},
       3},
      {"run_output_is_the_root",
       tinyWith(),
       "run tiny.yaml -o /",
       {"/", "cannot be an output folder"}},
      {"run_output_holds_the_current_folder",
       tinyWith(),
       "run tiny.yaml -o {dir}",
       {"{dir}", "holds the current folder"}},
      {"run_output_is_the_current_folder_dot",
       tinyWith(),
       "run tiny.yaml -o .",
       {"holds the current folder"}},
      {"run_output_folder_in_use",
       tinyWith({{"out/map.bt", "the earlier run's"}}),
       whileLocked(".out.lock", "run tiny.yaml -o {dir}/out"),
       {"{dir}/out is being written by process", ".out.lock"},
       3},
      {"run_config_output_folder_in_use",
       tinyWith(),
       whileLocked(".out.lock", "run tiny.yaml"),
       {"{dir}/out is being written by process"},
       3},
      {"run_lock_file_is_a_folder",
       tinyWith({{".out.lock/inside", ""}}),
       "run tiny.yaml -o {dir}/out",
       {"{dir}/.out.lock", "Is a directory"},
       3},
      {"run_output_in_proc", tinyWith(), "run tiny.yaml -o /proc/cellmap_out", {"/proc"}, 3},
      {"run_folder_where_an_output_file_goes",
       tinyWith({{"out/cloud.pcd/inside", "the user's"}}),
       "run tiny.yaml -o {dir}/out",
       {"cannot replace {dir}/out/cloud.pcd: it is a folder",
        "the earlier outputs in {dir}/out are untouched"},
       3,
       {"out/report.failed.json"}},
      {"run_file_where_an_output_folder_goes",
       tinyWith({{"tiny.yaml",
                  "name: tiny\ndataset: data\noutput: out\nstages:\n  - stage: profiles.load\n"
                  "  - stage: export.cloud\n    files: [sub/cloud.pcd]\n"},
                 {"out/sub", "a file"}}),
       "run tiny.yaml",
       {"sub", "it is a file", "the earlier outputs in"},
       3,
       {"out/report.failed.json"}},

      // --- cellmap simulate and import: the dataset folder
      {"simulate_output_is_a_file",
       {{"out", "a file"}},
       "simulate scene.yaml -o out",
       {"-o", "is a file, not a folder"}},
      {"simulate_output_under_a_file",
       {{"blocker", "a file"}},
       "simulate scene.yaml -o blocker/out",
       {"-o", "Not a directory", "blocker"},
       3},
      {"import_output_is_a_file",
       {{"in.csv", "x,z\n0,1\n"}, {"out", "a file"}},
       "import xz-csv in.csv -o out --row-pitch 1",
       {"out", "not a folder"}},
      {"import_output_under_a_file",
       {{"in.csv", "x,z\n0,1\n"}, {"blocker", "a file"}},
       "import xz-csv in.csv -o blocker/out --row-pitch 1",
       {"-o", "Not a directory", "blocker"},
       3},

      // --- the standard output (stats, --json) on a full disk
      {"stats_standard_output_full",
       {{"map.bt", "# Octomap OcTree binary file\nid OcTree\nsize 0\nres 0.1\ndata\n"}},
       "--version > /dev/null && sh -c '{cellmap} stats map.bt --json > /dev/full'",
       {"cannot write the standard output: No space left on device"},
       3},

      // --- single files: multimap, render, localize -o
      {"multimap_output_under_a_file",
       {{"blocker", "a file"}},
       "multimap map.bt --path " + kPath + " -o blocker/mm.bt",
       {"-o", "blocker/mm.bt", "Not a directory"},
       3},
      {"multimap_output_is_a_folder",
       {{"mm.bt/inside", ""}},
       "multimap map.bt --path " + kPath + " -o mm.bt",
       {"-o", "mm.bt: it is a folder"},
       3},
      {"render_output_under_a_file",
       {{"blocker", "a file"}},
       "render map.bt -o blocker/map.png",
       {"-o", "blocker/map.png", "Not a directory"},
       3},
      {"render_output_is_a_folder",
       {{"map.png/inside", ""}},
       "render map.bt -o map.png",
       {"-o", "map.png: it is a folder"},
       3},
      {"localize_output_under_a_file",
       {{"blocker", "a file"}},
       "localize scene.pcd part.stl --initial pose.yaml -o blocker/pose.yaml",
       {"-o", "blocker/pose.yaml", "Not a directory"},
       3},
      {"localize_output_is_a_folder",
       {{"pose.yaml/inside", ""}},
       "localize scene.pcd part.stl --initial nominal.yaml -o pose.yaml",
       {"-o", "pose.yaml: it is a folder"},
       3},
  };
}

}  // namespace cellmap::test
