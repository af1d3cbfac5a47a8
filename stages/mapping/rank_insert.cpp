#include "stages/mapping/rank_insert.hpp"

#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <optional>
#include <string_view>
#include <utility>

#include "pipeline/core/error.hpp"
#include "pipeline/mpi/ranks.hpp"
#include "stages/mapping/tile_folder.hpp"
#include "stages/mapping/tile_owners.hpp"
#include "stages/mapping/tiled_insert.hpp"

namespace cellmap {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// A rank's message to rank 0: its share and tiles, or its error. Plain bytes in this machine's
/// byte order (the ranks of one run share an architecture).
class Writer {
 public:
  template <class T>
  void put(const T& v) {
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void putText(std::string_view text) {
    put(static_cast<std::uint64_t>(text.size()));
    out_.append(text);
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(std::string_view in, std::string source) : in_(in), source_(std::move(source)) {}
  template <class T>
  T get() {
    T v{};
    need(sizeof v);
    std::memcpy(&v, in_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string_view getText() {
    const auto n = static_cast<std::size_t>(get<std::uint64_t>());
    need(n);
    const std::string_view text = in_.substr(pos_, n);
    pos_ += n;
    return text;
  }
  std::size_t& pos() { return pos_; }
  [[nodiscard]] std::string_view all() const { return in_; }
  [[nodiscard]] const std::string& source() const { return source_; }

 private:
  void need(std::size_t n) const {
    if (in_.size() - pos_ < n)
      throw Error(source_ + ": the message ends early (byte " + std::to_string(pos_) + " of " +
                  std::to_string(in_.size()) + ")");
  }
  std::string_view in_;
  std::size_t pos_ = 0;
  std::string source_;
};

constexpr std::uint8_t kTiles = 0;
constexpr std::uint8_t kFailed = 1;

/// The test suite's fault hook: CELLMAP_TEST_RANK_FAULT=throw:R or kill:R makes rank R fail (or
/// die by SIGKILL) at its first tile. Nothing else sets it.
struct Fault {
  bool kill = false;
  int rank = -1;
};
std::optional<Fault> testFault() {
  const char* v = std::getenv("CELLMAP_TEST_RANK_FAULT");
  if (v == nullptr) return std::nullopt;
  const std::string text(v);
  const auto colon = text.find(':');
  if (colon == std::string::npos) return std::nullopt;
  Fault f;
  f.kill = text.substr(0, colon) == "kill";
  f.rank = std::atoi(text.c_str() + colon + 1);
  return f;
}

/// This rank's tiles: the owners' choice, and the test's fault at the first tile.
class RankTiles final : public TileSelection {
 public:
  explicit RankTiles(const TileOwners& owners) : owners_(owners), fault_(testFault()) {}
  [[nodiscard]] bool keep(std::uint64_t code) const override { return owners_.keep(code); }
  [[nodiscard]] bool mayReach(const octomap::point3d& origin,
                              const octomap::point3d& end) const override {
    return owners_.mayReach(origin, end);
  }
  void onTile(std::uint64_t /*code*/) const override {
    if (!fault_ || fault_->rank != ranks::rank()) return;
    if (fault_->kill) std::raise(SIGKILL);
    throw Error("failed as the test asked (CELLMAP_TEST_RANK_FAULT)");
  }

 private:
  const TileOwners& owners_;
  std::optional<Fault> fault_;
};

/// An error of this rank as rank 0 reports it.
struct RankError {
  std::string message;
  Exit exit = Exit::Failed;
};
RankError rankError(int rank, const std::exception& e) {
  const auto* error = dynamic_cast<const Error*>(&e);
  RankError out;
  out.exit = error != nullptr ? error->exit() : Exit::Internal;
  if (dynamic_cast<const std::bad_alloc*>(&e) != nullptr)
    out.message = "out of memory: the tiles need more memory than this machine has";
  else
    out.message = e.what();
  out.message = ranks::name(rank) + ": " + out.message;
  return out;
}

}  // namespace

std::size_t deliverTiles(tiles::TileSet&& tiles, const octomap::OcTree& model,
                         const RankShare& share, unsigned depth, bool prune,
                         const std::filesystem::path& folder) {
  if (!folder.empty()) {
    // Written before the share is sent: once rank 0 has every share, the folder is complete.
    tiles::writeTileFolder(model, tiles, depth, prune, folder, static_cast<unsigned>(ranks::rank()),
                           static_cast<unsigned>(ranks::size()));
    tiles = tiles::TileSet();
  }
  Writer w;
  w.put(kTiles);
  w.put(static_cast<std::uint64_t>(share.tiles));
  w.put(share.estimated_updates);
  w.put(static_cast<std::uint64_t>(share.voxel_updates));
  w.put(static_cast<std::uint64_t>(share.rays_cast));
  w.put(share.seconds);
  w.put(static_cast<std::uint64_t>(tiles.tiles.size()));
  std::string records;
  for (const tiles::TileTree& t : tiles.tiles) {
    records.clear();
    tiles::appendRecords(model, t.root, records);
    w.put(static_cast<std::uint64_t>(t.code));
    w.putText(records);
  }
  tiles = tiles::TileSet();  // the records replace the nodes before the message is sent
  ranks::send(0, w.bytes());
  return w.bytes().size();
}

RanksResult buildOctreeOnRanks(const SensorCloud& cloud, const OctomapOptions& options,
                               const OctomapProgress& progress, bool tiles,
                               const std::filesystem::path& tiles_dir) {
  options.validate();
  const int me = ranks::rank(), n = ranks::size();
  const auto start = Clock::now();
  RanksResult result;
  result.octree.tree = emptyTree(options);
  octomap::OcTree& tree = *result.octree.tree;
  OctomapInsertStats& stats = result.octree.stats;
  const double max_range = options.max_range_m > 0.0 ? options.max_range_m : -1.0;
  const bool prune = options.prune || !options.lazy_eval;

  // This rank's tiles, grown; an error is kept to be reported, not thrown, until every rank has
  // been heard.
  std::optional<RankError> failure;
  tiles::TileSet mine;
  RankShare share;
  unsigned depth = 0;
  ProfileGroups groups;
  // The tile folder every rank writes into: rank 0's, sent to the others first.
  std::filesystem::path folder;
  if (tiles) {
    if (me == 0) {
      folder = tiles_dir;
      for (int r = 1; r < n; ++r) ranks::send(r, folder.string());
    } else {
      folder = ranks::receive(0);
    }
  }
  try {
    groups = checkedGroups(cloud, options.resolution_m);
    // The same depth on every rank, whatever its threads: about 4 tiles per rank along the
    // cloud's longest side per 4 threads (autoTileDepth).
    depth = tileDepth(cloud, groups, options, 4 * static_cast<std::size_t>(n));
    const TileOwners owners(cloud, groups, tree, depth, max_range, n, me);
    result.seconds_estimate = since(start);
    share.estimated_updates = owners.estimatedWork()[static_cast<std::size_t>(me)];
    const RankTiles selection(owners);
    // Only rank 0 draws progress: the others' would be the same line.
    mine = growTiles(cloud, groups, options, max_range, tree, depth, &selection, stats,
                     me == 0 ? progress : OctomapProgress{});
    share.tiles = mine.tiles.size();
    share.voxel_updates = stats.voxel_updates;
    share.rays_cast = cloud.size() - stats.rays_skipped;
    share.seconds = since(start);
    if (me != 0) {
      share.bytes_sent = deliverTiles(std::move(mine), tree, share, depth, prune, folder);
      ranks::release();
      result.octree.tree.reset();
      return result;
    }
  } catch (const std::exception& e) {
    failure = rankError(me, e);
    if (me != 0) {
      Writer w;
      w.put(kFailed);
      w.put(static_cast<std::int32_t>(failure->exit));
      w.putText(failure->message);
      ranks::send(0, w.bytes());
      ranks::release();
      // Rank 0 reports it; this rank ends quietly with its exit code.
      throw Error(failure->message, {}, failure->exit);
    }
  }

  // Rank 0's own tiles go into the folder while the others still grow or write theirs.
  if (!failure && tiles) {
    try {
      tiles::writeTileFolder(tree, mine, depth, prune, folder, 0, static_cast<unsigned>(n));
      mine = tiles::TileSet();
    } catch (const std::exception& e) {
      failure = rankError(me, e);
    }
  }
  // Rank 0: every other rank's tiles (or error), in rank order, spliced with its own.
  const auto t_merge = Clock::now();
  result.ranks.assign(static_cast<std::size_t>(n), RankShare{});
  result.ranks[0] = share;
  for (int r = 1; r < n; ++r) {
    const std::string message = ranks::receive(r);
    Reader in(message, ranks::name(r) + "'s tiles");
    RankShare& s = result.ranks[static_cast<std::size_t>(r)];
    s.bytes_sent = message.size();
    if (in.get<std::uint8_t>() == kFailed) {
      const auto exit = static_cast<Exit>(in.get<std::int32_t>());
      if (!failure) failure = RankError{std::string(in.getText()), exit};
      continue;
    }
    s.tiles = static_cast<std::size_t>(in.get<std::uint64_t>());
    s.estimated_updates = in.get<double>();
    s.voxel_updates = static_cast<std::size_t>(in.get<std::uint64_t>());
    s.rays_cast = static_cast<std::size_t>(in.get<std::uint64_t>());
    s.seconds = in.get<double>();
    const auto count = in.get<std::uint64_t>();
    if (failure) continue;  // nothing will be spliced
    for (std::uint64_t t = 0; t < count; ++t) {
      tiles::TileTree tile;
      tile.code = in.get<std::uint64_t>();
      const std::string_view records = in.getText();
      std::size_t pos = 0;
      tile.root = tiles::parseRecords(records, pos, depth, tile.nodes, in.source());
      mine.tiles.push_back(tile);
    }
  }
  ranks::release();
  if (failure) throw Error(failure->message, {}, failure->exit);
  if (tiles) {
    result.octree.tree.reset();
  } else {
    tiles::spliceTiles(std::move(mine), depth, prune, tree);
  }
  result.seconds_merge = since(t_merge);
  stats.tiles = 0;
  stats.voxel_updates = 0;
  stats.rays_skipped = 0;
  for (const RankShare& s : result.ranks) {
    stats.tiles += s.tiles;
    stats.voxel_updates += s.voxel_updates;
  }
  countProfiles(groups, stats);
  setRate(stats, since(start));
  return result;
}

}  // namespace cellmap
