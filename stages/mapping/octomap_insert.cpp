#include "stages/mapping/octomap_insert.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <vector>

#include "pipeline/core/error.hpp"

namespace cellmap {

namespace {
[[noreturn]] void badOption(const std::string& key, double value, const std::string& rule) {
  std::ostringstream msg;
  msg << "must be " << rule << ", got " << value;
  throw ConfigError(msg.str(), Location{{}, {}, key});
}
bool inOpen(double v, double lo, double hi) { return v > lo && v < hi; }
}  // namespace

void OctomapOptions::validate() const {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m))
    badOption("resolution", resolution_m, "> 0");
  if (!std::isfinite(max_range_m)) badOption("max_range", max_range_m, "finite (<= 0: unlimited)");
  if (!inOpen(prob_hit, 0.5, 1.0)) badOption("prob_hit", prob_hit, "in (0.5, 1)");
  if (!inOpen(prob_miss, 0.0, 0.5)) badOption("prob_miss", prob_miss, "in (0, 0.5)");
  if (!inOpen(clamping_min, 0.0, 1.0)) badOption("clamping_min", clamping_min, "in (0, 1)");
  if (!inOpen(clamping_max, clamping_min, 1.0))
    badOption("clamping_max", clamping_max, "in (clamping_min, 1)");
  if (!inOpen(occupancy_threshold, 0.0, 1.0))
    badOption("occupancy_threshold", occupancy_threshold, "in (0, 1)");
  // Outside (clamping_min, clamping_max) nothing could ever become occupied, or everything would.
  if (!inOpen(occupancy_threshold, clamping_min, clamping_max))
    badOption("occupancy_threshold", occupancy_threshold,
              "between clamping_min and clamping_max, or no voxel could change its state");
}

void checkKeyRange(const SensorCloud& cloud, double resolution_m) {
  // OctoMap's 16-bit keys reach +-resolution * 2^15 around the origin; beyond, it drops rays
  // with a warning per point. Refuse instead, naming the resolution that would fit.
  double extent = 0.0;
  for (const auto& p : cloud.points) extent = std::max(extent, double(p.cwiseAbs().maxCoeff()));
  for (const auto& info : cloud.profiles)
    extent = std::max(extent, info.origin().cwiseAbs().maxCoeff());
  const double reach = resolution_m * 32768.0 * (1.0 - 1e-6);
  if (extent < reach) return;
  std::ostringstream msg;
  msg << "the cloud and its sensor origins reach " << extent << " m from the world origin, but an "
      << "OctoMap at " << resolution_m * 1e3 << " mm covers only +-" << resolution_m * 32768.0
      << " m; use a resolution of at least " << std::ceil(extent / 32768.0 * 1e7) / 1e4 << " mm";
  throw ConfigError(msg.str(), Location{{}, {}, "resolution"});
}

OctomapResult buildOctree(const SensorCloud& cloud, const OctomapOptions& options,
                          const OctomapProgress& progress) {
  options.validate();
  checkConsistent(cloud);
  checkKeyRange(cloud, options.resolution_m);
  const auto start = std::chrono::steady_clock::now();

  OctomapResult result;
  result.tree = std::make_unique<octomap::OcTree>(options.resolution_m);
  octomap::OcTree& tree = *result.tree;
  tree.setProbHit(options.prob_hit);
  tree.setProbMiss(options.prob_miss);
  tree.setClampingThresMin(options.clamping_min);
  tree.setClampingThresMax(options.clamping_max);
  tree.setOccupancyThres(options.occupancy_threshold);

  // Group the points by profile with a counting sort (stable: input order within a profile).
  const std::size_t n_profiles = cloud.profiles.size();
  std::vector<std::size_t> begin(n_profiles + 1, 0);
  for (const auto p : cloud.profile) ++begin[p + 1];
  for (std::size_t p = 0; p < n_profiles; ++p) begin[p + 1] += begin[p];
  std::vector<std::uint32_t> order(cloud.size());
  {
    std::vector<std::size_t> next(begin.begin(), begin.end() - 1);
    for (std::size_t i = 0; i < cloud.size(); ++i)
      order[next[cloud.profile[i]]++] = static_cast<std::uint32_t>(i);
  }

  const double max_range = options.max_range_m > 0.0 ? options.max_range_m : -1.0;
  auto& stats = result.stats;
  octomap::Pointcloud scan;
  for (std::size_t p = 0; p < n_profiles; ++p) {
    const std::size_t count = begin[p + 1] - begin[p];
    if (count == 0) {
      ++stats.profiles_empty;
    } else {
      const Eigen::Vector3d origin = cloud.profiles[p].origin();
      if (!origin.allFinite())
        throw Error("profile " + std::to_string(p) + " has a non-finite sensor origin");
      const octomap::point3d sensor_origin(static_cast<float>(origin.x()),
                                           static_cast<float>(origin.y()),
                                           static_cast<float>(origin.z()));
      scan.clear();
      scan.reserve(count);
      for (std::size_t n = begin[p]; n < begin[p + 1]; ++n) {
        const Eigen::Vector3f& q = cloud.points[order[n]];
        scan.push_back(q.x(), q.y(), q.z());
        if (max_range > 0.0 && (q.cast<double>() - origin).norm() > max_range)
          ++stats.points_beyond_range;
      }
      tree.insertPointCloud(scan, sensor_origin, max_range, options.lazy_eval, options.discretize);
      ++stats.profiles_inserted;
      stats.points_inserted += count;
    }
    if (progress) progress(p + 1, n_profiles);
  }
  tree.updateInnerOccupancy();
  if (options.prune) tree.prune();

  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stats.points_per_second =
      stats.seconds > 0.0 ? static_cast<double>(stats.points_inserted) / stats.seconds : 0.0;
  return result;
}

}  // namespace cellmap
