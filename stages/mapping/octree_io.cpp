#include "stages/mapping/octree_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <streambuf>
#include <vector>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"

namespace cellmap {
namespace fs = std::filesystem;

namespace {

/// The text header of an OctoMap file.
struct Header {
  std::string id;
  std::size_t size = 0;
  double resolution = 0.0;
  std::size_t data_offset = 0;  ///< first byte after the `data` line
};

/// A refusal of the file, with the header line it concerns (0: none).
struct Refusal {
  std::string message;
  int line = 0;
};

/// The characters `std::istream >> std::string` stops at in the C locale, which OctoMap's header
/// parse uses: a token means the same to both parses only if both split at the same bytes.
bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
}

std::vector<std::string> tokens(std::string_view line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !isSpace(line[i])) ++i;
    if (i > start) out.emplace_back(line.substr(start, i - start));
  }
  return out;
}

/// A short, printable excerpt of a header token for a message.
std::string shown(const std::string& token) {
  std::string out;
  for (const char c : token.substr(0, 40)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return "'" + out + (token.size() > 40 ? "...'" : "'");
}

bool allDigits(const std::string& s, std::size_t from = 0) {
  if (from >= s.size()) return false;
  for (std::size_t i = from; i < s.size(); ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}

/// A plain decimal number ("0.05", "5e-2", "+.5"): what `std::istream >> double` and strtod read
/// alike. No hex floats, no inf or nan, nothing after the number.
bool plainDecimal(const std::string& s, double& value) {
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    const std::size_t exponent = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    if (i == exponent) return false;
  }
  if (i != s.size()) return false;
  char* end = nullptr;
  value = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

/// Parses the header after the first line `first_line`: one entry per line, each read the same
/// by this parse and by OctoMap's whitespace-token parse (octree_io.hpp).
std::optional<Refusal> parseHeader(const std::string& bytes, const std::string& first_line,
                                   Header& h) {
  if (bytes.compare(0, first_line.size(), first_line) != 0)
    return Refusal{"the first line is not '" + first_line + "'", 1};
  std::size_t pos = bytes.find('\n');
  bool have_id = false, have_size = false, have_res = false;
  for (int line_no = 2; pos != std::string::npos; ++line_no) {
    const std::size_t start = pos + 1;
    pos = bytes.find('\n', start);
    const std::string_view line = std::string_view(bytes).substr(
        start, pos == std::string::npos ? bytes.size() - start : pos - start);
    const std::vector<std::string> t = tokens(line);
    if (t.empty() || t[0][0] == '#') continue;  // blank, or a comment: both parses skip the line
    const std::string& key = t[0];
    if (key == "data") {
      if (t.size() != 1)
        return Refusal{"expected 'data' alone on its line, got " + shown(t[1]) + " after it",
                       line_no};
      if (pos == std::string::npos) return Refusal{"the header ends without data", line_no};
      if (!have_id || !have_size || !have_res)
        return Refusal{std::string("the header has no '") +
                           (!have_id     ? "id"
                            : !have_size ? "size"
                                         : "res") +
                           "' before 'data'",
                       line_no};
      h.data_offset = pos + 1;
      return std::nullopt;
    }
    if (key != "id" && key != "size" && key != "res")
      return Refusal{"unknown header entry " + shown(key) + "; expected id, size, res or data",
                     line_no};
    if (t.size() != 2)
      return Refusal{"expected '" + key + " VALUE' alone on its line" +
                         (t.size() < 2 ? std::string(", got no value")
                                       : ", got " + shown(t[2]) + " after the value"),
                     line_no};
    bool& have = key == "id" ? have_id : key == "size" ? have_size : have_res;
    if (have) return Refusal{"'" + key + "' appears twice in the header", line_no};
    have = true;
    const std::string& value = t[1];
    if (key == "id") {
      if (!std::all_of(value.begin(), value.end(), [](char c) {
            return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                   c == '_';
          }))
        return Refusal{"id: expected a tree type such as OcTree, got " + shown(value), line_no};
      h.id = value;
    } else if (key == "size") {
      // OctoMap reads the count into an unsigned int.
      if (!allDigits(value) || value.size() > 10 ||
          std::stoull(value) > std::numeric_limits<std::uint32_t>::max())
        return Refusal{"size: expected a node count from 0 to 4294967295, got " + shown(value),
                       line_no};
      h.size = static_cast<std::size_t>(std::stoull(value));
    } else {
      double res = 0.0;
      if (!plainDecimal(value, res) || !std::isfinite(res))
        return Refusal{
            "res: expected the voxel size in metres as a decimal number, got " + shown(value),
            line_no};
      if (!(res >= kMinResolution_m && res <= kMaxResolution_m))
        return Refusal{"res: the voxel size must be from 1e-06 m to 100 m, got " + shown(value),
                       line_no};
      h.resolution = res;
    }
  }
  return Refusal{"the header has no 'data' line", 0};
}

/// Walks the node records of the data section without building a tree, so a truncated or corrupt
/// file is refused before OctoMap's reader (which recurses on whatever bytes it gets) sees it.
/// `.bt`: 2 bytes per inner node, 2 bits per child (00 none, 01 free, 10 occupied, 11 inner).
/// `.ot`: per node a float value and a byte of child flags, depth first.
/// The records must fill `data` exactly.
std::optional<std::string> walkNodes(std::string_view data, const Header& h, bool binary,
                                     unsigned max_depth) {
  std::vector<unsigned> pending{0};  // depths of the records still to read
  std::size_t pos = 0;
  std::size_t nodes = 1;  // the root
  std::size_t records = 0;
  const std::size_t record = binary ? 2 : sizeof(float) + 1;
  while (!pending.empty()) {
    const unsigned depth = pending.back();
    pending.pop_back();
    if (data.size() - pos < record)
      return "truncated: the data ends after " + std::to_string(nodes) + " of " +
             std::to_string(h.size) + " nodes";
    if (binary) {
      const auto b0 = static_cast<unsigned char>(data[pos]);
      const auto b1 = static_cast<unsigned char>(data[pos + 1]);
      for (unsigned i = 0; i < 8; ++i) {
        const unsigned code = ((i < 4 ? b0 : b1) >> (2 * (i % 4))) & 3u;
        if (code == 0) continue;
        ++nodes;
        if (code == 3) {
          if (depth + 1 >= max_depth)
            return std::string("corrupt: an inner node below the leaf depth");
          pending.push_back(depth + 1);
        }
      }
    } else {
      float value = 0.0f;
      std::memcpy(&value, data.data() + pos, sizeof value);
      if (!std::isfinite(value))
        return "corrupt: node " + std::to_string(records + 1) +
               " (depth first) holds a log-odds value that is not a finite number";
      const auto children = static_cast<unsigned char>(data[pos + sizeof(float)]);
      if (children != 0 && depth >= max_depth)
        return std::string("corrupt: a node below the leaf depth");
      for (unsigned i = 0; i < 8; ++i)
        if (children & (1u << i)) {
          ++nodes;
          pending.push_back(depth + 1);
        }
    }
    pos += record;
    ++records;
    if (nodes > h.size)
      return "corrupt: more nodes than the " + std::to_string(h.size) + " of the header";
  }
  if (nodes != h.size)
    return "truncated or corrupt: " + std::to_string(nodes) + " nodes, the header says " +
           std::to_string(h.size);
  if (pos != data.size())
    return "corrupt: " + std::to_string(data.size() - pos) + " bytes follow the last of its " +
           std::to_string(nodes) + " nodes";
  return std::nullopt;
}

/// The file's bytes and header, and the records walked to their end.
struct CheckedFile {
  std::string bytes;
  Header header;
  bool binary = false;
  std::string kind;
  /// The node records, exactly (empty for an empty tree).
  [[nodiscard]] std::string_view records() const {
    return std::string_view(bytes).substr(std::min(header.data_offset, bytes.size()));
  }
};

CheckedFile readChecked(const fs::path& path) {
  const Location at{path.string(), std::nullopt, {}};
  const std::string ext = lowerExtension(path);
  if (ext != ".bt" && ext != ".ot")
    throw InputError("unknown OctoMap file extension '" + path.extension().string() +
                         "'; expected .bt (binary) or .ot (full)",
                     at);
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError("file does not exist", at);
  if (!fs::is_regular_file(path, ec)) throw InputError("is not a regular file", at);

  CheckedFile f;
  {
    // Read in one piece of the file's size: no second copy of a large map.
    std::ifstream in(path, std::ios::binary);
    const auto size = fs::file_size(path, ec);
    if (!in || ec) throw InputError("cannot open the file", at);
    f.bytes.resize(static_cast<std::size_t>(size));
    in.read(f.bytes.data(), static_cast<std::streamsize>(size));
    if (static_cast<std::uintmax_t>(in.gcount()) != size ||
        in.peek() != std::char_traits<char>::eof())
      throw InputError("cannot read the file (it changed while it was read)", at);
  }
  f.binary = ext == ".bt";
  f.kind = f.binary ? "OctoMap binary file (.bt)" : "OctoMap file (.ot)";
  if (const auto bad = parseHeader(
          f.bytes, f.binary ? "# Octomap OcTree binary file" : "# Octomap OcTree file", f.header))
    throw InputError(
        "not a valid " + f.kind + ": " + bad->message,
        Location{path.string(), bad->line ? std::optional<int>(bad->line) : std::nullopt, {}});
  Header& h = f.header;
  if (h.id == "1") h.id = "OcTree";  // OctoMap's deprecated id, as OctoMap reads it
  // .bt holds occupancy bits only, the same for every occupancy tree type; .ot holds the node
  // type's own values.
  const bool readable =
      h.id == "OcTree" || (f.binary && (h.id == "ColorOcTree" || h.id == "OcTreeStamped"));
  if (!readable) throw InputError("holds a " + h.id + ", not an OcTree", at);

  const std::string_view data = std::string_view(f.bytes).substr(h.data_offset);
  if (h.size == 0) {
    if (!data.empty())
      throw InputError(f.kind + " is corrupt: the header says 0 nodes, but " +
                           std::to_string(data.size()) + " bytes follow it",
                       at);
    return f;
  }
  if (const auto bad = walkNodes(data, h, f.binary, octomap::OcTree(h.resolution).getTreeDepth()))
    throw InputError(f.kind + " is " + *bad, at);
  return f;
}

/// An input stream over bytes held elsewhere, without copying them, handed out 64 KiB at a time
/// so that the bytes read so far can be reported (OctoMap's reader has no callback).
class ViewBuffer : public std::streambuf {
 public:
  ViewBuffer(std::string_view bytes, const ProgressCallback& progress)
      : begin_(const_cast<char*>(bytes.data())), end_(begin_ + bytes.size()), progress_(progress) {
    setg(begin_, begin_, progress_ ? begin_ : end_);
  }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    char* from = egptr();
    const auto done = static_cast<std::uint64_t>(from - begin_);
    if (progress_) progress_(done, static_cast<std::uint64_t>(end_ - begin_), "bytes");
    if (from == end_) return traits_type::eof();
    setg(begin_, from, from + std::min<std::ptrdiff_t>(kChunk, end_ - from));
    return traits_type::to_int_type(*from);
  }

 private:
  static constexpr std::ptrdiff_t kChunk = 64 * 1024;
  char* begin_;
  char* end_;
  const ProgressCallback& progress_;
};

}  // namespace

BinaryOctree readBinaryOctree(const fs::path& path) {
  if (lowerExtension(path) != ".bt")
    throw InputError(
        "expected an OctoMap binary file (.bt), got '" + path.extension().string() + "'",
        Location{path.string(), std::nullopt, {}});
  CheckedFile f = readChecked(path);
  BinaryOctree out;
  out.resolution_m = f.header.resolution;
  out.nodes = f.header.size;
  out.data_offset = f.header.data_offset;
  out.bytes = std::move(f.bytes);
  return out;
}

std::unique_ptr<octomap::OcTree> readOctree(const fs::path& path,
                                            const ProgressCallback& progress) {
  const CheckedFile f = readChecked(path);
  auto tree = std::make_unique<octomap::OcTree>(f.header.resolution);
  if (f.header.size == 0) return tree;

  // Every record has been walked: OctoMap reads exactly those, at most 16 levels deep.
  ViewBuffer buffer(f.records(), progress);
  std::istream in(&buffer);
  if (f.binary) {
    tree->readBinaryData(in);
  } else {
    tree->readData(in);
    tree->updateInnerOccupancy();
  }
  if (in.fail() || in.peek() != std::char_traits<char>::eof() || tree->size() != f.header.size)
    throw InputError("could not read the " + f.kind, Location{path.string(), std::nullopt, {}});
  return tree;
}

}  // namespace cellmap
