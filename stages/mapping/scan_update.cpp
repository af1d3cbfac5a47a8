#include "stages/mapping/scan_update.hpp"

#include <algorithm>

namespace cellmap {

namespace {
constexpr unsigned kInitialBits = 10;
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

  index.clear();
  cells.clear();
  const auto addFree = [&](const octomap::KeyRay& ray) {
    for (const octomap::OcTreeKey& key : ray) {
      index.insert(packKey(key), static_cast<std::uint32_t>(cells.size()), inserted);
      if (inserted) cells.push_back(packKey(key));
    }
  };
  octomap::KeyRay& ray = scratch.ray;
  for (const octomap::point3d& p : *scan) {
    // computeUpdate's tests and arithmetic, in its float/double mix, so every key is the same.
    if (max_range < 0.0 || (p - origin).norm() <= max_range) {
      if (geometry.computeRayKeys(origin, p, ray)) addFree(ray);
      octomap::OcTreeKey key;
      if (geometry.coordToKeyChecked(p, key)) {
        // Occupied wins over free within a scan (computeUpdate erases such voxels from the free
        // set): flag the voxel wherever it first appeared.
        const std::uint32_t at =
            index.insert(packKey(key), static_cast<std::uint32_t>(cells.size()), inserted);
        if (inserted) cells.push_back(packKey(key));
        cells[at] |= kOccupiedBit;
      }
    } else {
      const octomap::point3d direction = (p - origin).normalized();
      const octomap::point3d new_end = origin + direction * static_cast<float>(max_range);
      if (geometry.computeRayKeys(origin, new_end, ray)) addFree(ray);
    }
  }
}

TreeUpdater::TreeUpdater(octomap::OcTree& tree)
    : tree_(tree),
      hit_(static_cast<float>(tree.getProbHitLog())),
      miss_(static_cast<float>(tree.getProbMissLog())),
      clamp_min_(static_cast<float>(tree.getClampingThresMinLog())),
      clamp_max_(static_cast<float>(tree.getClampingThresMaxLog())) {}

octomap::OcTreeNode* TreeUpdater::leaf(const octomap::OcTreeKey& key, bool& existed) {
  existed = true;
  unsigned depth = 0;
  if (have_path_) {
    // The nodes down to depth d are shared with the previous key iff the top d bits of all three
    // key components agree.
    const unsigned diff =
        static_cast<unsigned>((key[0] ^ last_[0]) | (key[1] ^ last_[1]) | (key[2] ^ last_[2]));
    if (diff == 0) return path_[kDepth];
    depth = static_cast<unsigned>(__builtin_clz(diff)) - (32 - kDepth);
  } else {
    path_[0] = tree_.getRoot();
  }
  for (; depth < kDepth; ++depth) {
    octomap::OcTreeNode* node = path_[depth];
    const unsigned child = octomap::computeChildIdx(key, static_cast<int>(kDepth - 1 - depth));
    if (tree_.nodeChildExists(node, child)) {
      path_[depth + 1] = tree_.getNodeChild(node, child);
    } else {
      // Never a pruned leaf to expand: this tree is not pruned while it grows, so every inner node
      // has a child.
      path_[depth + 1] = tree_.createNodeChild(node, child);
      existed = false;
    }
  }
  last_ = key;
  have_path_ = true;
  return path_[kDepth];
}

void TreeUpdater::update(const octomap::OcTreeKey& key, bool occupied, std::uint32_t times) {
  if (tree_.getRoot() == nullptr) {
    // Only OctoMap can plant the root: let it make the first update.
    tree_.updateNode(key, occupied, true);
    if (--times == 0) return;
  }
  bool existed = false;
  octomap::OcTreeNode* node = leaf(key, existed);
  const float change = occupied ? hit_ : miss_;
  for (; times > 0; --times, existed = true) {
    // updateNode's early exit: an existing voxel already clamped in the update's direction.
    if (existed && ((change >= 0 && node->getLogOdds() >= clamp_max_) ||
                    (change <= 0 && node->getLogOdds() <= clamp_min_)))
      return;
    tree_.updateNodeLogOdds(node, change);
  }
}

void TreeUpdater::apply(const std::vector<PackedCell>& cells) {
  for (const PackedCell cell : cells) update(unpackKey(cell), (cell & kOccupiedBit) != 0, 1);
}

void TreeUpdater::applyHits(PackedCell cell, std::uint32_t hits) {
  if (hits > 0) update(unpackKey(cell), true, hits);
}

}  // namespace cellmap
