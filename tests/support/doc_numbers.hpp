#pragma once
/// The numbers a document of the source tree states, found where the run that makes them can
/// compare: a test reads the sentence or table cell from the document itself, so a document and
/// the run it describes cannot drift apart silently (issue 14, "no drift").
#include <string>
#include <vector>

namespace cellmap::test {

/// A Markdown file of the source tree (README.md, config/paper_experiment.md, ...).
class Doc {
 public:
  /// `relative`: the file's path inside the source folder.
  explicit Doc(std::string relative);
  /// A document given as text (`name` for messages).
  Doc(std::string name, std::string text);

  [[nodiscard]] const std::string& name() const { return name_; }

  /// The groups of the first match of `pattern` in the text with every run of whitespace made one
  /// space (so a sentence may be wrapped anywhere), each with its spaces removed (thousands
  /// separators: "2 287" is "2287"). Empty when the document no longer states it.
  [[nodiscard]] std::vector<std::string> numbers(const std::string& pattern) const;

  /// The rows of the first Markdown table after the first line that contains `heading`, the
  /// header first, the |---| line left out; each row's cells trimmed. Empty if there is none.
  [[nodiscard]] std::vector<std::vector<std::string>> table(const std::string& heading) const;

  /// The cells of the row of that table whose first cell is `first`; empty if there is none.
  [[nodiscard]] std::vector<std::string> row(const std::string& heading,
                                             const std::string& first) const;

  /// The number `pattern`'s group `group` states agrees with `actual` to the digits it states
  /// ("8.41" within 0.005, "19.4" within 0.05); a failure names the document and the pattern.
  void expect(const std::string& pattern, double actual, std::size_t group = 1) const;

 private:
  std::string name_;
  std::string text_;  ///< as written
  std::string flat_;  ///< every run of whitespace one space
};

/// The leading number of a table cell or stated number: "357 (53.9 %)" is 357, "210.2 MB"
/// 210.2, "2 287" 2287, "**11.30**" 11.30. Throws std::invalid_argument if the cell has none.
[[nodiscard]] double leadingNumber(const std::string& cell);

/// Half a unit of the last digit `number` writes: "8.41" 0.005, "19.4" 0.05, "341" 0.5.
[[nodiscard]] double halfLastDigit(const std::string& number);

/// `stated` (a number as a document writes it) agrees with `actual` to its last digit.
[[nodiscard]] bool agrees(const std::string& stated, double actual);

}  // namespace cellmap::test
