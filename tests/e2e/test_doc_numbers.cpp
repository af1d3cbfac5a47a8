// The numbers the documents state, where no test run can make them: benchmark results. A speed-up
// the README quotes must be the one its benchmark's RESULTS.md records (the benchmark is the run
// that makes it; times are not asserted in tests). And the reader every "no drift" test uses
// (tests/support/doc_numbers.hpp) reads what the documents write.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "tests/support/doc_numbers.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using test::Doc;

TEST(DocNumbers, ReadsNumbersAsTheDocumentsWriteThem) {
  EXPECT_EQ(test::leadingNumber("357 (53.9 %)"), 357);
  EXPECT_EQ(test::leadingNumber("2 287"), 2287);
  EXPECT_EQ(test::leadingNumber("8 480 903"), 8480903);
  EXPECT_DOUBLE_EQ(test::leadingNumber("210.2 MB"), 210.2);
  EXPECT_DOUBLE_EQ(test::leadingNumber("**11.30**"), 11.30);
  EXPECT_DOUBLE_EQ(test::leadingNumber("\xe2\x88\x92"
                                       "0.194 m"),
                   -0.194);
  EXPECT_DOUBLE_EQ(test::leadingNumber("-3"), -3);
  EXPECT_EQ(test::leadingNumber("1 2"), 1);  // not a thousands group
  EXPECT_THROW((void)test::leadingNumber("none"), std::invalid_argument);
  EXPECT_THROW((void)test::leadingNumber(""), std::invalid_argument);

  EXPECT_DOUBLE_EQ(test::halfLastDigit("8.41"), 0.005);
  EXPECT_DOUBLE_EQ(test::halfLastDigit("341"), 0.5);
  EXPECT_TRUE(test::agrees("19.4", 19.44));
  EXPECT_TRUE(test::agrees("19.4", 19.35));
  EXPECT_FALSE(test::agrees("19.4", 19.46));
  EXPECT_FALSE(test::agrees("102", 103));
  EXPECT_FALSE(test::agrees("x", 1));
}

TEST(DocNumbers, FindsSentencesWrappedAnywhereAndTableRows) {
  const Doc doc("example.md",
                "The map has 8.41 M\nnodes, 2 265 of them kept.\n\n## Table\n\nText.\n\n"
                "| a | b |\n| --- | ---: |\n| x | 1 |\n| y | 2 287 |\n\nAfter.\n\n| z | 3 |\n");
  EXPECT_EQ(doc.numbers("has ([0-9.]+) M nodes, ([0-9 ]+) of"),
            (std::vector<std::string>{"8.41", "2265"}));
  EXPECT_TRUE(doc.numbers("not there ([0-9]+)").empty());
  const auto table = doc.table("## Table");
  ASSERT_EQ(table.size(), 3u);  // header, x, y: the separator left out, the next table not read
  EXPECT_EQ(table[0], (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(doc.row("## Table", "y"), (std::vector<std::string>{"y", "2 287"}));
  EXPECT_TRUE(doc.row("## Table", "z").empty());
  EXPECT_TRUE(doc.row("## No such heading", "x").empty());
  doc.expect("has ([0-9.]+) M nodes", 8.409);
  EXPECT_NONFATAL_FAILURE(doc.expect("has ([0-9.]+) M nodes", 8.5), "example.md states 8.41");
  EXPECT_NONFATAL_FAILURE(doc.expect("no ([0-9]+) longer", 1), "example.md no longer states");
}

/// Every number written in a cell ("13.8x / 16.8x" is 13.8 and 16.8).
std::vector<double> cellNumbers(const std::string& cell) {
  static const std::regex number("[0-9]+(\\.[0-9]+)?");
  std::vector<double> out;
  for (std::sregex_iterator it(cell.begin(), cell.end(), number), end; it != end; ++it)
    out.push_back(std::stod(it->str()));
  return out;
}

/// The smallest and largest number in column `column` (by its header) of the rows of `table`
/// after the header for which `keep` is true.
/// `nth`: which of several columns of that name (0 the first).
template <typename Keep>
std::pair<double, double> columnRange(const std::vector<std::vector<std::string>>& table,
                                      const std::string& column, Keep keep, int nth = 0) {
  if (table.empty()) return {0, 0};
  const auto& header = table.front();
  auto at = std::find(header.begin(), header.end(), column);
  for (int i = 0; i < nth && at != header.end(); ++i) at = std::find(at + 1, header.end(), column);
  EXPECT_NE(at, header.end()) << "no column '" << column << "' (" << nth << ")";
  if (at == header.end()) return {0, 0};
  const auto c = static_cast<std::size_t>(at - header.begin());
  double lo = 1e300, hi = -1e300;
  for (std::size_t r = 1; r < table.size(); ++r) {
    if (c >= table[r].size() || !keep(table[r])) continue;
    for (const double v : cellNumbers(table[r][c])) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  return {lo, hi};
}

/// The doc states `actual[i]` as the pattern's group i + 1, each to its stated digits.
void expectGroups(const Doc& doc, const std::string& pattern,
                  std::initializer_list<double> actual) {
  std::size_t group = 1;
  for (const double v : actual) doc.expect(pattern, v, group++);
}

TEST(DocNumbers, TheReadmesCollisionSpeedUpsAreTheBenchmarksRecord) {
  const Doc readme("README.md");
  const Doc results("tools/bench/collision/RESULTS.md");
  const auto summary = results.table("## Summary (10^4 arm states");
  ASSERT_GE(summary.size(), 4u) << "tools/bench/collision/RESULTS.md: no summary table";
  const auto all = [](const std::vector<std::string>&) { return true; };
  const auto [m1_lo, m1_hi] = columnRange(summary, "ours M1 / FCL full", all);
  const auto [full_lo, full_hi] = columnRange(summary, "ours full / FCL full", all);
  const std::string claim =
      "ours on Multimap 1 answers ([0-9]+)-([0-9]+)x faster than FCL on the full map \\(([0-9]+)-"
      "([0-9]+)x on the full map itself\\)";
  expectGroups(readme, claim, {m1_lo, m1_hi, full_lo, full_hi});
}

TEST(DocNumbers, TheReadmesPlanningSpeedUpsAreThePaperExperimentsTable2) {
  const Doc readme("README.md");
  const Doc experiment("config/paper_experiment.md");
  const auto table2 = experiment.table("Times in s; \"vs full\"");
  ASSERT_GE(table2.size(), 7u) << "config/paper_experiment.md: no Table 2 of the planning times";
  const auto multimaps = [](const std::vector<std::string>& row) {
    return row.size() > 1 && row[1].rfind("Multimap", 0) == 0;
  };
  const auto [connect_lo, connect_hi] = columnRange(table2, "vs full", multimaps, 0);
  const auto [star_lo, star_hi] = columnRange(table2, "vs full", multimaps, 1);
  const std::string claim =
      "load \\+ build \\+ planning take ([0-9.]+)-([0-9.]+)x less time than loading the full map "
      "and planning on it with RRTConnect \\(([0-9.]+)-([0-9.]+)x with RRT\\*";
  expectGroups(readme, claim, {connect_lo, connect_hi, star_lo, star_hi});
}

// README's fuzzing table: each target's longest campaign is one tools/fuzz/RESULTS.md records,
// with that many seconds, and no target is left out of either.
TEST(DocNumbers, TheReadmesFuzzCampaignsAreRecordedInTheFuzzResults) {
  const Doc readme("README.md");
  const auto table = readme.table("holds every campaign. The longest campaign of");
  ASSERT_GE(table.size(), 20u) << "README.md: no table of fuzz campaigns";
  const std::string results = test::readFile(test::sourceDir() / "tools/fuzz/RESULTS.md");
  std::set<std::string> targets;
  for (std::size_t r = 1; r < table.size(); ++r) {
    ASSERT_GE(table[r].size(), 4u);
    const std::string& target = table[r][0];
    targets.insert(target);
    const double seconds = test::leadingNumber(table[r][2]);
    // A row of a campaign table: "| target | seconds |" or "| target (first) | seconds |".
    const std::regex row("\\| " + target + "( \\([a-z ]+\\))? \\| ([0-9]+) \\|");
    double longest = 0;
    for (std::sregex_iterator it(results.begin(), results.end(), row), end; it != end; ++it)
      longest = std::max(longest, std::stod((*it)[2]));
    EXPECT_EQ(longest, seconds) << "README.md says the longest campaign of " << target << " ran "
                                << seconds << " s; tools/fuzz/RESULTS.md records " << longest;
  }
  // Every target tools/fuzz builds is in the table.
  const std::string cmake = test::readFile(test::sourceDir() / "tools/fuzz/CMakeLists.txt");
  const std::regex target("cellmap_fuzz_target\\(([a-z_]+)");
  for (std::sregex_iterator it(cmake.begin(), cmake.end(), target), end; it != end; ++it)
    if ((*it)[1] != "name") {  // the function's own definition
      EXPECT_EQ(targets.count((*it)[1]), 1u) << "README.md's fuzz table lacks " << (*it)[1];
    }
}

// README's `cellmap check` speed-ups are bench_check's recorded ones
// (tools/bench/check/RESULTS.md): on the full map FCL there / the command, on Multimap 1 FCL on the
// full map / the command.
TEST(DocNumbers, TheReadmesCheckSpeedUpsAreTheBenchmarksRecord) {
  const Doc readme("README.md");
  const Doc results("tools/bench/check/RESULTS.md");
  const auto table = results.table("## Environment collision only");
  ASSERT_GE(table.size(), 7u) << "tools/bench/check/RESULTS.md: no table of --query collision";
  const auto ratio = [&](const std::string& robot, const std::string& map,
                         const std::string& column) {
    const auto& header = table.front();
    const auto c =
        static_cast<std::size_t>(std::find(header.begin(), header.end(), column) - header.begin());
    for (std::size_t r = 1; r < table.size(); ++r)
      if (table[r].size() > c && table[r][0] == robot && table[r][1] == map)
        return test::leadingNumber(table[r][c]);
    ADD_FAILURE() << "tools/bench/check/RESULTS.md: no row " << robot << " " << map << " with "
                  << column;
    return 0.0;
  };
  const std::string claim =
      "it is ([0-9.]+)x \\(KUKA KR 16-2\\) and ([0-9.]+)x \\(ABB IRB 2400\\) faster on the "
      "default map \\(cellmap_arm ([0-9.]+)x\\), and on its Multimap 1 ([0-9.]+)x and ([0-9.]+)x "
      "faster than FCL on the full map \\(cellmap_arm ([0-9.]+)x\\)";
  const std::string same = "FCL / check, same map", full = "FCL on full / check";
  expectGroups(readme, claim,
               {ratio("KUKA KR 16-2", "full", same), ratio("ABB IRB 2400", "full", same),
                ratio("cellmap_arm", "full", same), ratio("KUKA KR 16-2", "M1", full),
                ratio("ABB IRB 2400", "M1", full), ratio("cellmap_arm", "M1", full)});
}

}  // namespace
}  // namespace cellmap
