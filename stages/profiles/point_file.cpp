#include "stages/profiles/point_file.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <optional>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/core/plausibility.hpp"
#include "pipeline/io/pcd.hpp"
#include "pipeline/io/ply.hpp"

namespace cellmap {
namespace {

/// Refuses a file with some but not all of the three origin fields: a sensor origin is all three.
void checkOriginFields(bool vx, bool vy, bool vz, const Location& at) {
  if ((vx || vy || vz) && !(vx && vy && vz)) {
    std::string missing;
    for (const auto& [has, name] : {std::pair{vx, "vp_x"}, {vy, "vp_y"}, {vz, "vp_z"}})
      if (!has) missing += (missing.empty() ? "" : " ") + std::string(name);
    throw InputError("has some of the sensor-origin fields vp_x vp_y vp_z but not " + missing +
                         ": an origin needs all three",
                     at);
  }
}

/// The points of a file with `n` point slots: NaN in a coordinate is no return (dropped); an
/// infinite coordinate, or a kept point's origin or time that is not finite, is refused.
template <typename PointAt, typename OriginAt, typename TimeAt>
PointFile finitePoints(std::size_t n, PointAt point_at, bool with_origins, OriginAt origin_at,
                       bool with_times, TimeAt time_at, double scale, const Location& at) {
  PointFile out;
  out.slots = n;
  out.points.reserve(n);
  out.index.reserve(n);
  if (with_origins) out.origins.reserve(n);
  if (with_times) out.times.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = point_at(i);
    if (p.hasNaN()) continue;
    if (!p.allFinite())
      throw InputError("point " + std::to_string(i) +
                           " has an infinite coordinate (NaN is the only 'no return')",
                       at);
    out.points.push_back(scale * p);
    out.index.push_back(i);
    if (with_times) {
      const double t = time_at(i);
      if (!std::isfinite(t))
        throw InputError("point " + std::to_string(i) + " has a time that is not finite", at);
      out.times.push_back(t);
    }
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
PointFile readPcdPoints(const std::filesystem::path& file, const PointFileOptions& options,
                        const Location& at) {
  const io::PcdCloud pcd = io::readPcd(file);
  const auto x = pcd.scalar("x");
  const auto y = pcd.scalar("y");
  const auto z = pcd.scalar("z");
  if (!x || !y || !z) throw InputError("has no fields x y z", at);
  const auto vx = pcd.scalar("vp_x");
  const auto vy = pcd.scalar("vp_y");
  const auto vz = pcd.scalar("vp_z");
  checkOriginFields(vx.has_value(), vy.has_value(), vz.has_value(), at);
  std::optional<io::PcdColumn> t;
  if (!options.time_field.empty()) {
    t = pcd.scalar(options.time_field);
    if (!t)
      throw InputError("has no field '" + options.time_field + "' (" + options.time_key +
                           ": the per-point time to look the sensor pose up in the trajectory)",
                       at);
  }
  const bool with_origins = vx && vy && vz;
  return finitePoints(
      static_cast<std::size_t>(pcd.size()),
      [&](std::size_t i) { return Eigen::Vector3d((*x)[i], (*y)[i], (*z)[i]); }, with_origins,
      [&](std::size_t i) { return Eigen::Vector3d((*vx)[i], (*vy)[i], (*vz)[i]); }, t.has_value(),
      [&](std::size_t i) { return (*t)[i]; }, options.scale, at);
}

/// A PLY through cellmap's own reader (pipeline/io/ply.hpp; PCL's aborts on some hostile
/// headers): its vertices' x y z of any type, and vp_x vp_y vp_z where all three are there.
PointFile readPlyPoints(const std::filesystem::path& file, const PointFileOptions& options,
                        const Location& at) {
  const io::PlyCloud ply = io::readPlyCloud(file, options.time_field);
  const auto has = [&](const char* name) {
    for (const auto& p : ply.vertex_properties)
      if (p == name) return true;
    return false;
  };
  checkOriginFields(has("vp_x"), has("vp_y"), has("vp_z"), at);
  const bool with_times = !options.time_field.empty();
  if (with_times && ply.extra.size() != ply.points.size())
    throw InputError("has no vertex property '" + options.time_field + "' (" + options.time_key +
                         ": the per-point time to look the sensor pose up in the trajectory)",
                     at);
  const bool with_origins = !ply.origins.empty();
  return finitePoints(
      ply.points.size(), [&](std::size_t i) { return ply.points[i]; }, with_origins,
      [&](std::size_t i) { return ply.origins[i]; }, with_times,
      [&](std::size_t i) { return ply.extra[i]; }, options.scale, at);
}

}  // namespace

PointFile readPointFile(const std::filesystem::path& file, const PointFileOptions& options) {
  const Location at{file.string(), std::nullopt, {}};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(std::filesystem::exists(file, ec) ? "is not a regular file" : "no such file",
                     at);
  const std::string ext = lowerExtension(file);
  PointFile out;
  if (ext == ".pcd")
    out = readPcdPoints(file, options, at);
  else if (ext == ".ply")
    out = readPlyPoints(file, options, at);
  else
    throw InputError("expected a .pcd or .ply point cloud", at);
  if (out.points.empty())
    throw InputError(out.slots == 0 ? "holds no finite point: the cloud is empty"
                                    : "holds no finite point: all " + std::to_string(out.slots) +
                                          " are NaN (no return)",
                     at);
  if (const auto w = implausibleExtent(largestExtent(out.points), file.string(),
                                       "If so, give the command's --units mm (render: "
                                       "--cloud-units mm)."))
    spdlog::warn("{}", *w);
  return out;
}

PointFile readPointFile(const std::filesystem::path& file, double scale) {
  PointFileOptions options;
  options.scale = scale;
  return readPointFile(file, options);
}

std::vector<Eigen::Vector3d> readPoints(const std::filesystem::path& file, double scale) {
  return readPointFile(file, scale).points;
}

}  // namespace cellmap
