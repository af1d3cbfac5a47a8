#include "pipeline/io/text_scan.hpp"

#include <cctype>
#include <charconv>

namespace cellmap::io {

namespace {

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

std::string_view withoutPlus(std::string_view token) {
  // from_chars takes no '+'; a second sign after it ("+-1") stays and is refused.
  if (token.size() > 1 && token[0] == '+' && token[1] != '-' && token[1] != '+')
    token.remove_prefix(1);
  return token;
}

}  // namespace

std::optional<double> parseNumber(std::string_view token) {
  token = withoutPlus(token);
  if (token.empty()) return std::nullopt;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  // Out of range: a magnitude beyond double ("1e999") is not a coordinate, a tiny one is 0.
  if (ec == std::errc::result_out_of_range) {
    if (end != token.data() + token.size()) return std::nullopt;
    const auto e = token.find_first_of("eE");
    if (e != std::string_view::npos && e + 1 < token.size() && token[e + 1] == '-') return 0.0;
    return std::nullopt;
  }
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::optional<std::int64_t> parseInteger(std::string_view token) {
  token = withoutPlus(token);
  if (token.empty()) return std::nullopt;
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::string quoted(std::string_view token) {
  constexpr std::size_t kShown = 24;
  std::string out = "'";
  for (const char c : token.substr(0, kShown))
    out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (token.size() > kShown) out += "...";
  return out + "'";
}

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

bool TextCursor::atEnd() {
  while (pos_ < text_.size() && isSpace(text_[pos_])) {
    if (text_[pos_] == '\n') ++line_;
    ++pos_;
  }
  return pos_ == text_.size();
}

std::string_view TextCursor::next() {
  (void)atEnd();
  token_line_ = line_;
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !isSpace(text_[pos_])) ++pos_;
  return text_.substr(start, pos_ - start);
}

std::string_view TextCursor::restOfLine() {
  const std::size_t start = pos_;
  while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  std::string_view rest = text_.substr(start, pos_ - start);
  if (pos_ < text_.size()) {
    ++pos_;
    ++line_;
  }
  if (!rest.empty() && rest.back() == '\r') rest.remove_suffix(1);
  return rest;
}

double TextCursor::number(const char* what) {
  const std::string_view token = next();
  if (token.empty()) throw error(std::string("expected ") + what + ", got the end of the file");
  const auto value = parseNumber(token);
  if (!value) throw error(std::string("expected ") + what + ", got " + quoted(token));
  return *value;
}

std::int64_t TextCursor::integer(const char* what) {
  const std::string_view token = next();
  if (token.empty()) throw error(std::string("expected ") + what + ", got the end of the file");
  const auto value = parseInteger(token);
  if (!value) throw error(std::string("expected ") + what + ", got " + quoted(token));
  return *value;
}

void TextCursor::expect(std::string_view keyword) {
  const std::string_view token = next();
  if (!equalsIgnoreCase(token, keyword))
    throw error("expected '" + std::string(keyword) + "', got " +
                (token.empty() ? std::string("the end of the file") : quoted(token)));
}

}  // namespace cellmap::io
