#include "tests/support/doc_numbers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "tests/support/test_support.hpp"

namespace cellmap::test {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

/// The leading number of `s` with its markup (`**`, spaces between digit groups) removed, as
/// written ("2 287" -> "2287"); empty if `s` does not start with one.
std::string numberText(const std::string& s) {
  std::string out;
  std::size_t i = 0;
  while (i < s.size() && (s[i] == '*' || s[i] == ' ' || s[i] == '~')) ++i;
  if (s.compare(i, 1, "-") == 0) {
    out += '-';
    i += 1;
  } else if (s.compare(i, 3, "\xe2\x88\x92") == 0) {  // U+2212, the minus sign
    out += '-';
    i += 3;
  }
  bool seen_dot = false;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    if (std::isdigit(static_cast<unsigned char>(c))) {
      out += c;
    } else if (c == '.' && !seen_dot && i + 1 < s.size() &&
               std::isdigit(static_cast<unsigned char>(s[i + 1]))) {
      seen_dot = true;
      out += c;
    } else if (c == ' ' && !seen_dot && i + 3 < s.size() && !out.empty() &&
               std::isdigit(static_cast<unsigned char>(s[i + 1])) &&
               std::isdigit(static_cast<unsigned char>(s[i + 2])) &&
               std::isdigit(static_cast<unsigned char>(s[i + 3])) &&
               (i + 4 >= s.size() || !std::isdigit(static_cast<unsigned char>(s[i + 4])))) {
      continue;  // a thousands separator: "2 287"
    } else {
      break;
    }
  }
  if (out.empty() || out == "-") return "";
  return out;
}

}  // namespace

Doc::Doc(std::string relative) : Doc(relative, readFile(sourceDir() / relative)) {}

Doc::Doc(std::string name, std::string text) : name_(std::move(name)), text_(std::move(text)) {
  static const std::regex spaces("\\s+");
  flat_ = std::regex_replace(text_, spaces, " ");
}

std::vector<std::string> Doc::numbers(const std::string& pattern) const {
  std::smatch m;
  if (!std::regex_search(flat_, m, std::regex(pattern))) return {};
  std::vector<std::string> out;
  for (std::size_t g = 1; g < m.size(); ++g) {
    std::string n = m[g];
    n.erase(std::remove(n.begin(), n.end(), ' '), n.end());
    out.push_back(n);
  }
  return out;
}

std::vector<std::vector<std::string>> Doc::table(const std::string& heading) const {
  std::istringstream in(text_);
  std::string line;
  bool after_heading = false;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    if (!after_heading) {
      after_heading = line.find(heading) != std::string::npos;
      continue;
    }
    const std::string t = trim(line);
    if (t.empty() || t.front() != '|') {
      if (!rows.empty()) break;  // the table ended
      continue;
    }
    std::vector<std::string> cells;
    std::size_t start = 1;
    for (std::size_t bar = t.find('|', start); bar != std::string::npos; bar = t.find('|', start)) {
      cells.push_back(trim(t.substr(start, bar - start)));
      start = bar + 1;
    }
    const bool separator = !cells.empty() && cells.front().find("---") != std::string::npos;
    if (!separator) rows.push_back(std::move(cells));
  }
  return rows;
}

std::vector<std::string> Doc::row(const std::string& heading, const std::string& first) const {
  for (auto& cells : table(heading))
    if (!cells.empty() && cells.front() == first) return cells;
  return {};
}

void Doc::expect(const std::string& pattern, double actual, std::size_t group) const {
  const auto n = numbers(pattern);
  if (n.size() < group || n[group - 1].empty()) {
    ADD_FAILURE() << name_ << " no longer states /" << pattern << "/ (group " << group << ")";
    return;
  }
  EXPECT_TRUE(agrees(n[group - 1], actual))
      << name_ << " states " << n[group - 1] << " for /" << pattern << "/; the run made " << actual;
}

double leadingNumber(const std::string& cell) {
  const std::string n = numberText(cell);
  if (n.empty()) throw std::invalid_argument("no number in the cell '" + cell + "'");
  return std::stod(n);
}

double halfLastDigit(const std::string& number) {
  const std::string n = numberText(number);
  const auto dot = n.find('.');
  if (dot == std::string::npos) return 0.5;
  return 0.5 * std::pow(10.0, -static_cast<double>(n.size() - dot - 1));
}

bool agrees(const std::string& stated, double actual) {
  const std::string n = numberText(stated);
  if (n.empty()) return false;
  return std::abs(std::stod(n) - actual) <= halfLastDigit(n) * (1 + 1e-9) + 1e-12;
}

}  // namespace cellmap::test
