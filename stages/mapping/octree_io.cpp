#include "stages/mapping/octree_io.hpp"

#include <octomap/AbstractOcTree.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <vector>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/progress.hpp"

namespace cellmap {
namespace fs = std::filesystem;

namespace {

/// The text header of an OctoMap file, parsed as OctoMap's AbstractOcTree::readHeader does.
struct Header {
  std::string id;
  std::size_t size = 0;
  double resolution = 0.0;
  std::size_t data_offset = 0;  ///< first byte after the `data` line
};

/// Parses the header after the first line `first_line`; returns an error text or "".
std::string parseHeader(const std::string& bytes, const std::string& first_line, Header& h) {
  if (bytes.compare(0, first_line.size(), first_line) != 0)
    return "the first line is not '" + first_line + "'";
  std::size_t pos = bytes.find('\n');
  while (pos != std::string::npos && pos + 1 < bytes.size()) {
    const std::size_t start = pos + 1;
    pos = bytes.find('\n', start);
    std::istringstream line(
        bytes.substr(start, pos == std::string::npos ? std::string::npos : pos - start));
    std::string token;
    if (!(line >> token) || token[0] == '#') continue;
    if (token == "data") {
      if (pos == std::string::npos) return "the header ends without data";
      h.data_offset = pos + 1;
      if (h.id.empty()) return "the header has no id";
      if (!(h.resolution > 0.0)) return "the header has no positive res";
      return "";
    }
    if (token == "id") line >> h.id;
    if (token == "size") line >> h.size;
    if (token == "res") line >> h.resolution;
  }
  return "the header has no 'data' line";
}

/// Walks the node records of the data section without building a tree, so a truncated or corrupt
/// file is refused before OctoMap's reader (which recurses on whatever bytes it gets) sees it.
/// `.bt`: 2 bytes per inner node, 2 bits per child (00 none, 01 occupied, 10 free, 11 inner).
/// `.ot`: per node a float value and a byte of child flags, depth first.
std::string checkNodes(const std::string& bytes, const Header& h, bool binary, unsigned max_depth) {
  std::vector<unsigned> pending{0};  // depths of the records still to read
  std::size_t pos = h.data_offset;
  std::size_t nodes = 1;  // the root
  while (!pending.empty()) {
    const unsigned depth = pending.back();
    pending.pop_back();
    const std::size_t record = binary ? 2 : sizeof(float) + 1;
    if (bytes.size() - pos < record)
      return "truncated: the data ends after " + std::to_string(nodes) + " of " +
             std::to_string(h.size) + " nodes";
    if (binary) {
      const auto b0 = static_cast<unsigned char>(bytes[pos]);
      const auto b1 = static_cast<unsigned char>(bytes[pos + 1]);
      for (unsigned i = 0; i < 8; ++i) {
        const unsigned code = ((i < 4 ? b0 : b1) >> (2 * (i % 4))) & 3u;
        if (code == 0) continue;
        ++nodes;
        if (code == 3) {
          if (depth + 1 >= max_depth) return "corrupt: an inner node below the leaf depth";
          pending.push_back(depth + 1);
        }
      }
    } else {
      const auto children = static_cast<unsigned char>(bytes[pos + sizeof(float)]);
      if (children != 0 && depth >= max_depth) return "corrupt: a node below the leaf depth";
      for (unsigned i = 0; i < 8; ++i)
        if (children & (1u << i)) {
          ++nodes;
          pending.push_back(depth + 1);
        }
    }
    pos += record;
    if (nodes > h.size)
      return "corrupt: more nodes than the " + std::to_string(h.size) + " of the header";
  }
  if (nodes != h.size)
    return "truncated or corrupt: " + std::to_string(nodes) + " nodes, the header says " +
           std::to_string(h.size);
  return "";
}

}  // namespace

namespace {

/// The file's bytes and header, checked as far as possible without building a tree.
struct CheckedFile {
  std::string bytes;
  Header header;
  bool binary = false;
  std::string kind;
};

CheckedFile readChecked(const fs::path& path, const Location& at) {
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
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError("cannot open the file", at);
    std::ostringstream s;
    s << in.rdbuf();
    f.bytes = s.str();
  }
  f.binary = ext == ".bt";
  f.kind = f.binary ? "OctoMap binary file (.bt)" : "OctoMap file (.ot)";
  const std::string bad_header = parseHeader(
      f.bytes, f.binary ? "# Octomap OcTree binary file" : "# Octomap OcTree file", f.header);
  if (!bad_header.empty()) throw InputError("not a valid " + f.kind + ": " + bad_header, at);
  if (f.header.id == "1") f.header.id = "OcTree";  // OctoMap's deprecated id, as OctoMap reads it
  if (!f.binary && f.header.id != "OcTree")
    throw InputError("holds a " + f.header.id + ", not an OcTree", at);
  if (f.header.size == 0) return f;  // OctoMap's .ot reader would read a root past the end
  const std::string bad_data =
      checkNodes(f.bytes, f.header, f.binary, octomap::OcTree(f.header.resolution).getTreeDepth());
  if (!bad_data.empty()) throw InputError(f.kind + " is " + bad_data, at);
  return f;
}

}  // namespace

BinaryOctree readBinaryOctree(const fs::path& path) {
  const Location at{path.string(), std::nullopt, {}};
  if (lowerExtension(path) != ".bt")
    throw InputError(
        "expected an OctoMap binary file (.bt), got '" + path.extension().string() + "'", at);
  CheckedFile f = readChecked(path, at);
  BinaryOctree out;
  out.resolution_m = f.header.resolution;
  out.nodes = f.header.size;
  out.data_offset = f.header.size == 0 ? f.bytes.size() : f.header.data_offset;
  out.bytes = std::move(f.bytes);
  return out;
}

std::unique_ptr<octomap::OcTree> readOctree(const fs::path& path) {
  const Location at{path.string(), std::nullopt, {}};
  CheckedFile f = readChecked(path, at);
  const Header& header = f.header;
  const bool binary = f.binary;
  const std::string& kind = f.kind;
  std::string bytes = std::move(f.bytes);
  auto tree = std::make_unique<octomap::OcTree>(header.resolution);
  if (header.size == 0) return tree;

  // The structure is sound: let OctoMap read it.
  std::istringstream in(std::move(bytes));
  if (binary) {
    bool read_ok = false;
    {
      const SilenceStderr quiet;
      read_ok = tree->readBinary(in);
    }
    if (!read_ok || tree->size() != header.size) throw InputError("could not read the " + kind, at);
    return tree;
  }
  std::unique_ptr<octomap::AbstractOcTree> abstract;
  {
    const SilenceStderr quiet;
    abstract.reset(octomap::AbstractOcTree::read(in));
  }
  auto* octree = dynamic_cast<octomap::OcTree*>(abstract.get());
  if (octree == nullptr || octree->size() != header.size)
    throw InputError("could not read the " + kind + " as an OcTree", at);
  abstract.release();
  return std::unique_ptr<octomap::OcTree>(octree);
}

}  // namespace cellmap
