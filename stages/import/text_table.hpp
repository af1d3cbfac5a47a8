#pragma once
/// Reading the vendors' text exports (CSV dumps, pose logs) cell by cell, so every complaint names
/// the file, the line and what was expected there.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/core/error.hpp"

namespace cellmap::import {

/// One non-blank line of a text file, split into cells.
struct TextRow {
  int line = 0;                    ///< 1-based line number in the file
  std::vector<std::string> cells;  ///< trimmed cells
};

/// How cells are separated.
enum class Separator {
  Whitespace,  ///< runs of spaces and tabs (and commas): pose logs
  Detect,      ///< the first of ',', ';', '\t' that the first row contains; CSV dumps
  Comma,
};

/// The largest text file (CSV dump, pose log) the importers read: 256 MB.
inline constexpr std::uintmax_t kMaxTextBytes = std::uintmax_t{256} << 20;

/// A whole text file as rows: blank lines and `#` comments (when `hash_comments`) are skipped.
/// Throws InputError naming the file if it cannot be read, is larger than kMaxTextBytes, holds a
/// control character (naming the line) or holds no row.
class TextTable {
 public:
  TextTable(const std::filesystem::path& path, Separator separator, bool hash_comments);

  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] const std::vector<TextRow>& rows() const { return rows_; }

  [[nodiscard]] Location at(const TextRow& row) const { return Location{file_, row.line, {}}; }
  /// "expected <what> in column <c> ('<name>'), got '<cell>'" at that row.
  [[noreturn]] void failCell(const TextRow& row, std::size_t column, const std::string& what,
                             const std::string& column_name = {}) const;

  /// The cell as a finite number, or failCell().
  [[nodiscard]] double number(const TextRow& row, std::size_t column,
                              const std::string& column_name = {}) const;
  /// The cell as an integer, or failCell().
  [[nodiscard]] std::int64_t integer(const TextRow& row, std::size_t column,
                                     const std::string& column_name = {}) const;

 private:
  std::string file_;
  std::vector<TextRow> rows_;
};

/// The largest calibration file (camera, laser plane, hand-eye YAML) read: 1 MB.
inline constexpr std::uintmax_t kMaxCalibrationBytes = std::uintmax_t{1} << 20;

/// Checks a small YAML file before yaml-cpp parses it (yaml-cpp recurses per nesting level and
/// has no size limit): at most kMaxCalibrationBytes, no control character, flow brackets nested
/// at most 16 deep and lines indented at most 64 columns. Throws InputError naming the file (and
/// line); `what` names the kind of file ("camera file").
void checkYamlText(const std::filesystem::path& path, const char* what);

/// A finite number, with an optional leading '+'; false for anything else.
[[nodiscard]] bool parseNumber(std::string_view text, double& value);
/// An integer, with an optional leading '+'; false for anything else.
[[nodiscard]] bool parseInteger(std::string_view text, std::int64_t& value);
/// Lower case ASCII.
[[nodiscard]] std::string lowerCase(std::string text);

}  // namespace cellmap::import
