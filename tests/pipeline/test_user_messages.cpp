// No internal names in what a user reads: every string literal in the code that builds messages
// (stages, pipeline, the command line, render, the simulator) is free of C++ qualified names
// (`ProcessPath::transformed`, `pcl::VoxelGrid`), of references to the project's issues, and of
// work notes. The literals are read from the sources, so a new message is checked as it lands.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;

TEST(UserMessages, NameNoInternals) {
  const std::regex literal(R"re("((?:[^"\\\n]|\\.)*)")re");
  const std::regex internal(R"re(\b[A-Za-z_]\w*::[A-Za-z_]\w*|\bissue\b|\bTODO\b|\bFIXME\b)re");
  std::size_t files = 0, literals = 0;
  std::vector<std::string> found;
  for (const char* dir : {"stages", "pipeline", "tools/cellmap", "tools/render", "tools/simulator"})
    for (const auto& e : fs::recursive_directory_iterator(test::sourceDir() / dir)) {
      if (e.path().extension() != ".cpp") continue;
      ++files;
      std::ifstream in(e.path());
      std::string line;
      for (int n = 1; std::getline(in, line); ++n) {
        const auto first = line.find_first_not_of(' ');
        if (first == std::string::npos || line.compare(first, 2, "//") == 0 ||
            line.compare(first, 8, "#include") == 0)
          continue;
        for (std::sregex_iterator m(line.begin(), line.end(), literal), end; m != end; ++m) {
          ++literals;
          const std::string text = (*m)[1];
          if (std::regex_search(text, internal))
            found.push_back(fs::relative(e.path(), test::sourceDir()).string() + ":" +
                            std::to_string(n) + ": \"" + text + "\"");
        }
      }
    }
  EXPECT_GT(files, 80u);
  EXPECT_GT(literals, 3000u);
  for (const auto& f : found) ADD_FAILURE() << f;
  std::cout << literals << " string literals in " << files << " files read\n";
}

}  // namespace
}  // namespace cellmap
