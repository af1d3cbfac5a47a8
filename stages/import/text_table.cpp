#include "stages/import/text_table.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>

#include "pipeline/io/file_bytes.hpp"

namespace cellmap::import {

namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string trimmed(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && isBlank(s[b])) ++b;
  while (e > b && isBlank(s[e - 1])) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> cellsOf(std::string_view line, char separator) {
  std::vector<std::string> cells;
  if (separator == ' ') {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (isBlank(line[i]) || line[i] == ',')) ++i;
      const std::size_t begin = i;
      while (i < line.size() && !isBlank(line[i]) && line[i] != ',') ++i;
      if (i > begin) cells.emplace_back(line.substr(begin, i - begin));
    }
    return cells;
  }
  for (std::size_t begin = 0;;) {
    const std::size_t end = line.find(separator, begin);
    cells.push_back(trimmed(line.substr(begin, end == std::string_view::npos ? end : end - begin)));
    if (end == std::string_view::npos) return cells;
    begin = end + 1;
  }
}

}  // namespace

bool parseNumber(std::string_view text, double& value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(value);
}

bool parseInteger(std::string_view text, std::int64_t& value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

std::string lowerCase(std::string text) {
  for (auto& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

TextTable::TextTable(const std::filesystem::path& path, Separator separator, bool hash_comments)
    : file_(path.string()) {
  // Bounded before it is read: a row costs its cells' strings, several times its bytes.
  const std::string text = io::readFileBytes(path, "text file", kMaxTextBytes);
  char sep = separator == Separator::Comma ? ',' : ' ';
  bool detect = separator == Separator::Detect;
  std::size_t begin = 0;
  for (int number = 1; begin < text.size(); ++number) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    std::string_view view(text.data() + begin, end - begin);
    begin = end + 1;
    if (number == 1 && view.substr(0, 3) == "\xEF\xBB\xBF") view.remove_prefix(3);  // UTF-8 BOM
    if (hash_comments) view = view.substr(0, view.find('#'));
    for (const char c : view)
      if (c == '\0' || (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r'))
        throw InputError("holds a control character (byte " +
                             std::to_string(static_cast<unsigned char>(c)) +
                             "): expected a text file",
                         Location{file_, number, {}});
    if (trimmed(view).empty()) continue;
    if (detect) {
      sep = ',';
      for (const char candidate : {',', ';', '\t'})
        if (view.find(candidate) != std::string_view::npos) {
          sep = candidate;
          break;
        }
      detect = false;
    }
    rows_.push_back({number, cellsOf(view, sep)});
  }
  if (rows_.empty()) throw InputError("the file holds no data", Location{file_, {}, {}});
}

void checkYamlText(const std::filesystem::path& path, const char* what) {
  const std::string text = io::readFileBytes(path, what, kMaxCalibrationBytes);
  int line = 1, depth = 0;
  std::size_t column = 0;
  bool indent = true;
  char quote = 0;
  for (const char c : text) {
    const Location at{path.string(), line, {}};
    if (c == '\n') {
      ++line;
      column = 0;
      indent = true;
      quote = 0;
      continue;
    }
    if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r')
      throw InputError("holds a control character (byte " +
                           std::to_string(static_cast<unsigned char>(c)) + "): expected a " + what +
                           " (YAML text)",
                       at);
    if (indent && c == ' ' && ++column > 64)
      throw InputError(std::string("indented more than 64 columns: not a ") + what, at);
    if (c != ' ') indent = false;
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if ((c == '[' || c == '{') && ++depth > 16) {
      throw InputError(std::string("nests lists deeper than 16 levels: not a ") + what, at);
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
    }
  }
}

void TextTable::failCell(const TextRow& row, std::size_t column, const std::string& what,
                         const std::string& column_name) const {
  std::string where = "column " + std::to_string(column + 1);
  if (!column_name.empty()) where += " (" + column_name + ")";
  if (column >= row.cells.size())
    throw InputError("expected " + what + " in " + where + ", but the row has only " +
                         std::to_string(row.cells.size()) + " cells",
                     at(row));
  throw InputError("expected " + what + " in " + where + ", got '" + row.cells[column] + "'",
                   at(row));
}

double TextTable::number(const TextRow& row, std::size_t column,
                         const std::string& column_name) const {
  double v = 0.0;
  if (column >= row.cells.size() || !parseNumber(row.cells[column], v))
    failCell(row, column, "a finite number", column_name);
  return v;
}

std::int64_t TextTable::integer(const TextRow& row, std::size_t column,
                                const std::string& column_name) const {
  std::int64_t v = 0;
  if (column >= row.cells.size() || !parseInteger(row.cells[column], v))
    failCell(row, column, "an integer", column_name);
  return v;
}

}  // namespace cellmap::import
