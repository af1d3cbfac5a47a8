#include "tests/bad_input/catalogue.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "tests/support/cli_run.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::test {
namespace {

namespace fs = std::filesystem;

std::vector<std::pair<std::string, std::function<std::vector<BadInput>()>>>& registry() {
  static std::vector<std::pair<std::string, std::function<std::vector<BadInput>()>>> r;
  return r;
}

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

/// Every file under `dir`: relative path -> bytes (folders as "<path>/" -> "").
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).generic_string();
    if (e.is_directory())
      out[rel + "/"] = "";
    else
      out[rel] = readFile(e.path());
  }
  return out;
}

class BadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputTest, IsRefusedClearlyAndWritesNothing) {
  const BadInput& c = GetParam();
  const TempDir tmp;
  const fs::path dir = tmp.path();
  for (const auto& [name, bytes] : c.files) {
    fs::create_directories((dir / name).parent_path());
    std::ofstream(dir / name, std::ios::binary) << bytes;
  }
  const auto before = snapshot(dir);
  std::string args = replaceAll(c.args, "{dir}", dir.string());
  args = replaceAll(args, "{src}", sourceDir().string());
  args = replaceAll(args, "{cellmap}", CELLMAP_EXE);
  const CliRun r = runCli("cd '" + dir.string() + "' && " CELLMAP_EXE, args);
  SCOPED_TRACE("cellmap " + args + "\n" + r.out);

  EXPECT_EQ(r.code, c.exit_code) << "the exit code (-1: killed by a signal)";
  for (const char* never : {"internal error", "terminate called", "Sanitizer", "Segmentation",
                            "Aborted", "bad_alloc", "std::", "what():", "vector::", "basic_string"})
    EXPECT_EQ(r.out.find(never), std::string::npos) << "the output shows '" << never << "'";
  std::vector<std::string> errors;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("error", 0) == 0) errors.push_back(line);
  ASSERT_EQ(errors.size(), 1u) << "exactly one error line";
  for (const auto& e : c.expect)
    EXPECT_NE(errors[0].find(replaceAll(e, "{dir}", dir.string())), std::string::npos)
        << "the error line does not name '" << e << "'";

  auto after = snapshot(dir);
  // The lock file beside an output folder (.<folder>.lock) is never deleted, by design: a run
  // that took the lock leaves it behind, empty of meaning once the run has ended.
  for (auto it = after.begin(); it != after.end();) {
    const std::string base = fs::path(it->first).filename().string();
    const bool lock = !before.count(it->first) && base.size() > 6 && base[0] == '.' &&
                      base.compare(base.size() - 5, 5, ".lock") == 0;
    it = lock ? after.erase(it) : std::next(it);
  }
  for (const auto& allowed : c.may_write) {
    after.erase(allowed);
    after.erase(allowed + "/");
    if (before.count(allowed)) after[allowed] = before.at(allowed);
    if (before.count(allowed + "/")) after[allowed + "/"] = "";
  }
  for (const auto& [name, bytes] : after) {
    const auto it = before.find(name);
    if (it == before.end())
      ADD_FAILURE() << "wrote " << name;
    else if (it->second != bytes)
      ADD_FAILURE() << "changed " << name;
  }
  for (const auto& [name, bytes] : before)
    if (!after.count(name)) ADD_FAILURE() << "removed " << name;
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInputTest, ::testing::ValuesIn(allBadInputs()),
                         [](const ::testing::TestParamInfo<BadInput>& info) {
                           return info.param.name;
                         });

TEST(BadInputCatalogue, HasUniqueCasesInEveryArea) {
  const auto all = allBadInputs();
  std::set<std::string> names;
  for (const auto& c : all) EXPECT_TRUE(names.insert(c.name).second) << "twice: " << c.name;
  for (const auto& [area, cases] : registry()) EXPECT_FALSE(cases().empty()) << area;
  // Issue 13: one case per class, reader and command, at least 150 in all.
  EXPECT_GE(all.size(), 150u);
  // The README counts them as they are.
  const Doc readme("README.md");
  readme.expect("`tests/bad_input/` \\(([0-9]+) cases in ([0-9]+) areas",
                static_cast<double>(all.size()));
  readme.expect("`tests/bad_input/` \\(([0-9]+) cases in ([0-9]+) areas",
                static_cast<double>(registry().size()), 2);
}

}  // namespace

bool registerBadInputs(const std::string& area, std::function<std::vector<BadInput>()> cases) {
  registry().emplace_back(area, std::move(cases));
  return true;
}

std::vector<BadInput> allBadInputs() {
  std::vector<BadInput> all;
  for (const auto& [area, cases] : registry())
    for (BadInput c : cases()) {
      c.name = area + "_" + c.name;
      all.push_back(std::move(c));
    }
  return all;
}

}  // namespace cellmap::test
