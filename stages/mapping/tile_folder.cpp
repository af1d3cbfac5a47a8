#include "stages/mapping/tile_folder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <system_error>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/mapping/octree_splice.hpp"

namespace cellmap::tiles {

namespace fs = std::filesystem;

namespace {

constexpr unsigned kLeafDepth = 16;
constexpr std::size_t kRecord = sizeof(float) + 1;
constexpr const char* kFormat = "cellmap tile folder";

/// The child index at level d (0: the root's child) on the way down to tile `code` at `depth`.
unsigned childOnPath(std::uint64_t code, unsigned depth, unsigned d) {
  return static_cast<unsigned>(code >> (3 * (depth - 1 - d))) & 7u;
}

std::string tileFileName(unsigned depth, std::uint64_t code) {
  char name[64];
  std::snprintf(name, sizeof name, "tile-%u-%0*llx.ot", depth,
                static_cast<int>((3 * depth + 3) / 4), static_cast<unsigned long long>(code));
  return name;
}

std::string partFileName(unsigned writer) { return "tiles-" + std::to_string(writer) + ".yaml"; }

/// The shortest decimal that reads back as `v` (YAML and messages).
std::string exact(double v) {
  char text[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, v);
    if (std::strtod(text, nullptr) == v) break;
  }
  return text;
}

std::string exactFloat(float v) {
  char text[40];
  for (int digits = 6; digits <= 9; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, static_cast<double>(v));
    if (std::strtof(text, nullptr) == v) break;
  }
  return text;
}

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// The header OctoMap writes before a tree's records (write() or writeBinaryConst()), for a tree
/// of `nodes` nodes: an empty tree's header with its size line replaced.
std::string octomapHeader(const octomap::OcTree& model, bool binary, std::size_t nodes) {
  const octomap::OcTree empty(model.getResolution());
  std::ostringstream out;
  if (binary)
    (void)empty.writeBinaryConst(out);
  else
    (void)empty.write(out);
  std::string header = out.str();
  const std::string::size_type at = header.find("\nsize 0\n");
  if (at == std::string::npos) throw Error("OctoMap wrote an unexpected header");
  header.replace(at, 8, "\nsize " + std::to_string(nodes) + "\n");
  return header;
}

/// The keys' box of a subtree's leaves (lower inclusive, upper exclusive).
void knownKeys(const octomap::OcTree& model, const octomap::OcTreeNode* node,
               std::array<std::uint32_t, 3> key, unsigned depth,
               std::array<std::uint32_t, 6>& box) {
  const std::uint32_t size = 1u << (kLeafDepth - depth);
  if (!model.nodeHasChildren(node)) {
    for (unsigned j = 0; j < 3; ++j) {
      box[j] = std::min(box[j], key[j]);
      box[3 + j] = std::max(box[3 + j], key[j] + size);
    }
    return;
  }
  for (unsigned i = 0; i < 8; ++i) {
    if (!model.nodeChildExists(node, i)) continue;
    std::array<std::uint32_t, 3> child = key;
    for (unsigned j = 0; j < 3; ++j)
      if ((i >> j & 1u) != 0) child[j] += size / 2;
    knownKeys(model, model.getNodeChild(node, i), child, depth + 1, box);
  }
}

/// The lower keys of tile `code` at `depth`.
std::array<std::uint32_t, 3> tileKey(std::uint64_t code, unsigned depth) {
  std::array<std::uint32_t, 3> key{0, 0, 0};
  for (unsigned d = 0; d < depth; ++d) {
    const unsigned child = childOnPath(code, depth, d);
    for (unsigned j = 0; j < 3; ++j)
      if ((child >> j & 1u) != 0) key[j] += 1u << (kLeafDepth - 1 - d);
  }
  return key;
}

std::string treeYaml(const octomap::OcTree& model, unsigned depth, bool prune) {
  std::ostringstream y;
  y << "resolution: " << exact(model.getResolution()) << " m\n"
    << "tile_depth: " << depth << "\n"
    << "pruned: " << (prune ? "true" : "false") << "\n"
    << "sensor_model: {prob_hit: " << exact(model.getProbHit())
    << ", prob_miss: " << exact(model.getProbMiss())
    << ", clamping_min: " << exact(model.getClampingThresMin())
    << ", clamping_max: " << exact(model.getClampingThresMax())
    << ", occupancy_threshold: " << exact(model.getOccupancyThres()) << "}\n";
  return y.str();
}

/// A tile file written under a temporary name and renamed into place: never half-written. Not
/// flushed one by one (thousands of small flushes cost seconds): syncFileSystem() before the
/// manifest part flushes them all.
void writeTile(const fs::path& dir, const std::string& name, const std::string& bytes) {
  std::error_code ec;
  const fs::path tmp = dir / ("." + name + ".tmp"), target = dir / name;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw systemError("write", target, errno);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = n < 0 ? errno : EIO;
      ::close(fd);
      fs::remove(tmp, ec);
      throw systemError("write", target, e);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0 || ::rename(tmp.c_str(), target.c_str()) != 0) {
    const int e = errno;
    fs::remove(tmp, ec);
    throw systemError("write", target, e);
  }
}

/// Flushes every file written into the folder's file system to the disk, in one call.
void syncFileSystem(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0 || ::syncfs(fd) != 0) {
    const int e = errno;
    if (fd >= 0) ::close(fd);
    throw systemError("flush the tiles of", dir, e);
  }
  ::close(fd);
}

/// A part's `what` disagrees with the first part's.
[[noreturn]] void disagree(const YamlNode& node, const std::string& first) {
  node.fail("differs from " + first + ": the parts are of different trees (another run's tiles?)");
}

}  // namespace

void writeTileFolder(const octomap::OcTree& model, const TileSet& set, unsigned depth, bool prune,
                     const fs::path& dir, unsigned writer, unsigned writers) {
  if (depth > kLeafDepth || writers == 0 || writer >= writers)
    throw Error("tile folder " + dir.string() + ": tile depth " + std::to_string(depth) +
                " or writer " + std::to_string(writer) + " of " + std::to_string(writers) +
                " out of range");
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::ostringstream part;
  part << "# The tiles of writer " << writer << " of " << writers
       << " of a cellmap tile folder (README \"Formats\"): `cellmap merge "
       << dir.filename().string() << " -o map.bt` merges the folder's tiles into one map.\n"
       << "format: " << kFormat << "\nversion: " << kTileFolderVersion << "\nwriter: " << writer
       << "\nwriters: " << writers << "\n"
       << treeYaml(model, depth, prune);
  std::vector<const TileTree*> order;
  for (const TileTree& t : set.tiles)
    if (t.root != nullptr) order.push_back(&t);
  part << "tiles:" << (order.empty() ? " []\n" : "\n");
  std::sort(order.begin(), order.end(),
            [](const TileTree* a, const TileTree* b) { return a->code < b->code; });
  std::string bytes;
  for (const TileTree* t : order) {
    const std::string name = tileFileName(depth, t->code);
    const float root_value = t->root->getValue();
    bytes = octomapHeader(model, false, depth + t->nodes);
    // A comment line after the first: OctoMap's reader and readOctree() skip it.
    bytes.insert(bytes.find('\n') + 1, "# cellmap tile " + name + " at depth " +
                                           std::to_string(depth) + ", code " +
                                           std::to_string(t->code) + "\n");
    for (unsigned d = 0; d < depth; ++d) {
      char record[kRecord];
      std::memcpy(record, &root_value, sizeof(float));
      record[sizeof(float)] = static_cast<char>(1u << childOnPath(t->code, depth, d));
      bytes.append(record, sizeof record);
    }
    appendRecords(model, t->root, bytes);
    writeTile(dir, name, bytes);
    std::array<std::uint32_t, 6> box{~0u, ~0u, ~0u, 0, 0, 0};
    knownKeys(model, t->root, tileKey(t->code, depth), depth, box);
    part << "  - {file: " << name << ", code: " << t->code << ", nodes: " << t->nodes
         << ", bytes: " << bytes.size() << ", root_log_odds: " << exactFloat(root_value)
         << ", root_leaf: " << (model.nodeHasChildren(t->root) ? "false" : "true")
         << ", known_keys: [" << box[0] << ", " << box[1] << ", " << box[2] << ", " << box[3]
         << ", " << box[4] << ", " << box[5] << "]}\n";
  }
  syncFileSystem(dir);
  writeTextAtomically(dir / partFileName(writer), part.str());
}

/// The nodes above k and the tiles' stand-ins (tile_folder.hpp), owned.
struct TileFolder::Upper {
  octomap::OcTreeNode* root = nullptr;
  std::unordered_map<std::uint64_t, std::size_t> index;
  Upper() = default;
  Upper(const Upper&) = delete;
  Upper& operator=(const Upper&) = delete;
  ~Upper() { splice::deleteSubtree(root); }
};

TileFolder TileFolder::open(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec))
    throw InputError("the tile folder does not exist", Location{dir.string(), std::nullopt, {}});
  if (!fs::is_directory(dir, ec))
    throw InputError(
        "is not a tile folder: a folder of tiles-N.yaml parts and tile files was expected",
        Location{dir.string(), std::nullopt, {}});
  TileFolder folder;
  folder.dir_ = dir;
  std::map<unsigned, fs::path> parts;
  std::vector<std::string> tile_files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("tile-", 0) == 0 && e.path().extension() == ".ot") tile_files.push_back(name);
    if (name.rfind("tiles-", 0) != 0 || e.path().extension() != ".yaml") continue;
    const std::string number = name.substr(6, name.size() - 11);
    if (number.empty() || number.size() > 6 ||
        number.find_first_not_of("0123456789") != std::string::npos ||
        (number.size() > 1 && number[0] == '0'))
      throw InputError("is not a manifest part's name (tiles-N.yaml, N the writer)",
                       Location{e.path().string(), std::nullopt, {}});
    parts[static_cast<unsigned>(std::stoul(number))] = e.path();
  }
  if (ec)
    throw InputError("cannot list the tile folder: " + ec.message(),
                     Location{dir.string(), std::nullopt, {}});
  if (parts.empty())
    throw InputError(
        "holds no manifest part (tiles-0.yaml): not a tile folder, or its writers "
        "did not finish",
        Location{dir.string(), std::nullopt, {}});

  std::unordered_map<std::uint64_t, std::string> listed;  // code -> the part listing it
  std::optional<unsigned> writers;
  std::string first_part;
  for (const auto& [writer, path] : parts) {
    const YamlNode y = YamlNode::loadFile(path);
    const std::string part = path.string();
    y.expectOnlyKeys({"format", "version", "writer", "writers", "resolution", "tile_depth",
                      "pruned", "sensor_model", "tiles"});
    if (y["format"].asString() != kFormat)
      y["format"].fail("must be '" + std::string(kFormat) + "'");
    if (y["version"].asInt() != kTileFolderVersion)
      y["version"].fail("is a version this cellmap does not read (it reads version " +
                        std::to_string(kTileFolderVersion) + ")");
    if (y["writer"].asInt() != static_cast<long long>(writer))
      y["writer"].fail("must be " + std::to_string(writer) + ", the number in the part's name");
    const long long n = y["writers"].asInt();
    if (n < 1 || n > 999999) y["writers"].fail("must be in [1, 999999]");
    if (static_cast<long long>(writer) >= n)
      y["writer"].fail("must be below writers (" + std::to_string(n) + ")");
    FolderTree t;
    t.resolution_m = y["resolution"].asLength();
    if (!(t.resolution_m >= 1e-6 && t.resolution_m <= 100.0))
      y["resolution"].fail("must be in [1 um, 100 m]");
    const long long depth = y["tile_depth"].asInt();
    if (depth < 0 || depth > static_cast<long long>(kLeafDepth))
      y["tile_depth"].fail("must be in [0, 16]");
    t.depth = static_cast<unsigned>(depth);
    t.pruned = y["pruned"].asBool();
    const YamlNode m = y["sensor_model"];
    m.expectOnlyKeys(
        {"prob_hit", "prob_miss", "clamping_min", "clamping_max", "occupancy_threshold"});
    const auto probability = [&](const char* key, double& out) {
      out = m[key].asDouble();
      if (!(out > 0.0 && out < 1.0)) m[key].fail("must be a probability in (0, 1)");
    };
    probability("prob_hit", t.prob_hit);
    probability("prob_miss", t.prob_miss);
    probability("clamping_min", t.clamping_min);
    probability("clamping_max", t.clamping_max);
    probability("occupancy_threshold", t.occupancy_threshold);
    if (!writers) {
      writers = static_cast<unsigned>(n);
      folder.tree_ = t;
      first_part = path.filename().string();
    } else {
      const FolderTree& f = folder.tree_;
      if (static_cast<unsigned>(n) != *writers) disagree(y["writers"], first_part);
      if (t.resolution_m != f.resolution_m) disagree(y["resolution"], first_part);
      if (t.depth != f.depth) disagree(y["tile_depth"], first_part);
      if (t.pruned != f.pruned) disagree(y["pruned"], first_part);
      if (t.prob_hit != f.prob_hit || t.prob_miss != f.prob_miss ||
          t.clamping_min != f.clamping_min || t.clamping_max != f.clamping_max ||
          t.occupancy_threshold != f.occupancy_threshold)
        disagree(m, first_part);
    }
    const YamlNode list = y["tiles"];
    if (!list.isSequence()) list.fail("must be a list of tiles");
    const unsigned k = folder.tree_.depth;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YamlNode e = list[i];
      e.expectOnlyKeys(
          {"file", "code", "nodes", "bytes", "root_log_odds", "root_leaf", "known_keys"});
      TileEntry tile;
      tile.part = path.filename().string();
      const long long code = e["code"].asInt();
      if (code < 0 || static_cast<unsigned long long>(code) >= (1ull << (3 * k)))
        e["code"].fail("must be in [0, 8^" + std::to_string(k) + ") at tile depth " +
                       std::to_string(k));
      tile.code = static_cast<std::uint64_t>(code);
      tile.file = e["file"].asString();
      if (tile.file != tileFileName(k, tile.code))
        e["file"].fail("must be " + tileFileName(k, tile.code) + ", the name of the tile's code");
      const long long nodes = e["nodes"].asInt();
      // A tile at depth k holds at most the nodes of a full subtree of 16 - k levels below it.
      const double most = (std::pow(8.0, static_cast<double>(kLeafDepth - k) + 1.0) - 1.0) / 7.0;
      if (nodes < 1 || static_cast<double>(nodes) > most) e["nodes"].fail("out of range");
      tile.nodes = static_cast<std::size_t>(nodes);
      const long long bytes = e["bytes"].asInt();
      if (bytes < 1) e["bytes"].fail("must be > 0");
      tile.bytes = static_cast<std::uintmax_t>(bytes);
      const double value = e["root_log_odds"].asDouble();
      if (!(std::abs(value) <= std::numeric_limits<float>::max()))
        e["root_log_odds"].fail("must be a finite log-odds value");
      tile.root_log_odds = static_cast<float>(value);
      tile.root_leaf = e["root_leaf"].asBool();
      if (tile.root_leaf != (tile.nodes == 1))
        e["root_leaf"].fail("must be true exactly when the tile has one node");
      const std::vector<double> box = e["known_keys"].asDoubles(6);
      const std::array<std::uint32_t, 3> lo = tileKey(tile.code, k);
      const std::uint32_t size = 1u << (kLeafDepth - k);
      for (unsigned j = 0; j < 6; ++j) {
        const double bound = lo[j % 3];
        if (!(box[j] == std::floor(box[j]) && box[j] >= bound && box[j] <= bound + size) ||
            (j >= 3 && !(box[j] > box[j - 3])))
          e["known_keys"].fail("must be the keys' box of leaves inside the tile");
        tile.known[j] = static_cast<std::uint32_t>(box[j]);
      }
      if (const auto [it, inserted] = listed.emplace(tile.code, tile.part); !inserted)
        e["code"].fail("tile " + std::to_string(tile.code) + " is listed twice (also in " +
                       it->second + ")");
      std::error_code size_ec;
      const std::uintmax_t on_disk = fs::file_size(dir / tile.file, size_ec);
      if (size_ec)
        throw InputError("tile " + tile.file + " is listed in " + tile.part +
                             " but cannot be read: " + size_ec.message(),
                         Location{(dir / tile.file).string(), std::nullopt, {}});
      if (on_disk != tile.bytes)
        throw InputError("has " + std::to_string(on_disk) + " bytes, " + tile.part + " lists " +
                             std::to_string(tile.bytes) + ": truncated or not this run's tile",
                         Location{(dir / tile.file).string(), std::nullopt, {}});
      folder.tiles_.push_back(std::move(tile));
    }
  }
  for (unsigned w = 0; w < *writers; ++w)
    if (parts.count(w) == 0)
      throw InputError("misses manifest part " + partFileName(w) + " of " +
                           std::to_string(*writers) + " writers: its writer did not finish",
                       Location{dir.string(), std::nullopt, {}});
  std::sort(tile_files.begin(), tile_files.end());
  std::unordered_set<std::string> listed_files;
  for (const TileEntry& t : folder.tiles_) listed_files.insert(t.file);
  for (const std::string& name : tile_files) {
    if (listed_files.count(name) == 0)
      throw InputError("is listed by no manifest part: a tile of another run or tile depth?",
                       Location{(dir / name).string(), std::nullopt, {}});
  }
  std::sort(folder.tiles_.begin(), folder.tiles_.end(),
            [](const TileEntry& a, const TileEntry& b) { return a.code < b.code; });
  auto model = std::make_shared<octomap::OcTree>(folder.tree_.resolution_m);
  model->setProbHit(folder.tree_.prob_hit);
  model->setProbMiss(folder.tree_.prob_miss);
  model->setClampingThresMin(folder.tree_.clamping_min);
  model->setClampingThresMax(folder.tree_.clamping_max);
  model->setOccupancyThres(folder.tree_.occupancy_threshold);
  folder.model_ = model;

  // The nodes above k, finished as spliceTiles() finishes them, over stand-ins for the tiles.
  auto upper = std::make_shared<Upper>();
  const unsigned k = folder.tree_.depth;
  std::size_t nodes = 0, below = 0;
  for (std::size_t i = 0; i < folder.tiles_.size(); ++i) {
    const TileEntry& tile = folder.tiles_[i];
    upper->index.emplace(tile.code, i);
    if (upper->root == nullptr) {
      upper->root = new octomap::OcTreeNode();
      nodes = 1;
    }
    octomap::OcTreeNode* node = upper->root;
    for (unsigned d = 0; d < k; ++d) {
      const unsigned child = childOnPath(tile.code, k, d);
      if (model->nodeChildExists(node, child)) {
        node = model->getNodeChild(node, child);
      } else {
        node = splice::createChild(*node, child);
        ++nodes;
      }
    }
    node->setValue(tile.root_log_odds);
    if (!tile.root_leaf) {
      (void)splice::createChild(*node, 0);  // the placeholder: not counted
      below += tile.nodes - 1;
    }
  }
  if (upper->root != nullptr && k > 0)
    finishSubtree(*model, upper->root, 0, k, folder.tree_.pruned, nodes);
  folder.upper_ = upper;
  folder.merged_nodes_ = nodes + below;
  return folder;
}

std::unique_ptr<octomap::OcTree> TileFolder::emptyTree() const {
  auto tree = std::make_unique<octomap::OcTree>(tree_.resolution_m);
  tree->setProbHit(tree_.prob_hit);
  tree->setProbMiss(tree_.prob_miss);
  tree->setClampingThresMin(tree_.clamping_min);
  tree->setClampingThresMax(tree_.clamping_max);
  tree->setOccupancyThres(tree_.occupancy_threshold);
  return tree;
}

const octomap::OcTreeNode* TileFolder::upperRoot() const { return upper_->root; }

long TileFolder::tileAt(std::uint64_t code) const {
  const auto it = upper_->index.find(code);
  return it == upper_->index.end() ? -1 : static_cast<long>(it->second);
}

TileFolder::Loaded TileFolder::load(std::size_t i) const {
  const TileEntry& tile = tiles_.at(i);
  const fs::path path = dir_ / tile.file;
  const std::string source = path.string();
  Loaded out;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError("cannot open the tile file", Location{source, std::nullopt, {}});
    out.bytes.resize(static_cast<std::size_t>(tile.bytes));
    in.read(out.bytes.data(), static_cast<std::streamsize>(out.bytes.size()));
    if (static_cast<std::uintmax_t>(in.gcount()) != tile.bytes || in.peek() != EOF)
      throw InputError("has another size than " + tile.part + " lists: truncated or changed",
                       Location{source, std::nullopt, {}});
  }
  const std::string& b = out.bytes;
  const auto bad = [&](const std::string& why) -> InputError {
    return InputError("is not the tile " + tile.part + " lists: " + why,
                      Location{source, std::nullopt, {}});
  };
  // The header: the first line, then `id`, `size`, `res` and comments up to `data`.
  const unsigned k = tree_.depth;
  std::size_t pos = 0;
  const auto line = [&]() -> std::string {
    const std::size_t end = b.find('\n', pos);
    if (end == std::string::npos || end - pos > 200) throw bad("its header does not end");
    std::string text = b.substr(pos, end - pos);
    pos = end + 1;
    return text;
  };
  if (line() != "# Octomap OcTree file") throw bad("it is not an OctoMap full-format (.ot) file");
  bool id = false, size = false, res = false;
  for (std::string text = line(); text != "data"; text = line()) {
    if (!text.empty() && text[0] == '#') continue;
    if (text == "id OcTree" && !id) {
      id = true;
    } else if (text == "size " + std::to_string(k + tile.nodes) && !size) {
      size = true;
    } else if (text.rfind("res ", 0) == 0 && !res) {
      std::ostringstream expected;
      expected << tree_.resolution_m;
      if (text != "res " + expected.str())
        throw bad("its resolution is " + text.substr(4) + " m, the folder's " +
                  exact(tree_.resolution_m) + " m");
      res = true;
    } else {
      throw bad("its header line '" + text +
                "' is not the tile's (another depth, size or tree type?)");
    }
  }
  if (!id || !size || !res) throw bad("its header lacks the id, size or res line");
  for (unsigned d = 0; d < k; ++d, pos += kRecord) {
    if (b.size() - pos < kRecord) throw bad("it ends inside the chain of its ancestors");
    float value = 0.0F;
    std::memcpy(&value, b.data() + pos, sizeof value);
    if (!sameBits(value, tile.root_log_odds) ||
        static_cast<unsigned char>(b[pos + sizeof(float)]) != 1u << childOnPath(tile.code, k, d))
      throw bad("its ancestors are not the chain down to tile " + std::to_string(tile.code) +
                " at depth " + std::to_string(k));
  }
  out.records_at = pos;
  std::size_t nodes = 0;
  octomap::OcTreeNode* root = parseRecords(b, pos, k, nodes, source);
  out.set.tiles.push_back({tile.code, root, nodes});
  if (pos != b.size()) throw bad("bytes follow its node records");
  if (nodes != tile.nodes || !sameBits(root->getValue(), tile.root_log_odds))
    throw bad("its node count or root value differs");
  return out;
}

namespace {

/// The .bt record of a node: two bits per child (0 none, 1 free leaf, 2 occupied leaf, 3 inner),
/// as OctoMap's writeBinaryNode writes it.
void appendBinaryRecord(const octomap::OcTree& model, const octomap::OcTreeNode* node,
                        std::string& out) {
  unsigned bits = 0;
  for (unsigned i = 0; i < 8; ++i) {
    if (!model.nodeChildExists(node, i)) continue;
    const octomap::OcTreeNode* child = model.getNodeChild(node, i);
    const unsigned code =
        model.nodeHasChildren(child) ? 3u : (model.isNodeOccupied(child) ? 2u : 1u);
    bits |= code << (2 * i);
  }
  out.push_back(static_cast<char>(bits & 0xFFu));
  out.push_back(static_cast<char>(bits >> 8));
}

void appendBinaryRecords(const octomap::OcTree& model, const octomap::OcTreeNode* node,
                         std::string& out) {
  appendBinaryRecord(model, node, out);
  for (unsigned i = 0; i < 8; ++i)
    if (model.nodeChildExists(node, i) && model.nodeHasChildren(model.getNodeChild(node, i)))
      appendBinaryRecords(model, model.getNodeChild(node, i), out);
}

/// Streams the merged tree's records: the nodes above k from the folder's upper nodes, each
/// tile's from its file, one tile at a time, into `sink` in pieces.
class MergeWriter {
 public:
  MergeWriter(const TileFolder& folder, bool binary, std::ostream& sink)
      : folder_(folder), model_(folder.model()), binary_(binary), sink_(sink) {}

  void run() {
    const octomap::OcTreeNode* root = folder_.upperRoot();
    if (root != nullptr) visit(root, 0, 0);
    flush();
  }

 private:
  void visit(const octomap::OcTreeNode* node, unsigned depth, std::uint64_t code) {
    if (depth == folder_.tree().depth) {
      const TileFolder::Loaded tile = folder_.load(static_cast<std::size_t>(folder_.tileAt(code)));
      if (binary_)
        appendBinaryRecords(model_, tile.set.tiles.front().root, out_);
      else
        out_.append(tile.bytes, tile.records_at, std::string::npos);
      flush();
      return;
    }
    if (binary_) {
      appendBinaryRecord(model_, node, out_);
    } else {
      char record[kRecord];
      const float value = node->getValue();
      std::memcpy(record, &value, sizeof value);
      unsigned char children = 0;
      for (unsigned i = 0; i < 8; ++i)
        if (model_.nodeChildExists(node, i))
          children = static_cast<unsigned char>(children | 1u << i);
      record[sizeof(float)] = static_cast<char>(children);
      out_.append(record, sizeof record);
    }
    for (unsigned i = 0; i < 8; ++i) {
      if (!model_.nodeChildExists(node, i)) continue;
      const octomap::OcTreeNode* child = model_.getNodeChild(node, i);
      // A leaf's record is in its parent's (.bt) or is its own, a tile stand-in's value (.ot);
      // a tile's file is checked all the same.
      if (!model_.nodeHasChildren(child)) {
        if (depth + 1 == folder_.tree().depth)
          (void)folder_.load(static_cast<std::size_t>(folder_.tileAt(code << 3 | i)));
        if (!binary_) {
          char record[kRecord];
          const float value = child->getValue();
          std::memcpy(record, &value, sizeof value);
          record[sizeof(float)] = 0;
          out_.append(record, sizeof record);
        }
        continue;
      }
      visit(child, depth + 1, code << 3 | i);
    }
    if (out_.size() > (1u << 20)) flush();
  }

  void flush() {
    sink_.write(out_.data(), static_cast<std::streamsize>(out_.size()));
    out_.clear();
  }

  const TileFolder& folder_;
  const octomap::OcTree& model_;
  bool binary_;
  std::ostream& sink_;
  std::string out_;
};

}  // namespace

void mergeTileFolder(const TileFolder& folder, const fs::path& out) {
  const std::string ext = lowerExtension(out);
  if (ext != ".bt" && ext != ".ot")
    throw ConfigError("the merged map must end in .bt or .ot",
                      Location{out.string(), std::nullopt, "-o"});
  const bool binary = ext == ".bt";
  // A bad tile is the folder's fault, not the output's: its error goes out as it is (the
  // half-written file removed), not as a failed write.
  std::exception_ptr bad_tile;
  try {
    writeAtomically(out, [&](const fs::path& tmp) {
      std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
      if (!file) return false;
      const std::string header = octomapHeader(folder.model(), binary, folder.mergedNodes());
      file.write(header.data(), static_cast<std::streamsize>(header.size()));
      try {
        MergeWriter(folder, binary, file).run();
      } catch (const InputError&) {
        bad_tile = std::current_exception();
        return false;
      }
      file.close();
      return static_cast<bool>(file);
    });
  } catch (const OutputError&) {
    if (bad_tile) std::rethrow_exception(bad_tile);
    throw;
  }
}

namespace {

void addUpperStats(const TileFolder& folder, const octomap::OcTreeNode& node,
                   const octomap::OcTreeKey& key, unsigned depth, std::uint64_t code,
                   OctreeStatsBuilder& stats) {
  const octomap::OcTree& model = folder.model();
  if (depth == folder.tree().depth && model.nodeHasChildren(&node)) {
    const TileFolder::Loaded tile = folder.load(static_cast<std::size_t>(folder.tileAt(code)));
    stats.addSubtree(*tile.set.tiles.front().root, key, depth);
    return;
  }
  const bool leaf = !model.nodeHasChildren(&node);
  if (depth == folder.tree().depth)  // a tile of one leaf: its file is checked all the same
    (void)folder.load(static_cast<std::size_t>(folder.tileAt(code)));
  stats.addNode(key, depth, node, leaf);
  for (unsigned i = 0; i < 8 && !leaf; ++i)
    if (model.nodeChildExists(&node, i))
      addUpperStats(folder, *model.getNodeChild(&node, i), childCenterKey(key, depth, i), depth + 1,
                    code << 3 | i, stats);
}

}  // namespace

OctreeStats tileFolderStats(const TileFolder& folder) {
  // A tree read from a merged file has OctoMap's default sensor model: so has this one.
  const octomap::OcTree model(folder.tree().resolution_m);
  OctreeStatsBuilder stats(model);
  if (folder.upperRoot() != nullptr)
    addUpperStats(folder, *folder.upperRoot(), octomap::OcTreeKey(32768, 32768, 32768), 0, 0,
                  stats);
  return stats.finish();
}

}  // namespace cellmap::tiles
