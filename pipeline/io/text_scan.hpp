#pragma once
/// Strict reading of the text formats cellmap parses itself (ASCII PLY, ASCII STL, OBJ): numbers
/// that must be numbers to the last character, and a cursor over whitespace-separated tokens that
/// knows the line it is on, so that every refusal names file:line.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "pipeline/core/error.hpp"

namespace cellmap::io {

/// The whole token as a number (decimal or exponent notation, nan and inf included; a leading
/// '+' allowed); nullopt if any character is left over.
[[nodiscard]] std::optional<double> parseNumber(std::string_view token);

/// The whole token as a decimal integer (a leading '+' allowed); nullopt if it is not one or does
/// not fit in 64 bits.
[[nodiscard]] std::optional<std::int64_t> parseInteger(std::string_view token);

/// The token quoted and cut to a readable length, for messages: 'abc', or 'abcdefgh...'.
[[nodiscard]] std::string quoted(std::string_view token);

/// Whitespace-separated tokens of a text, with the 1-based line of each.
class TextCursor {
 public:
  /// `text` starts on line `first_line` of `file` (the name messages give).
  TextCursor(std::string_view text, std::string file, int first_line = 1)
      : text_(text), file_(std::move(file)), line_(first_line), token_line_(first_line) {}

  /// Skips whitespace; true if nothing but whitespace is left.
  [[nodiscard]] bool atEnd();
  /// The next token (empty at the end); line() is then the line it is on.
  [[nodiscard]] std::string_view next();
  /// The rest of the current line after the last token (a name that may hold spaces), without
  /// its line break; the cursor moves to the next line.
  std::string_view restOfLine();
  /// Bytes not yet read (whitespace included).
  [[nodiscard]] std::size_t remaining() const { return text_.size() - pos_; }

  /// The line of the last token read.
  [[nodiscard]] int line() const { return token_line_; }
  [[nodiscard]] const std::string& file() const { return file_; }
  /// An InputError naming file:line of the last token read.
  [[nodiscard]] InputError error(const std::string& message) const {
    return InputError(message, Location{file_, token_line_, {}});
  }

  /// The next token as a number, or an error saying what `what` was expected.
  [[nodiscard]] double number(const char* what);
  /// The next token as an integer, or an error saying what `what` was expected.
  [[nodiscard]] std::int64_t integer(const char* what);
  /// The next token, which must be `keyword` (ASCII case-insensitive).
  void expect(std::string_view keyword);

 private:
  std::string_view text_;
  std::string file_;
  std::size_t pos_ = 0;
  int line_;
  int token_line_;
};

/// ASCII case-insensitive equality.
[[nodiscard]] bool equalsIgnoreCase(std::string_view a, std::string_view b);

}  // namespace cellmap::io
