// README "Your own data in five commands", run as a user runs it: the block's commands one after
// another in a fresh folder (beside the shipped datasets/, with the default run's cloud as
// scan.pcd), each one's exit code 0 and every line the README shows for it printed, in order
// ("..." stands for anything). A change to what the commands print, or to their numbers, fails
// here until the README says the same.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_run.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;

struct Step {
  std::string command;                ///< after "$ cellmap "
  std::vector<std::string> expected;  ///< the lines the README shows it printing
};

std::vector<Step> readmeSteps() {
  const std::string readme = test::readFile(test::sourceDir() / "README.md");
  const auto begin = readme.find("<!-- five-commands:");
  const auto end = readme.find("<!-- five-commands:end -->");
  if (begin == std::string::npos || end == std::string::npos) return {};
  std::istringstream block(readme.substr(begin, end - begin));
  std::vector<Step> steps;
  bool in_code = false;
  for (std::string line; std::getline(block, line);) {
    if (line.rfind("```", 0) == 0) {
      in_code = !in_code;
      continue;
    }
    if (!in_code) continue;
    if (line.rfind("$ cellmap ", 0) == 0)
      steps.push_back({line.substr(10), {}});
    else if (!steps.empty() && !line.empty())
      steps.back().expected.push_back(line);
  }
  return steps;
}

/// The README's line as a pattern of the whole printed line: "..." matches anything.
std::regex linePattern(const std::string& line) {
  std::string pattern;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line.compare(i, 3, "...") == 0) {
      pattern += ".*";
      i += 2;
    } else if (std::string("\\^$.|?*+()[]{}").find(line[i]) != std::string::npos) {
      pattern += std::string("\\") + line[i];
    } else {
      pattern += line[i];
    }
  }
  return std::regex(pattern);
}

TEST(FiveCommands, TheReadmesCommandsPrintWhatTheReadmeShows) {
  const auto steps = readmeSteps();
  ASSERT_EQ(steps.size(), 5u) << "README.md: the five-commands block is missing or changed";
  const test::TempDir dir;
  fs::create_directory_symlink(test::sourceDir() / "datasets", dir.path() / "datasets");
  // scan.pcd: the default run's cloud, as the README says.
  const auto made = test::cellmapCli("run " + (test::sourceDir() / "config/default.yaml").string() +
                                     " --quiet -o " + (dir.path() / "default").string());
  ASSERT_EQ(made.code, 0) << made.out;
  fs::copy_file(dir.path() / "default" / "cloud.pcd", dir.path() / "scan.pcd");

  std::string printed_all;
  for (const auto& step : steps) {
    SCOPED_TRACE("cellmap " + step.command);
    const auto run =
        test::runCli("cd '" + dir.path().string() + "' && " + CELLMAP_EXE, step.command);
    ASSERT_EQ(run.code, 0) << run.out;
    printed_all += run.out;
    std::istringstream printed(run.out);
    std::string line;
    for (const auto& expected : step.expected) {
      const std::regex pattern = linePattern(expected);
      bool found = false;
      while (!found && std::getline(printed, line)) found = std::regex_match(line, pattern);
      EXPECT_TRUE(found) << "README.md shows the line\n  " << expected << "\nwhich `cellmap "
                         << step.command << "` did not print (in order):\n"
                         << run.out;
      if (!found) break;
    }
  }
  EXPECT_TRUE(fs::exists(dir.path() / "my_scan.png"));

  // The prose after the block states what the commands made: the point spacing init measured
  // (the comment it wrote into the config), and the clearance check printed.
  const test::Doc readme("README.md");
  const std::string config = test::readFile(dir.path() / "my_scan" / "cellmap.yaml");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(config, m, std::regex("about ([0-9.]+) mm between neighbouring")))
      << config;
  readme.expect("from the data's point spacing \\(([0-9.]+) mm: ([0-9.]+) mm voxels\\)",
                std::stod(m[1]));
  ASSERT_TRUE(std::regex_search(config, m, std::regex("resolution: ([0-9.]+) mm"))) << config;
  readme.expect("from the data's point spacing \\(([0-9.]+) mm: ([0-9.]+) mm voxels\\)",
                std::stod(m[1]), 2);
  ASSERT_TRUE(std::regex_search(printed_all, m, std::regex("min clearance ([0-9.]+) mm")));
  readme.expect("every pose reachable and free, ([0-9.]+) mm to spare", std::stod(m[1]));
}

}  // namespace
}  // namespace cellmap
