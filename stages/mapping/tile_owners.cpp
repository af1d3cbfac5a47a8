#include "stages/mapping/tile_owners.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "stages/mapping/scan_update.hpp"

namespace cellmap {

namespace {
/// Every kStride-th point of a profile stands for its neighbours in the estimate: the rays of a
/// line profile's neighbouring points cross nearly the same tiles.
constexpr std::size_t kStride = 8;
}  // namespace

int TileOwners::tileIndex(double coordinate, unsigned axis) const {
  const double key = std::clamp(std::floor(coordinate / resolution_) + 32768.0, 0.0, 65535.0);
  const int tile = static_cast<int>(key) >> (kMaxTileDepth - static_cast<int>(depth_));
  return std::clamp(tile - lo_[axis], 0, std::max(dims_[axis] - 1, 0));
}

TileOwners::TileOwners(const SensorCloud& cloud, const ProfileGroups& groups,
                       const octomap::OcTree& model, unsigned depth, double max_range, int ranks,
                       int me)
    : resolution_(model.getResolution()),
      edge_(resolution_ * static_cast<double>(1 << (kMaxTileDepth - static_cast<int>(depth)))),
      depth_(depth),
      ranks_(std::max(ranks, 1)),
      me_(me),
      work_(static_cast<std::size_t>(ranks_), 0.0),
      given_(static_cast<std::size_t>(ranks_), 0) {
  // The grid: the tiles of the box of the points and the sensor origins, one voxel wider.
  Eigen::Vector3d lo, hi;
  rayBox(cloud, groups, lo, hi);
  if (!(lo.array() <= hi.array()).all()) return;
  std::size_t cells = 1;
  for (unsigned a = 0; a < 3; ++a) {
    lo_[a] = 0;
    dims_[a] = 1 << 16;  // tileIndex() unclamped by the grid while it is being sized
    const int first = tileIndex(lo[a] - resolution_, a);
    const int last = tileIndex(hi[a] + resolution_, a);
    lo_[a] = first;
    dims_[a] = last - first + 1;
    cells *= static_cast<std::size_t>(dims_[a]);
  }
  if (cells > kMaxGridCells) {
    for (int& d : dims_) d = 0;
    return;
  }
  // The coarse pass: each sampled ray's length in voxels, by the tiles it crosses.
  std::vector<double> estimate(cells, 0.0);
  const auto add = [&](const Eigen::Vector3d& at, double voxels) {
    estimate[cell(tileIndex(at.x(), 0), tileIndex(at.y(), 1), tileIndex(at.z(), 2))] += voxels;
  };
  Eigen::Vector3d along = Eigen::Vector3d::Zero();  // the rays' summed extent per axis
  for (std::size_t p = 0; p < cloud.profiles.size(); ++p) {
    if (groups.count(p) == 0) continue;
    const Eigen::Vector3d origin = cloud.profiles[p].origin();
    for (std::size_t n = groups.begin[p]; n < groups.begin[p + 1]; n += kStride) {
      const std::size_t stands_for = std::min(kStride, groups.begin[p + 1] - n);
      Eigen::Vector3d end = cloud.points[groups.order[n]].cast<double>();
      double length = (end - origin).norm();
      bool hit = true;
      if (max_range > 0.0 && length > max_range) {
        end = origin + (end - origin) * (max_range / length);
        length = max_range;
        hit = false;
      }
      along += (end - origin).cwiseAbs() * static_cast<double>(stands_for);
      const auto samples = static_cast<std::size_t>(std::max(1.0, std::ceil(length / edge_)));
      const double share = length / resolution_ / static_cast<double>(samples) * stands_for;
      for (std::size_t i = 0; i < samples; ++i)
        add(origin + (end - origin) * ((static_cast<double>(i) + 0.5) / samples), share);
      if (hit) add(end, static_cast<double>(stands_for));
    }
  }
  // Columns of tiles along the axis the rays run along most, the columns in Morton order of the
  // other two axes (near columns are near in it), cut into runs of equal estimated work, one a
  // rank: a rank's tiles are a few compact blocks of whole columns, so that most rays reach the
  // tiles of one rank only and the others need not cast them.
  int w = 0;
  along.maxCoeff(&w);
  const int u = w == 0 ? 1 : 0, v = w == 2 ? 1 : 2;
  owner_.assign(cells, 0);
  std::vector<std::pair<std::uint64_t, std::size_t>> order;
  order.reserve(cells);
  double total = 0.0;
  for (int z = 0; z < dims_[2]; ++z)
    for (int y = 0; y < dims_[1]; ++y)
      for (int x = 0; x < dims_[0]; ++x) {
        const std::size_t c = cell(x, y, z);
        const int at[3] = {x, y, z};
        std::uint64_t column = 0;
        for (unsigned bit = 0; bit < 16; ++bit)
          column |= (static_cast<std::uint64_t>(at[u] >> bit & 1) << (2 * bit)) |
                    (static_cast<std::uint64_t>(at[v] >> bit & 1) << (2 * bit + 1));
        order.emplace_back(column << 16 | static_cast<std::uint64_t>(at[w]), c);
        total += estimate[c];
      }
  std::sort(order.begin(), order.end());
  const double share = total / ranks_;
  double before = 0.0;
  for (const auto& [key, c] : order) {
    // The rank whose run holds the middle of this tile's work (no estimate at all: round robin).
    const int rank = share > 0.0 ? static_cast<int>((before + estimate[c] / 2.0) / share)
                                 : static_cast<int>(c % static_cast<std::size_t>(ranks_));
    const auto r = static_cast<std::size_t>(std::clamp(rank, 0, ranks_ - 1));
    owner_[c] = static_cast<std::int32_t>(r);
    before += estimate[c];
    work_[r] += estimate[c];
    if (estimate[c] > 0.0) ++given_[r];
  }
  // Summed "mine" over the grid, one row and column of zeros in front.
  const auto sx = static_cast<std::size_t>(dims_[0]) + 1,
             sy = static_cast<std::size_t>(dims_[1]) + 1,
             sz = static_cast<std::size_t>(dims_[2]) + 1;
  mine_.assign(sx * sy * sz, 0);
  const auto at = [&](std::size_t x, std::size_t y, std::size_t z) -> std::uint32_t& {
    return mine_[(z * sy + y) * sx + x];
  };
  for (std::size_t z = 1; z < sz; ++z)
    for (std::size_t y = 1; y < sy; ++y)
      for (std::size_t x = 1; x < sx; ++x) {
        const bool is_mine = owner_[cell(static_cast<int>(x - 1), static_cast<int>(y - 1),
                                         static_cast<int>(z - 1))] == me_;
        at(x, y, z) = (is_mine ? 1u : 0u) + at(x - 1, y, z) + at(x, y - 1, z) + at(x, y, z - 1) -
                      at(x - 1, y - 1, z) - at(x - 1, y, z - 1) - at(x, y - 1, z - 1) +
                      at(x - 1, y - 1, z - 1);
      }
}

int TileOwners::owner(std::uint64_t code) const {
  const auto x = static_cast<int>(detail::gatherBits(code)) - lo_[0];
  const auto y = static_cast<int>(detail::gatherBits(code >> 1)) - lo_[1];
  const auto z = static_cast<int>(detail::gatherBits(code >> 2)) - lo_[2];
  if (estimated() && x >= 0 && y >= 0 && z >= 0 && x < dims_[0] && y < dims_[1] && z < dims_[2])
    return owner_[cell(x, y, z)];
  return static_cast<int>(code % static_cast<std::uint64_t>(ranks_));
}

bool TileOwners::boxReaches(const double lo[3], const double hi[3]) const {
  std::size_t a[3], b[3];
  for (unsigned i = 0; i < 3; ++i) {
    a[i] = static_cast<std::size_t>(tileIndex(lo[i] - resolution_, i));
    b[i] = static_cast<std::size_t>(tileIndex(hi[i] + resolution_, i)) + 1;
  }
  const auto sx = static_cast<std::size_t>(dims_[0]) + 1,
             sy = static_cast<std::size_t>(dims_[1]) + 1;
  const auto s = [&](std::size_t x, std::size_t y, std::size_t z) {
    return static_cast<std::int64_t>(mine_[(z * sy + y) * sx + x]);
  };
  const std::int64_t count = s(b[0], b[1], b[2]) - s(a[0], b[1], b[2]) - s(b[0], a[1], b[2]) -
                             s(b[0], b[1], a[2]) + s(a[0], a[1], b[2]) + s(a[0], b[1], a[2]) +
                             s(b[0], a[1], a[2]) - s(a[0], a[1], a[2]);
  return count > 0;
}

bool TileOwners::mayReach(const octomap::point3d& origin, const octomap::point3d& end) const {
  if (!estimated()) return true;
  // The ray in pieces of about a tile edge, each piece's box (one voxel wider) tested: the union
  // covers the ray, and a long diagonal ray's one box would hold many tiles it never crosses.
  const double o[3] = {origin(0), origin(1), origin(2)};
  const double d[3] = {end(0) - o[0], end(1) - o[1], end(2) - o[2]};
  const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  const int pieces = static_cast<int>(std::clamp(std::ceil(length / edge_), 1.0, 64.0));
  for (int k = 0; k < pieces; ++k) {
    const double t0 = static_cast<double>(k) / pieces, t1 = static_cast<double>(k + 1) / pieces;
    double lo[3], hi[3];
    for (unsigned i = 0; i < 3; ++i) {
      const double p0 = o[i] + d[i] * t0, p1 = k + 1 == pieces ? o[i] + d[i] : o[i] + d[i] * t1;
      lo[i] = std::min(p0, p1);
      hi[i] = std::max(p0, p1);
    }
    if (boxReaches(lo, hi)) return true;
  }
  return false;
}

}  // namespace cellmap
