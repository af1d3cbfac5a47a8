#include "stages/mapping/scan_update.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stages/mapping/octree_splice.hpp"

namespace cellmap {

namespace {
constexpr unsigned kInitialBits = 10;

/// Sorts cells (49 significant bits) by LSD radix sort in 11-bit digits, skipping the digits that
/// all cells share (the high bits of a profile's voxels mostly agree). `tmp` is scratch.
void radixSort(std::vector<PackedCell>& cells, std::vector<PackedCell>& tmp) {
  constexpr unsigned kBits = 11, kDigits = 5;  // 55 >= 49 bits
  constexpr std::size_t kBuckets = std::size_t{1} << kBits;
  static thread_local std::vector<std::uint32_t> counts(kDigits * kBuckets);
  std::fill(counts.begin(), counts.end(), 0u);
  for (const PackedCell c : cells)
    for (unsigned d = 0; d < kDigits; ++d)
      ++counts[d * kBuckets + ((c >> (d * kBits)) & (kBuckets - 1))];
  tmp.resize(cells.size());
  for (unsigned d = 0; d < kDigits; ++d) {
    std::uint32_t* count = &counts[d * kBuckets];
    if (count[(cells.front() >> (d * kBits)) & (kBuckets - 1)] == cells.size()) continue;
    std::uint32_t offset = 0;
    for (std::size_t b = 0; b < kBuckets; ++b) {
      const std::uint32_t n = count[b];
      count[b] = offset;
      offset += n;
    }
    for (const PackedCell c : cells) tmp[count[(c >> (d * kBits)) & (kBuckets - 1)]++] = c;
    cells.swap(tmp);
  }
}
/// The bits of a PackedCell that hold the key of axis i (0: x, 1: y, 2: z).
constexpr PackedCell axisBits(unsigned i) { return PackedCell{0x249249249249ull} << (1 + i); }

/// OcTree::computeRayKeys(origin, end, ray) with `free(cell)` called for each key it would put
/// into the ray, in order, as a PackedCell (a free update): the same Amanatides-Woo walk, with
/// the same float/double arithmetic, comparisons and stopping rules, so the keys are OctoMap's;
/// no ray is stored. The key is kept as its Morton code, one part per axis (each axis' bits of the
/// cell), so a step updates one part by the classic masked add and a listed voxel costs no
/// packing. Returns false where computeRayKeys does (an end beyond the keys' range).
template <class Free>
bool castRay(const octomap::OcTree& g, const octomap::point3d& origin, const octomap::point3d& end,
             const Free& free) {
  octomap::OcTreeKey key_origin, key_end;
  if (!g.coordToKeyChecked(origin, key_origin) || !g.coordToKeyChecked(end, key_end)) return false;
  if (key_origin == key_end) return true;
  const PackedCell cell_origin = packKey(key_origin), cell_end = packKey(key_end);
  free(cell_origin);
  octomap::point3d direction = (end - origin);
  const float length = static_cast<float>(direction.norm());
  direction /= length;
  const double resolution = g.getResolution();
  double t_max[3], t_delta[3];
  // Axis i's part of the cell and its step: part = ((part | fill) + add) & bits. Up, the other
  // axes' bits set let the carry cross them; down, the borrow crosses them as zeros; no step: +0.
  PackedCell part[3], fill[3], add[3];
  const octomap::OcTreeKey& current = key_origin;
  for (unsigned i = 0; i < 3; ++i) {
    const int step = direction(i) > 0.0 ? 1 : direction(i) < 0.0 ? -1 : 0;
    part[i] = cell_origin & axisBits(i);
    fill[i] = step > 0 ? ~axisBits(i) : 0;
    add[i] = step > 0 ? 1 : step < 0 ? ~PackedCell{0} : 0;
    if (step != 0) {
      double border = g.keyToCoord(current[i]);
      border += static_cast<float>(step * resolution * 0.5);
      t_max[i] = (border - origin(i)) / direction(i);
      t_delta[i] = resolution / std::fabs(direction(i));
    } else {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  // The walk in scalars. Its branches are left to the predictor: they take the comparisons off
  // the chain of dependent instructions from one step to the next (selects measured slower).
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  PackedCell x = part[0], y = part[1], z = part[2];
  const double range = length;
  while (true) {
    // computeRayKeys' "if (t0 < t1) dim = t0 < t2 ? 0 : 2; else dim = t1 < t2 ? 1 : 2".
    if (tx < ty && tx < tz) {
      x = ((x | fill[0]) + add[0]) & axisBits(0);
      tx += t_delta[0];
    } else if (!(tx < ty) && ty < tz) {
      y = ((y | fill[1]) + add[1]) & axisBits(1);
      ty += t_delta[1];
    } else {
      z = ((z | fill[2]) + add[2]) & axisBits(2);
      tz += t_delta[2];
    }
    const PackedCell cell = x | y | z;
    if (cell == cell_end) return true;
    if (std::min(std::min(tx, ty), tz) > range) return true;
    free(cell);
  }
}

}  // namespace

CellIndex::CellIndex() : slots_(std::size_t{1} << kInitialBits), shift_(64 - kInitialBits) {}

void CellIndex::clear() {
  size_ = 0;
  if (++current_ != 0) return;
  // The generation wrapped around (after 4 G clears): forget the old marks for real.
  for (Slot& s : slots_) s.generation = 0;
  current_ = 1;
}

std::uint32_t& CellIndex::insert(PackedCell key, std::uint32_t value, bool& inserted) {
  if ((size_ + 1) * 2 > slots_.size()) grow();
  const std::size_t mask = slots_.size() - 1;
  // Fibonacci hashing: the top bits of key * 2^64 / phi spread neighbouring keys apart.
  std::size_t i = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  while (true) {
    Slot& s = slots_[i];
    if (s.generation != current_) {
      s = Slot{key, value, current_};
      ++size_;
      inserted = true;
      return s.value;
    }
    if (s.key == key) {
      inserted = false;
      return s.value;
    }
    i = (i + 1) & mask;
  }
}

void CellIndex::grow() {
  std::vector<Slot> old(slots_.size() * 2);
  old.swap(slots_);
  --shift_;
  const std::uint32_t generation = current_;
  current_ = 1;
  for (Slot& s : slots_) s.generation = 0;
  size_ = 0;
  bool inserted = false;
  for (const Slot& s : old)
    if (s.generation == generation) insert(s.key, s.value, inserted);
}

void computeScanUpdate(const octomap::OcTree& geometry, const std::vector<octomap::point3d>& points,
                       const octomap::point3d& origin, double max_range, bool discretize,
                       ScanScratch& scratch, std::vector<PackedCell>& cells) {
  CellIndex& index = scratch.index;
  bool inserted = false;
  const std::vector<octomap::point3d>* scan = &points;
  if (discretize) {
    // computeDiscreteUpdate: one ray to the centre of each distinct end voxel, in first-hit order.
    index.clear();
    scratch.discrete.clear();
    for (const octomap::point3d& p : points) {
      const octomap::OcTreeKey key = geometry.coordToKey(p);
      index.insert(packKey(key), 0, inserted);
      if (inserted) scratch.discrete.push_back(geometry.keyToCoord(key));
    }
    scan = &scratch.discrete;
  }

  // Every ray's voxels and every end voxel go into one list, sorted and merged: sorting brings
  // a voxel's updates together, free before occupied, and the merge keeps one update per voxel,
  // occupied if any (computeUpdate erases the occupied voxels from its free set). A
  // direct-mapped filter of recent voxels drops most repeats first (neighbouring rays of a fan
  // share their voxels near the sensor); it only has to be cheap, not complete: each repeat it
  // lets through costs its place in the sort.
  std::fill(scratch.recent.begin(), scratch.recent.end(), ~std::uint64_t{0});  // no cell
  std::vector<PackedCell>& cast = scratch.cast;
  cast.clear();
  const auto addFree = [&](PackedCell cell) {
    PackedCell& seen =
        scratch.recent[(cell * 0x9E3779B97F4A7C15ull) >> (64 - ScanScratch::kRecentBits)];
    if (seen == cell) return;
    seen = cell;
    cast.push_back(cell);
  };
  for (const octomap::point3d& p : *scan) {
    // computeUpdate's tests and arithmetic, in its float/double mix, so every key is the same.
    if (max_range < 0.0 || (p - origin).norm() <= max_range) {
      castRay(geometry, origin, p, addFree);
      octomap::OcTreeKey key;
      if (geometry.coordToKeyChecked(p, key)) cast.push_back(packKey(key) | kOccupiedBit);
    } else {
      const octomap::point3d direction = (p - origin).normalized();
      const octomap::point3d new_end = origin + direction * static_cast<float>(max_range);
      castRay(geometry, origin, new_end, addFree);
    }
  }
  cells.clear();
  if (cast.empty()) return;
  radixSort(cast, scratch.sorted);
  // Merge runs of one voxel into its last (greatest) update, occupied if any was, straight into
  // `cells` (no copy of the scratch list left behind); without a branch to guess wrong.
  const std::size_t n = cast.size();
  cells.resize(n);
  std::size_t out = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    cells[out] = cast[i];
    out += ((cast[i + 1] ^ cast[i]) >> 1) != 0 ? 1 : 0;
  }
  cells[out++] = cast[n - 1];
  cells.resize(out);
}

TreeUpdater::TreeUpdater(octomap::OcTree& tree)
    : tree_(&tree),
      model_(tree),
      hit_(static_cast<float>(tree.getProbHitLog())),
      miss_(static_cast<float>(tree.getProbMissLog())),
      clamp_min_(static_cast<float>(tree.getClampingThresMinLog())),
      clamp_max_(static_cast<float>(tree.getClampingThresMaxLog())) {}

TreeUpdater::TreeUpdater(const octomap::OcTree& model, octomap::OcTreeNode*& root,
                         unsigned root_depth, std::size_t& nodes)
    : model_(model),
      subtree_root_(&root),
      subtree_nodes_(&nodes),
      root_depth_(root_depth),
      hit_(static_cast<float>(model.getProbHitLog())),
      miss_(static_cast<float>(model.getProbMissLog())),
      clamp_min_(static_cast<float>(model.getClampingThresMinLog())),
      clamp_max_(static_cast<float>(model.getClampingThresMaxLog())) {}

octomap::OcTreeNode* TreeUpdater::createChild(octomap::OcTreeNode* node, unsigned child) {
  if (tree_ != nullptr) return tree_->createNodeChild(node, child);
  ++*subtree_nodes_;
  return splice::createChild(*node, child);
}

void TreeUpdater::expand(octomap::OcTreeNode* node) {
  for (unsigned i = 0; i < 8; ++i) createChild(node, i)->copyData(*node);
}

octomap::OcTreeNode* TreeUpdater::leaf(PackedCell cell, bool& existed) {
  existed = true;
  unsigned depth = root_depth_;
  const std::uint64_t code = cell >> 1;
  if (have_path_) {
    // The nodes down to depth d are shared with the previous voxel iff the top d three-bit groups
    // of their Morton codes agree (all of a subtree's cells share the groups above its root).
    const std::uint64_t diff = code ^ (last_ >> 1);
    if (diff == 0) return path_[kDepth];
    const unsigned highest = 63u - static_cast<unsigned>(__builtin_clzll(diff));
    depth = kDepth - 1 - highest / 3;
  } else if (tree_ != nullptr) {
    path_[0] = tree_->getRoot();
  } else {
    if (*subtree_root_ == nullptr) {
      *subtree_root_ = new octomap::OcTreeNode();
      ++*subtree_nodes_;
      existed = false;
    }
    path_[root_depth_] = *subtree_root_;
  }
  for (; depth < kDepth; ++depth) {
    octomap::OcTreeNode* node = path_[depth];
    // OctoMap's computeChildIdx: x, y, z bits of this level as bits 0, 1, 2.
    const unsigned child = static_cast<unsigned>(code >> (3 * (kDepth - 1 - depth))) & 7u;
    if (model_.nodeChildExists(node, child)) {
      path_[depth + 1] = model_.getNodeChild(node, child);
    } else if (existed && !model_.nodeHasChildren(node)) {
      // A leaf above the leaf depth that was there before this update: a pruned node (the tiled
      // method prunes tiles between batches; every other node on a grown path has a child).
      // OctoMap's updateNode expands it into eight children of its value and descends.
      expand(node);
      path_[depth + 1] = model_.getNodeChild(node, child);
    } else {
      path_[depth + 1] = createChild(node, child);
      existed = false;
    }
  }
  last_ = cell;
  have_path_ = true;
  return path_[kDepth];
}

void TreeUpdater::update(PackedCell cell, std::uint32_t times) {
  const bool occupied = (cell & kOccupiedBit) != 0;
  if (tree_ != nullptr && tree_->getRoot() == nullptr) {
    // Only OctoMap can plant a tree's root: let it make the first update.
    tree_->updateNode(unpackKey(cell), occupied, true);
    if (--times == 0) return;
  }
  bool existed = false;
  octomap::OcTreeNode* node = leaf(cell, existed);
  const float change = occupied ? hit_ : miss_;
  for (; times > 0; --times, existed = true) {
    // updateNode's early exit: an existing voxel already clamped in the update's direction.
    if (existed && ((change >= 0 && node->getLogOdds() >= clamp_max_) ||
                    (change <= 0 && node->getLogOdds() <= clamp_min_)))
      return;
    model_.updateNodeLogOdds(node, change);
  }
}

void TreeUpdater::apply(const PackedCell* begin, const PackedCell* end) {
  for (const PackedCell* cell = begin; cell != end; ++cell) update(*cell, 1);
}

void TreeUpdater::applyHits(PackedCell cell, std::uint32_t hits) {
  if (hits > 0) update(cell | kOccupiedBit, hits);
}

}  // namespace cellmap
