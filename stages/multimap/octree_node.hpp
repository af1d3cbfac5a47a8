#pragma once
/// Where an octree node is: its lower-corner key and depth, and its closed cube in metres. The
/// builder, the reference and the guarantee checks all compute cubes through this one function, so
/// the three agree bit for bit on which cube touches which area.
#include <octomap/OcTreeKey.h>

#include <Eigen/Core>
#include <cstdint>

#include "stages/multimap/depth_plan.hpp"

namespace cellmap::multimap {

/// A node of a depth-16 OctoMap tree: the key of its lower corner (low bits below the depth are
/// zero) and its depth (0 = root).
struct NodeId {
  octomap::OcTreeKey key{0, 0, 0};
  int depth = 0;

  /// Child i in OctoMap's order (bit 0 = x, bit 1 = y, bit 2 = z).
  [[nodiscard]] NodeId child(unsigned i) const {
    const auto offset = static_cast<octomap::key_type>(1u << (kTreeDepth - 1 - depth));
    NodeId c{key, depth + 1};
    for (unsigned j = 0; j < 3; ++j) {
      if (i & (1u << j)) c.key[j] = static_cast<octomap::key_type>(c.key[j] + offset);
    }
    return c;
  }
  /// A unique 64-bit code (depth and key) for maps and sets.
  [[nodiscard]] std::uint64_t code() const {
    return (static_cast<std::uint64_t>(depth) << 48) | (std::uint64_t{key[0]} << 32) |
           (std::uint64_t{key[1]} << 16) | std::uint64_t{key[2]};
  }
};

/// The node that an OctoMap iterator reports (centre key, depth), as a NodeId.
[[nodiscard]] inline NodeId nodeIdFromCenterKey(const octomap::OcTreeKey& center, int depth) {
  const auto mask = static_cast<octomap::key_type>(~((1u << (kTreeDepth - depth)) - 1u));
  return {octomap::OcTreeKey(static_cast<octomap::key_type>(center[0] & mask),
                             static_cast<octomap::key_type>(center[1] & mask),
                             static_cast<octomap::key_type>(center[2] & mask)),
          depth};
}

/// The closed cube of a node, m.
struct NodeBox {
  Eigen::Vector3d min;
  Eigen::Vector3d max;
};

/// The cube of `id` in a tree of leaf size `resolution_m` (OctoMap's key 32768 is coordinate 0).
[[nodiscard]] inline NodeBox nodeBox(const NodeId& id, double resolution_m) {
  const double size = voxelSizeAtDepth(resolution_m, id.depth);
  NodeBox b;
  for (int j = 0; j < 3; ++j) {
    b.min[j] = (static_cast<double>(id.key[j]) - 32768.0) * resolution_m;
    b.max[j] = b.min[j] + size;
  }
  return b;
}

}  // namespace cellmap::multimap
