// `cellmap init` and `cellmap batch`: a dataset folder without dataset.yaml, an existing config
// without --force, a robot that is missing or has no path to check; a batch without its config,
// with --jobs 0 or an output that is a file. Each refusal names the option or file and writes
// nothing.
#include <string>
#include <vector>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/tiny_dataset_case.hpp"

namespace cellmap::test {
namespace {

/// The tiny dataset's files (ds/...), for a command other than run.
std::map<std::string, std::string> tinyDataset() {
  auto files = tinyDatasetRun("files", {}, {}).files;
  files.erase("run.yaml");
  return files;
}

BadInput withTiny(std::string name, std::map<std::string, std::string> extra, std::string args,
                  std::vector<std::string> expect) {
  auto files = tinyDataset();
  files.insert(extra.begin(), extra.end());
  return BadInput(std::move(name), std::move(files), std::move(args), std::move(expect));
}

}  // namespace

CELLMAP_BAD_INPUTS(init_batch) {
  return {
      BadInput("init_no_dataset_yaml", {{"ds/readme.txt", "x"}}, "init ds",
               {"ds", "no dataset.yaml"}),
      withTiny("init_config_exists", {{"ds/cellmap.yaml", "mine\n"}}, "init ds",
               {"--output", "ds/cellmap.yaml exists", "--force"}),
      withTiny("init_output_folder", {{"cfg/x", "x"}}, "init ds -o cfg",
               {"--output", "is a folder"}),
      withTiny("init_robot_missing", {}, "init ds --robot robot.yaml",
               {"--robot", "file does not exist"}),
      withTiny("init_robot_without_path", {{"robot.yaml", "name: r\n"}},
               "init ds --robot robot.yaml", {"--robot", "no process_path"}),
      withTiny("batch_config_missing", {}, "batch run.yaml ds -o out",
               {"run.yaml", "file does not exist"}),
      withTiny("batch_jobs_zero", {{"run.yaml", "stages:\n  - stage: profiles.load\n"}},
               "batch run.yaml ds -o out --jobs 0", {"--jobs", ">= 1"}),
      withTiny("batch_output_file",
               {{"run.yaml", "stages:\n  - stage: profiles.load\n"}, {"out", "x"}},
               "batch run.yaml ds -o out", {"--output", "is a file"}),
      BadInput("batch_no_dataset", {{"run.yaml", "stages:\n  - stage: profiles.load\n"}},
               "batch run.yaml -o out", {"DATASET"}),
  };
}

}  // namespace cellmap::test
