#include "stages/profiles/point_file.hpp"

#include <cmath>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/io/pcd.hpp"
#include "pipeline/io/ply.hpp"

namespace cellmap {
namespace {

/// The points of a file with `n` point slots: NaN in a coordinate is no return (dropped); an
/// infinite coordinate, or a kept point's origin that is not finite, is refused.
template <typename PointAt, typename OriginAt>
PointFile finitePoints(std::size_t n, PointAt point_at, bool with_origins, OriginAt origin_at,
                       double scale, const Location& at) {
  PointFile out;
  out.points.reserve(n);
  if (with_origins) out.origins.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = point_at(i);
    if (p.hasNaN()) continue;
    if (!p.allFinite())
      throw InputError("point " + std::to_string(i) +
                           " has an infinite coordinate (NaN is the only 'no return')",
                       at);
    out.points.push_back(scale * p);
    if (!with_origins) continue;
    const Eigen::Vector3d o = origin_at(i);
    if (!o.allFinite())
      throw InputError(
          "point " + std::to_string(i) + " has a non-finite sensor origin (vp_x vp_y vp_z)", at);
    out.origins.push_back(scale * o);
  }
  return out;
}

/// A PCD through cellmap's own reader (pipeline/io/pcd.hpp): x y z of any numeric type, one
/// value each.
PointFile readPcdPoints(const std::filesystem::path& file, double scale, const Location& at) {
  const io::PcdCloud pcd = io::readPcd(file);
  const auto x = pcd.scalar("x");
  const auto y = pcd.scalar("y");
  const auto z = pcd.scalar("z");
  if (!x || !y || !z) throw InputError("has no fields x y z", at);
  const auto vx = pcd.scalar("vp_x");
  const auto vy = pcd.scalar("vp_y");
  const auto vz = pcd.scalar("vp_z");
  const bool with_origins = vx && vy && vz;
  return finitePoints(
      static_cast<std::size_t>(pcd.size()),
      [&](std::size_t i) { return Eigen::Vector3d((*x)[i], (*y)[i], (*z)[i]); }, with_origins,
      [&](std::size_t i) { return Eigen::Vector3d((*vx)[i], (*vy)[i], (*vz)[i]); }, scale, at);
}

/// A PLY through cellmap's own reader (pipeline/io/ply.hpp; PCL's aborts on some hostile
/// headers): its vertices' x y z of any type, and vp_x vp_y vp_z where all three are there.
PointFile readPlyPoints(const std::filesystem::path& file, double scale, const Location& at) {
  const io::PlyCloud ply = io::readPlyCloud(file);
  const bool with_origins = !ply.origins.empty();
  return finitePoints(
      ply.points.size(), [&](std::size_t i) { return ply.points[i]; }, with_origins,
      [&](std::size_t i) { return ply.origins[i]; }, scale, at);
}

}  // namespace

PointFile readPointFile(const std::filesystem::path& file, double scale) {
  const Location at{file.string(), std::nullopt, {}};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(std::filesystem::exists(file, ec) ? "is not a regular file" : "no such file",
                     at);
  const std::string ext = lowerExtension(file);
  PointFile out;
  if (ext == ".pcd")
    out = readPcdPoints(file, scale, at);
  else if (ext == ".ply")
    out = readPlyPoints(file, scale, at);
  else
    throw InputError("expected a .pcd or .ply point cloud", at);
  if (out.points.empty()) throw InputError("holds no finite point", at);
  return out;
}

std::vector<Eigen::Vector3d> readPoints(const std::filesystem::path& file, double scale) {
  return readPointFile(file, scale).points;
}

}  // namespace cellmap
