#pragma once
/// The depth plan (DESIGN.md, "The Multimap"): which octree depth each resolution area and the
/// space outside every area get.
#include <optional>
#include <vector>

namespace cellmap::multimap {

/// The deepest level of an OctoMap tree.
inline constexpr int kTreeDepth = 16;

/// Edge of a node at `depth`: res · 2^(16 − depth), m.
[[nodiscard]] double voxelSizeAtDepth(double resolution_m, int depth);

/// The smallest depth whose voxel is not larger than `size_m`: 16 − floor(log2(size / res)),
/// clamped to 0…16 (exact powers of two land on their own depth despite rounding).
[[nodiscard]] int depthForVoxelSize(double size_m, double resolution_m);

/// Depths chosen for one Multimap.
struct DepthPlan {
  double resolution_m = 0.0;     ///< leaf size of the source tree
  int d_min = kTreeDepth;        ///< depth of the requested finest voxel, d(s_min)
  int d_out = 0;                 ///< depth outside every area, d(s_max)
  std::vector<int> area_depths;  ///< depth of area i, 0 = innermost; non-increasing outward

  /// Voxel edge at depth d of this plan's tree, m.
  [[nodiscard]] double voxelSize(int depth) const { return voxelSizeAtDepth(resolution_m, depth); }
  /// The deepest depth any area asks for (d_out when there are no areas).
  [[nodiscard]] int maxAreaDepth() const;
};

/// The plan for k = radii count areas: area i gets round(d_min − i·(d_min − d_out)/k), halves to
/// the finer depth, never finer than area i − 1 and never coarser than d_out; an area with an
/// explicit voxel size gets d(that size) instead. Arguments are assumed valid
/// (MultimapConfig::validate()); sizes below the resolution clamp to depth 16.
[[nodiscard]] DepthPlan planDepths(double resolution_m, double min_voxel_m, double max_voxel_m,
                                   std::size_t areas,
                                   const std::vector<std::optional<double>>& area_voxel_m = {});

}  // namespace cellmap::multimap
