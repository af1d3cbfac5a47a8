#include "pipeline/io/pcd.hpp"

#include <lzf.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <type_traits>

#include "pipeline/core/error.hpp"

namespace cellmap::io {
namespace fs = std::filesystem;

namespace {

/// No PCD header line is this long; a longer one is not a header (and is not read into memory).
constexpr std::size_t kMaxHeaderLine = 64 * 1024;
/// A header is a few hundred bytes; this much without a DATA line is not a PCD.
constexpr std::uint64_t kMaxHeaderBytes = 1024 * 1024;
/// LZF writes at least one byte for every 88 it decompresses to (its longest back reference: 3
/// bytes for 264), and the first must be a literal: a block of C bytes holds at most 88 C.
constexpr std::uint64_t kLzfMaxExpansion = 88;

const char* const kKeywords[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                 "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};

[[noreturn]] void fail(const std::string& file, std::optional<int> line, const std::string& key,
                       const std::string& message) {
  throw InputError(message, Location{file, line, key});
}

/// Text from the file, safe to show in a one-line message.
std::string shown(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out;
  for (const char c : s.substr(0, kMax)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (s.size() > kMax) out += "...";
  return out;
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// Splits at whitespace; the views point into `line`.
void tokenize(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !isSpace(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

bool checkedMul(std::uint64_t a, std::uint64_t b, std::uint64_t& out) {
  return !__builtin_mul_overflow(a, b, &out);
}

/// A decimal integer of type T, nothing else (a leading '+' allowed).
template <typename T>
bool parseInteger(std::string_view s, T& value) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.front() == '+' || (std::is_unsigned_v<T> && s.front() == '-')) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

/// A decimal floating-point number, nan or inf; one that underflows the type becomes its
/// nearest value (0 or a subnormal), one that overflows it is refused.
template <typename T>
bool parseFloat(std::string_view s, T& value) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.front() == '+') return false;
  const char* const end = s.data() + s.size();
  const auto [p, ec] = std::from_chars(s.data(), end, value);
  if (ec == std::errc() && p == end) return true;
  if (ec != std::errc::result_out_of_range || p != end) return false;
  long double wide = 0;
  const auto [p2, ec2] = std::from_chars(s.data(), end, wide);
  if (ec2 != std::errc() || p2 != end || !std::isfinite(wide) ||
      std::fabs(wide) > static_cast<long double>(std::numeric_limits<T>::max()))
    return false;
  value = static_cast<T>(wide);
  return true;
}

template <typename T>
bool parseValue(std::string_view token, std::uint8_t* out) {
  T v{};
  bool ok = false;
  if constexpr (std::is_floating_point_v<T>)
    ok = parseFloat(token, v);
  else
    ok = parseInteger(token, v);
  if (ok) std::memcpy(out, &v, sizeof v);
  return ok;
}

/// Parses one ascii value of the type into its bytes.
bool parseAs(PcdType type, std::string_view token, std::uint8_t* out) {
  switch (type) {
    case PcdType::Bool: {
      if (token != "0" && token != "1") return false;
      *out = token == "1" ? 1 : 0;
      return true;
    }
    case PcdType::Int8:
      return parseValue<std::int8_t>(token, out);
    case PcdType::UInt8:
      return parseValue<std::uint8_t>(token, out);
    case PcdType::Int16:
      return parseValue<std::int16_t>(token, out);
    case PcdType::UInt16:
      return parseValue<std::uint16_t>(token, out);
    case PcdType::Int32:
      return parseValue<std::int32_t>(token, out);
    case PcdType::UInt32:
      return parseValue<std::uint32_t>(token, out);
    case PcdType::Int64:
      return parseValue<std::int64_t>(token, out);
    case PcdType::UInt64:
      return parseValue<std::uint64_t>(token, out);
    case PcdType::Float32:
      return parseValue<float>(token, out);
    case PcdType::Float64:
      return parseValue<double>(token, out);
  }
  return false;
}

std::optional<PcdType> typeOf(char letter, unsigned size) {
  switch (std::toupper(static_cast<unsigned char>(letter))) {
    case 'B':
      if (size == 1) return PcdType::Bool;
      break;
    case 'I':
      if (size == 1) return PcdType::Int8;
      if (size == 2) return PcdType::Int16;
      if (size == 4) return PcdType::Int32;
      if (size == 8) return PcdType::Int64;
      break;
    case 'U':
      if (size == 1) return PcdType::UInt8;
      if (size == 2) return PcdType::UInt16;
      if (size == 4) return PcdType::UInt32;
      if (size == 8) return PcdType::UInt64;
      break;
    case 'F':
      if (size == 4) return PcdType::Float32;
      if (size == 8) return PcdType::Float64;
      break;
    default:
      break;
  }
  return std::nullopt;
}

std::uint32_t littleEndian32(const unsigned char* b) {
  return static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
         (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
}

std::string fieldNames(const PcdHeader& h) {
  std::string names;
  for (const auto& f : h.fields)
    if (!f.padding()) names += (names.empty() ? "" : " ") + f.name;
  return names;
}

/// One header line: its number and the values after the keyword.
struct HeaderLine {
  int line = 0;
  std::vector<std::string> values;
};

/// The checked header of an open file, which is left at the first byte of the data.
PcdHeader parseHeader(std::istream& in, const std::string& file, std::uint64_t file_size) {
  std::map<std::string, HeaderLine> seen;
  std::uint64_t offset = 0;
  int line_no = 0;
  std::string line;
  std::vector<std::string_view> tok;
  while (!seen.count("DATA")) {
    line.clear();
    bool newline = false;
    for (int c = in.get(); c != std::char_traits<char>::eof(); c = in.get()) {
      ++offset;
      if (c == '\n') {
        newline = true;
        break;
      }
      line.push_back(static_cast<char>(c));
      if (line.size() > kMaxHeaderLine)
        fail(file, line_no + 1, {},
             "a header line longer than " + std::to_string(kMaxHeaderLine) +
                 " bytes: not a PCD file");
    }
    if (!newline && line.empty()) {
      if (file_size == 0)
        fail(file, std::nullopt, {},
             "empty file: a PCD file starts with its header (VERSION, FIELDS, SIZE, TYPE, COUNT, "
             "WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA)");
      fail(file, std::nullopt, "DATA",
           "the header ends without a DATA line (ascii, binary or binary_compressed)");
    }
    ++line_no;
    if (offset > kMaxHeaderBytes)
      fail(file, line_no, {},
           "no DATA line in the first " + std::to_string(kMaxHeaderBytes) +
               " bytes: not a PCD header");
    tokenize(line, tok);
    if (tok.empty() || tok.front().front() == '#') continue;
    std::string keyword(tok.front());
    if (keyword == "COLUMNS") keyword = "FIELDS";  // PCD v0.5
    if (std::find(std::begin(kKeywords), std::end(kKeywords), keyword) == std::end(kKeywords))
      fail(file, line_no, {},
           "'" + shown(keyword) +
               "' is not a PCD header line (expected VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, "
               "HEIGHT, VIEWPOINT, POINTS or DATA)");
    if (const auto it = seen.find(keyword); it != seen.end())
      fail(file, line_no, keyword,
           "appears twice in the header (first on line " + std::to_string(it->second.line) + ")");
    HeaderLine& entry = seen[keyword];
    entry.line = line_no;
    for (std::size_t i = 1; i < tok.size(); ++i) entry.values.emplace_back(tok[i]);
  }

  PcdHeader h;
  h.file = file;
  h.file_size = file_size;
  h.data_offset = offset;
  h.data_line = line_no;
  const auto required = [&](const char* key) -> const HeaderLine& {
    const auto it = seen.find(key);
    if (it == seen.end())
      fail(file, std::nullopt, key, std::string("the header has no ") + key + " line");
    return it->second;
  };
  const auto one = [&](const char* key) -> const std::string& {
    const HeaderLine& l = seen.at(key);
    if (l.values.size() != 1)
      fail(file, l.line, key, "expected one value, got " + std::to_string(l.values.size()));
    return l.values.front();
  };

  if (seen.count("VERSION")) h.version = one("VERSION");

  // FIELDS, SIZE, TYPE, COUNT: one value per field each.
  const HeaderLine& fields = required("FIELDS");
  if (fields.values.empty()) fail(file, fields.line, "FIELDS", "names no field");
  const std::size_t n = fields.values.size();
  const auto perField = [&](const char* key) -> const HeaderLine& {
    const HeaderLine& l = required(key);
    if (l.values.size() != n)
      fail(file, l.line, key,
           "has " + std::to_string(l.values.size()) + " values for the " + std::to_string(n) +
               " fields of FIELDS (line " + std::to_string(fields.line) + ")");
    return l;
  };
  const HeaderLine& sizes = perField("SIZE");
  const HeaderLine& types = perField("TYPE");
  const HeaderLine* counts = seen.count("COUNT") ? &perField("COUNT") : nullptr;
  h.count_line = counts ? counts->line : fields.line;
  std::uint64_t step = 0;
  for (std::size_t i = 0; i < n; ++i) {
    PcdField f;
    f.name = fields.values[i];
    if (!f.padding())
      for (std::size_t j = 0; j < i; ++j)
        if (fields.values[j] == f.name)
          fail(file, fields.line, "FIELDS", "field '" + shown(f.name) + "' appears twice");
    unsigned size = 0;
    if (!parseInteger(std::string_view(sizes.values[i]), size))
      fail(file, sizes.line, "SIZE",
           "field '" + shown(f.name) + "' has size '" + shown(sizes.values[i]) +
               "': expected bytes per value (1, 2, 4 or 8)");
    const std::string& letter = types.values[i];
    const auto type = letter.size() == 1 ? typeOf(letter.front(), size) : std::nullopt;
    if (!type)
      fail(file, types.line, "TYPE",
           "field '" + shown(f.name) + "' has TYPE '" + shown(letter) + "' with SIZE " +
               shown(sizes.values[i]) +
               ": expected I or U with 1, 2, 4 or 8, F with 4 or 8, B with 1");
    f.type = *type;
    if (counts && (!parseInteger(std::string_view(counts->values[i]), f.count) || f.count == 0))
      fail(file, counts->line, "COUNT",
           "field '" + shown(f.name) + "' has COUNT '" + shown(counts->values[i]) +
               "': expected a whole number of values >= 1");
    f.offset = static_cast<std::size_t>(step);
    step += static_cast<std::uint64_t>(f.count) * sizeOf(f.type);  // < 2^35 per field
    if (step > std::numeric_limits<std::uint32_t>::max())
      fail(file, h.count_line, "COUNT",
           "a point of more than 4 GiB (" + std::to_string(step) + " bytes): not a point cloud");
    h.fields.push_back(std::move(f));
  }
  h.point_step = static_cast<std::size_t>(step);

  // WIDTH, HEIGHT, POINTS (PCL's rules for old files: no WIDTH and HEIGHT is one row of POINTS).
  const auto readCount = [&](const char* key, auto& value) {
    const std::string& text = one(key);
    if (!parseInteger(std::string_view(text), value))
      fail(file, seen.at(key).line, key,
           "expected a whole number of points (0 to " +
               std::to_string(std::numeric_limits<std::decay_t<decltype(value)>>::max()) +
               "), got '" + shown(text) + "'");
  };
  const HeaderLine& points = required("POINTS");
  readCount("POINTS", h.points);
  const bool has_width = seen.count("WIDTH") > 0;
  const bool has_height = seen.count("HEIGHT") > 0;
  if (has_width) readCount("WIDTH", h.width);
  if (has_height) readCount("HEIGHT", h.height);
  if (!has_width && !has_height) {
    if (h.points > std::numeric_limits<std::uint32_t>::max())
      fail(file, points.line, "POINTS", "more points than one row can hold (WIDTH is 32 bits)");
    h.width = static_cast<std::uint32_t>(h.points);
    h.height = 1;
  } else if (!has_width) {
    fail(file, seen.at("HEIGHT").line, "WIDTH", "the header gives HEIGHT but no WIDTH");
  } else if (!has_height) {
    h.height = 1;
  }
  const std::uint64_t product = static_cast<std::uint64_t>(h.width) * h.height;  // < 2^64
  if (product != h.points)
    fail(file, points.line, "POINTS",
         std::to_string(h.points) + " is not WIDTH x HEIGHT = " + std::to_string(h.width) + " x " +
             std::to_string(h.height) + " = " + std::to_string(product));

  if (seen.count("VIEWPOINT")) {
    const HeaderLine& vp = seen.at("VIEWPOINT");
    if (vp.values.size() != 7)
      fail(file, vp.line, "VIEWPOINT",
           "expected 7 numbers (tx ty tz qw qx qy qz), got " + std::to_string(vp.values.size()));
    for (std::size_t i = 0; i < 7; ++i)
      if (!parseFloat(std::string_view(vp.values[i]), h.viewpoint[i]) ||
          !std::isfinite(h.viewpoint[i]))
        fail(file, vp.line, "VIEWPOINT",
             "value " + std::to_string(i + 1) + " ('" + shown(vp.values[i]) +
                 "') is not a finite number");
  }

  const std::string& encoding = one("DATA");
  if (encoding == "ascii")
    h.encoding = PcdEncoding::Ascii;
  else if (encoding == "binary")
    h.encoding = PcdEncoding::Binary;
  else if (encoding == "binary_compressed")
    h.encoding = PcdEncoding::BinaryCompressed;
  else
    fail(file, seen.at("DATA").line, "DATA",
         "'" + shown(encoding) + "': expected ascii, binary or binary_compressed");
  return h;
}

/// Checks the declared data against the file's bytes (and reads binary_compressed's two sizes).
void checkDataSize(std::istream& in, PcdHeader& h) {
  const std::string& file = h.file;
  if (h.data_offset > h.file_size) fail(file, std::nullopt, {}, "the file changed while reading");
  const std::uint64_t remaining = h.file_size - h.data_offset;
  const std::string cloud = std::to_string(h.width) + " x " + std::to_string(h.height) + " = " +
                            std::to_string(h.points) + " points";
  switch (h.encoding) {
    case PcdEncoding::Binary: {
      std::uint64_t need = 0;
      const bool overflow = !checkedMul(h.points, h.point_step, need);
      if (overflow || need > remaining)
        fail(file, std::nullopt, "DATA",
             "truncated binary data: " + cloud + " of " + std::to_string(h.point_step) +
                 " bytes need " + (overflow ? "more than 2^64" : std::to_string(need)) +
                 " bytes, the file holds " + std::to_string(remaining) + " after its header");
      return;
    }
    case PcdEncoding::BinaryCompressed: {
      if (remaining < 8)
        fail(file, std::nullopt, "DATA",
             "truncated: binary_compressed data starts with its compressed and uncompressed "
             "sizes (8 bytes), the file holds " +
                 std::to_string(remaining) + " after its header");
      unsigned char sizes[8];
      if (!in.read(reinterpret_cast<char*>(sizes), 8))
        fail(file, std::nullopt, {}, "the file changed while reading");
      h.compressed_size = littleEndian32(sizes);
      h.uncompressed_size = littleEndian32(sizes + 4);
      std::uint64_t record = 0;  // binary_compressed keeps no padding
      for (const auto& f : h.fields)
        if (!f.padding()) record += f.bytes();
      std::uint64_t expected = 0;
      if (!checkedMul(h.points, record, expected) ||
          expected > std::numeric_limits<std::uint32_t>::max())
        fail(file, std::nullopt, "DATA",
             cloud + " of " + std::to_string(record) +
                 " bytes are more than binary_compressed can hold (4 GiB)");
      if (h.uncompressed_size != expected)
        fail(file, std::nullopt, "DATA",
             "the compressed block says it decompresses to " + std::to_string(h.uncompressed_size) +
                 " bytes, but " + cloud + " of fields " + shown(fieldNames(h)) + " (" +
                 std::to_string(record) + " bytes each) are " + std::to_string(expected) +
                 " bytes");
      if (h.compressed_size == 0 && expected > 0)
        fail(file, std::nullopt, "DATA",
             "the compressed block's size is 0, but it must decompress to " +
                 std::to_string(expected) + " bytes");
      const std::uint64_t block = remaining - 8;
      if (h.compressed_size > block)
        fail(file, std::nullopt, "DATA",
             "truncated: the compressed block's size is " + std::to_string(h.compressed_size) +
                 " bytes, the file holds " + std::to_string(block) + " after the two sizes");
      if (expected > kLzfMaxExpansion * h.compressed_size)
        fail(file, std::nullopt, "DATA",
             "a compressed block of " + std::to_string(h.compressed_size) +
                 " bytes cannot decompress to " + std::to_string(expected) +
                 " bytes (LZF expands at most 88 times)");
      return;
    }
    case PcdEncoding::Ascii: {
      std::uint64_t values = 0;
      for (const auto& f : h.fields) values += f.count;  // < 2^32 * 2^15
      // Every value is at least one character and one separator (the last newline optional).
      std::uint64_t least = 0;
      const bool overflow = !checkedMul(h.points, 2 * values, least);
      if (h.points > 0 && (overflow || least - 1 > remaining))
        fail(file, std::nullopt, "DATA",
             "truncated: " + cloud + " of " + std::to_string(values) +
                 " ascii values need at least " +
                 (overflow ? std::string("2^64") : std::to_string(least - 1)) +
                 " bytes, the file holds " + std::to_string(remaining) + " after its header");
      return;
    }
  }
}

/// PCL pads the files it writes with zeros after the data (to a page); anything else there means
/// the header does not describe the data.
void checkTrailingZeros(std::istream& in, const PcdHeader& h, std::uint64_t data_end) {
  const std::uint64_t trailing = h.file_size - data_end;
  std::vector<char> chunk(static_cast<std::size_t>(std::min<std::uint64_t>(trailing, 1 << 16)));
  for (std::uint64_t left = trailing; left > 0;) {
    const auto n = static_cast<std::streamsize>(std::min<std::uint64_t>(left, chunk.size()));
    if (!in.read(chunk.data(), n)) fail(h.file, std::nullopt, {}, "the file changed while reading");
    if (std::any_of(chunk.begin(), chunk.begin() + n, [](char c) { return c != 0; }))
      fail(h.file, std::nullopt, "DATA",
           std::to_string(trailing) + " bytes after the data of " + std::to_string(h.width) +
               " x " + std::to_string(h.height) +
               " points, not all zero (as PCL pads): WIDTH, HEIGHT, a field's SIZE or COUNT, or "
               "the compressed size does not match the data");
    left -= static_cast<std::uint64_t>(n);
  }
}

std::vector<std::uint8_t> readBinary(std::istream& in, const PcdHeader& h) {
  std::vector<std::uint8_t> data(h.points * h.point_step);  // checked against the file
  if (!data.empty() &&
      !in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(data.size())))
    fail(h.file, std::nullopt, {}, "the file changed while reading (shorter than its header said)");
  return data;
}

std::vector<std::uint8_t> readCompressed(std::istream& in, const PcdHeader& h) {
  std::vector<std::uint8_t> data(h.uncompressed_size);  // at most 88 x the file's bytes
  if (data.empty()) return data;
  std::vector<char> block(h.compressed_size);
  if (!in.read(block.data(), static_cast<std::streamsize>(block.size())))
    fail(h.file, std::nullopt, {}, "the file changed while reading (shorter than its header said)");
  errno = 0;
  const unsigned int n =
      lzf_decompress(block.data(), h.compressed_size, data.data(), h.uncompressed_size);
  if (n != h.uncompressed_size)
    fail(h.file, std::nullopt, "DATA",
         std::string("corrupt compressed data: ") +
             (n == 0 && errno == E2BIG ? "it decompresses to more than "
                                       : "it does not decompress to ") +
             std::to_string(h.uncompressed_size) + " bytes");
  return data;
}

std::vector<std::uint8_t> readAscii(std::istream& in, const PcdHeader& h) {
  std::string text(h.file_size - h.data_offset, '\0');
  if (!text.empty() && !in.read(text.data(), static_cast<std::streamsize>(text.size())))
    fail(h.file, std::nullopt, {}, "the file changed while reading (shorter than its header said)");
  std::uint64_t values = 0;
  for (const auto& f : h.fields) values += f.count;
  std::vector<std::uint8_t> data(h.points * h.point_step);  // <= 4 x the text, checked
  std::vector<std::string_view> tok;
  std::uint64_t point = 0;
  int line = h.data_line;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++line;
    tokenize(std::string_view(text).substr(start, end - start), tok);
    start = end + 1;
    if (tok.empty()) continue;
    if (point == h.points)
      fail(h.file, line, {},
           "more points than the " + std::to_string(h.points) + " that POINTS declares");
    if (tok.size() != values)
      fail(h.file, line, {},
           "point " + std::to_string(point) + " has " + std::to_string(tok.size()) +
               " values, expected " + std::to_string(values) + " (fields " + shown(fieldNames(h)) +
               ")");
    std::size_t t = 0;
    std::uint8_t* record = data.data() + point * h.point_step;
    for (const auto& f : h.fields) {
      const std::size_t size = sizeOf(f.type);
      for (std::uint32_t e = 0; e < f.count; ++e, ++t)
        if (!parseAs(f.type, tok[t], record + f.offset + e * size))
          fail(h.file, line, {},
               "value " + std::to_string(t + 1) + " of point " + std::to_string(point) + " ('" +
                   shown(tok[t]) + "', field " + shown(f.name) + ") is not a number of type " +
                   typeName(f.type));
    }
    ++point;
  }
  if (point != h.points)
    fail(h.file, std::nullopt, {},
         "the data ends after " + std::to_string(point) + " of the " + std::to_string(h.points) +
             " points that POINTS declares");
  return data;
}

/// Opens a file for reading, with the errors a user should see.
std::ifstream openFile(const fs::path& path, std::uint64_t& size) {
  const std::string file = path.string();
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) fail(file, std::nullopt, {}, "no such file");
  if (!fs::is_regular_file(status)) fail(file, std::nullopt, {}, "is not a regular file");
  size = fs::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) fail(file, std::nullopt, {}, std::string("cannot read: ") + std::strerror(errno));
  return in;
}

}  // namespace

std::size_t sizeOf(PcdType type) {
  switch (type) {
    case PcdType::Bool:
    case PcdType::Int8:
    case PcdType::UInt8:
      return 1;
    case PcdType::Int16:
    case PcdType::UInt16:
      return 2;
    case PcdType::Int32:
    case PcdType::UInt32:
    case PcdType::Float32:
      return 4;
    case PcdType::Int64:
    case PcdType::UInt64:
    case PcdType::Float64:
      return 8;
  }
  return 0;
}

std::string typeName(PcdType type) {
  switch (type) {
    case PcdType::Bool:
      return "B 1";
    case PcdType::Int8:
      return "I 1";
    case PcdType::UInt8:
      return "U 1";
    case PcdType::Int16:
      return "I 2";
    case PcdType::UInt16:
      return "U 2";
    case PcdType::Int32:
      return "I 4";
    case PcdType::UInt32:
      return "U 4";
    case PcdType::Int64:
      return "I 8";
    case PcdType::UInt64:
      return "U 8";
    case PcdType::Float32:
      return "F 4";
    case PcdType::Float64:
      return "F 8";
  }
  return "?";
}

const PcdField* PcdHeader::field(std::string_view name) const {
  for (const auto& f : fields)
    if (!f.padding() && f.name == name) return &f;
  return nullptr;
}

const PcdField* PcdHeader::scalar(std::string_view name) const {
  const PcdField* f = field(name);
  if (f && f->count != 1)
    throw InputError("field '" + std::string(name) + "' has COUNT " + std::to_string(f->count) +
                         ": expected one value per point",
                     Location{file, count_line, "COUNT"});
  return f;
}

double PcdColumn::operator[](std::size_t point) const {
  const std::uint8_t* p = first_ + point * stride_;
  const auto as = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  switch (type_) {
    case PcdType::Bool:
    case PcdType::UInt8:
      return as(std::uint8_t{});
    case PcdType::Int8:
      return as(std::int8_t{});
    case PcdType::Int16:
      return as(std::int16_t{});
    case PcdType::UInt16:
      return as(std::uint16_t{});
    case PcdType::Int32:
      return as(std::int32_t{});
    case PcdType::UInt32:
      return as(std::uint32_t{});
    case PcdType::Int64:
      return as(std::int64_t{});
    case PcdType::UInt64:
      return as(std::uint64_t{});
    case PcdType::Float32:
      return as(float{});
    case PcdType::Float64:
      return as(double{});
  }
  return std::numeric_limits<double>::quiet_NaN();
}

PcdCloud::PcdCloud(PcdHeader header, std::vector<std::uint8_t> data)
    : header_(std::move(header)), data_(std::move(data)) {}

PcdColumn PcdCloud::columnOf(const PcdField& field, std::uint32_t element) const {
  const std::size_t size = sizeOf(field.type);
  if (header_.encoding != PcdEncoding::BinaryCompressed)
    return PcdColumn(data_.data() + field.offset + element * size, header_.point_step, field.type);
  // binary_compressed: every non-padding field's values of all points, in field order.
  std::size_t start = 0;
  for (const auto& f : header_.fields) {
    if (&f == &field) break;
    if (!f.padding()) start += static_cast<std::size_t>(header_.points) * f.bytes();
  }
  return PcdColumn(data_.data() + start + element * size, field.bytes(), field.type);
}

std::optional<PcdColumn> PcdCloud::column(std::string_view name, std::uint32_t element) const {
  const PcdField* f = header_.field(name);
  if (!f) return std::nullopt;
  if (element >= f->count)
    throw Error("PCD field '" + std::string(name) + "' has no element " + std::to_string(element),
                Location{header_.file, std::nullopt, {}}, Exit::Internal);
  return columnOf(*f, element);
}

std::optional<PcdColumn> PcdCloud::scalar(std::string_view name) const {
  const PcdField* f = header_.scalar(name);
  if (!f) return std::nullopt;
  return columnOf(*f, 0);
}

PcdHeader readPcdHeader(const fs::path& file) {
  std::uint64_t size = 0;
  std::ifstream in = openFile(file, size);
  PcdHeader h = parseHeader(in, file.string(), size);
  checkDataSize(in, h);
  return h;
}

PcdCloud readPcd(const fs::path& file) {
  std::uint64_t size = 0;
  std::ifstream in = openFile(file, size);
  PcdHeader h = parseHeader(in, file.string(), size);
  checkDataSize(in, h);
  std::vector<std::uint8_t> data;
  switch (h.encoding) {
    case PcdEncoding::Binary:
      data = readBinary(in, h);
      checkTrailingZeros(in, h, h.data_offset + data.size());
      break;
    case PcdEncoding::BinaryCompressed:
      data = readCompressed(in, h);
      checkTrailingZeros(in, h, h.data_offset + 8 + h.compressed_size);
      break;
    case PcdEncoding::Ascii:
      data = readAscii(in, h);
      break;
  }
  return PcdCloud(std::move(h), std::move(data));
}

}  // namespace cellmap::io
