#pragma once
/// Tiles shared out among the ranks of an MPI run, by estimated work, the same on every rank.
///
/// The estimate is a coarse pass over the rays: every eighth ray of a profile (from its sensor
/// origin to its point, cut at max_range) is sampled every tile edge, and each sample adds its
/// share of the ray's length, in voxels, to the tile it falls in (the voxels a ray updates are
/// about its length in voxels); its end adds one. The grid's tiles are then ordered as columns
/// along the axis the rays run along most (the columns in Morton order of the other two axes, so
/// near columns are mostly near) and cut into one run of equal estimated work per rank: each
/// rank's tiles are a few compact blocks of whole columns, so most rays reach one rank's tiles
/// only and the other ranks skip them. (Largest first to the least loaded rank balances as well
/// but scatters every rank's tiles over the cell: every rank then casts every ray.) Every tile of
/// the grid has one owner; a tile outside it (none can hold a voxel) goes to rank code mod ranks.
///
/// Whether a ray can reach one of a rank's tiles: the ray cut into pieces of about a tile edge,
/// each piece's bounding box widened by one voxel (a point on a tile's face may key into either
/// tile, OctoMap's discretize casts to voxel centres) against a summed table of the rank's tiles
/// over the cloud's tile grid: eight lookups a piece.
#include <octomap/OcTree.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "pipeline/core/sensor_cloud.hpp"
#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/tiled_insert.hpp"

namespace cellmap {

class TileOwners final : public TileSelection {
 public:
  /// The owners of the tiles at `depth` among `ranks` ranks, as rank `me` sees them (every rank
  /// computes the same). `model`: a tree of the map's resolution (asked only for keys).
  TileOwners(const SensorCloud& cloud, const ProfileGroups& groups, const octomap::OcTree& model,
             unsigned depth, double max_range, int ranks, int me);

  [[nodiscard]] bool keep(std::uint64_t code) const override { return owner(code) == me_; }
  [[nodiscard]] bool mayReach(const octomap::point3d& origin,
                              const octomap::point3d& end) const override;

  /// The rank that grows the tile of `code`.
  [[nodiscard]] int owner(std::uint64_t code) const;
  /// Per rank: the estimated voxel updates of its tiles, and how many tiles it was given.
  [[nodiscard]] const std::vector<double>& estimatedWork() const { return work_; }
  [[nodiscard]] const std::vector<std::size_t>& tilesGiven() const { return given_; }
  /// Whether the tile grid was small enough for the estimate (at most kMaxGridCells tiles over
  /// the cloud's box): if not, tiles go round robin by code and every ray is cast on every rank.
  [[nodiscard]] bool estimated() const { return !owner_.empty(); }

  static constexpr std::size_t kMaxGridCells = std::size_t{1} << 22;

 private:
  /// The tile coordinate (voxel key >> (16 - depth)) of a coordinate, clamped to the grid.
  [[nodiscard]] int tileIndex(double coordinate, unsigned axis) const;
  [[nodiscard]] std::size_t cell(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(dims_[1]) +
            static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(dims_[0]) +
           static_cast<std::size_t>(x);
  }

  /// Whether the box [lo, hi], one voxel wider, holds one of this rank's tiles.
  [[nodiscard]] bool boxReaches(const double lo[3], const double hi[3]) const;

  double resolution_;
  double edge_;  ///< a tile's edge, m
  unsigned depth_;
  int ranks_, me_;
  int lo_[3] = {0, 0, 0};            ///< the grid's first tile coordinate per axis
  int dims_[3] = {0, 0, 0};          ///< tiles per axis
  std::vector<std::int32_t> owner_;  ///< per grid cell; empty: no grid
  /// (dims + 1)^3 prefix sums of "owned by me" over the grid.
  std::vector<std::uint32_t> mine_;
  std::vector<double> work_;
  std::vector<std::size_t> given_;
};

}  // namespace cellmap
