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
/// OcTree::computeRayKeys(origin, end, ray) with `free(key)` called for each key it would put
/// into the ray, in order: the same Amanatides-Woo walk, with the same float/double arithmetic,
/// comparisons and stopping rules, so the keys are OctoMap's; only the choice of the axis to step
/// is written without branches (the walk's cost is mostly that branch guessed wrong), and no ray
/// is stored. Returns false where computeRayKeys does (an end beyond the keys' range).
template <class Free>
bool castRay(const octomap::OcTree& g, const octomap::point3d& origin, const octomap::point3d& end,
             const Free& free) {
  octomap::OcTreeKey key_origin, key_end;
  if (!g.coordToKeyChecked(origin, key_origin) || !g.coordToKeyChecked(end, key_end)) return false;
  if (key_origin == key_end) return true;
  free(key_origin);
  octomap::point3d direction = (end - origin);
  const float length = static_cast<float>(direction.norm());
  direction /= length;
  const double resolution = g.getResolution();
  int step[3];
  double t_max[3], t_delta[3];
  const octomap::OcTreeKey& current = key_origin;
  for (unsigned i = 0; i < 3; ++i) {
    step[i] = direction(i) > 0.0 ? 1 : direction(i) < 0.0 ? -1 : 0;
    if (step[i] != 0) {
      double border = g.keyToCoord(current[i]);
      border += static_cast<float>(step[i] * resolution * 0.5);
      t_max[i] = (border - origin(i)) / direction(i);
      t_delta[i] = resolution / std::fabs(direction(i));
    } else {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  // The walk in scalars, each step's axis and updates as selects (no branch to guess wrong).
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  octomap::key_type kx = current[0], ky = current[1], kz = current[2];
  while (true) {
    // computeRayKeys' "if (t0 < t1) dim = t0 < t2 ? 0 : 2; else dim = t1 < t2 ? 1 : 2".
    const bool x_first = tx < ty;
    const bool step_x = x_first && tx < tz;
    const bool step_y = !x_first && ty < tz;
    const bool step_z = !step_x && !step_y;
    kx = static_cast<octomap::key_type>(kx + (step_x ? step[0] : 0));
    ky = static_cast<octomap::key_type>(ky + (step_y ? step[1] : 0));
    kz = static_cast<octomap::key_type>(kz + (step_z ? step[2] : 0));
    tx = step_x ? tx + t_delta[0] : tx;
    ty = step_y ? ty + t_delta[1] : ty;
    tz = step_z ? tz + t_delta[2] : tz;
    if (kx == key_end[0] && ky == key_end[1] && kz == key_end[2]) return true;
    if (std::min(std::min(tx, ty), tz) > length) return true;
    free(octomap::OcTreeKey(kx, ky, kz));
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
  // occupied if any (computeUpdate erases the occupied voxels from its free set). A small
  // direct-mapped filter of recent voxels drops most repeats first (neighbouring rays of a fan
  // share their voxels near the sensor); it only has to be cheap, not complete.
  std::fill(scratch.recent.begin(), scratch.recent.end(), ~std::uint64_t{0});  // no key
  cells.clear();
  const auto addFree = [&](const octomap::OcTreeKey& key) {
    // The filter holds plain keys, so a repeat costs no Morton code.
    const std::uint64_t plain =
        std::uint64_t{key[0]} | std::uint64_t{key[1]} << 16 | std::uint64_t{key[2]} << 32;
    std::uint64_t& seen =
        scratch.recent[(plain * 0x9E3779B97F4A7C15ull) >> (64 - ScanScratch::kRecentBits)];
    if (seen == plain) return;
    seen = plain;
    cells.push_back(packKey(key));
  };
  for (const octomap::point3d& p : *scan) {
    // computeUpdate's tests and arithmetic, in its float/double mix, so every key is the same.
    if (max_range < 0.0 || (p - origin).norm() <= max_range) {
      castRay(geometry, origin, p, addFree);
      octomap::OcTreeKey key;
      if (geometry.coordToKeyChecked(p, key)) cells.push_back(packKey(key) | kOccupiedBit);
    } else {
      const octomap::point3d direction = (p - origin).normalized();
      const octomap::point3d new_end = origin + direction * static_cast<float>(max_range);
      castRay(geometry, origin, new_end, addFree);
    }
  }
  if (cells.empty()) return;
  radixSort(cells, scratch.sorted);
  // Merge runs of one voxel into its last (greatest) update: occupied if any was.
  std::size_t out = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i + 1 < cells.size() && (cells[i + 1] >> 1) == (cells[i] >> 1)) continue;
    cells[out++] = cells[i];
  }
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
