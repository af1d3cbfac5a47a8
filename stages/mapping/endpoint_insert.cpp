#include "stages/mapping/endpoint_insert.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include "pipeline/core/error.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/mapping/scan_update.hpp"

namespace cellmap {

void EndpointOptions::validate() const {
  const auto bad = [](const char* key, double value, const char* rule) {
    std::ostringstream msg;
    msg << "must be " << rule << ", got " << value;
    throw ConfigError(msg.str(), Location{{}, {}, key});
  };
  if (!(resolution_m >= kMinResolution_m && resolution_m <= kMaxResolution_m))
    bad("resolution", resolution_m, "in [1 um, 100 m]");
  if (!std::isfinite(max_range_m)) bad("max_range", max_range_m, "finite (<= 0: unlimited)");
  if (!(prob_hit > 0.5 && prob_hit < 1.0)) bad("prob_hit", prob_hit, "in (0.5, 1)");
  if (!(clamping_max > 0.5 && clamping_max < 1.0)) bad("clamping_max", clamping_max, "in (0.5, 1)");
  if (!(occupancy_threshold > 0.0 && occupancy_threshold < clamping_max))
    bad("occupancy_threshold", occupancy_threshold,
        "in (0, clamping_max), or no voxel could become occupied");
}

OctomapResult buildEndpointOctree(const SensorCloud& cloud, const EndpointOptions& options,
                                  const OctomapProgress& progress) {
  options.validate();
  const ProfileGroups groups = checkedGroups(cloud, options.resolution_m);
  const auto start = std::chrono::steady_clock::now();
  OctomapResult result;
  OctomapOptions model;  // no miss is ever applied: its probability and clamping do not matter
  model.resolution_m = options.resolution_m;
  model.prob_hit = options.prob_hit;
  model.clamping_max = options.clamping_max;
  model.occupancy_threshold = options.occupancy_threshold;
  result.tree = emptyTree(model);
  octomap::OcTree& tree = *result.tree;
  const double max_range = options.max_range_m > 0.0 ? options.max_range_m : -1.0;

  // Count the profiles that hit each voxel (a voxel once per profile, as insertPointCloud's
  // occupied set). Hits commute, so applying a voxel's count at once is applying them in order.
  CellIndex in_profile, in_map;
  std::vector<PackedCell> cells;
  std::vector<std::uint32_t> hits;
  bool inserted = false;
  auto& stats = result.stats;
  const std::size_t n_profiles = cloud.profiles.size();
  for (std::size_t p = 0; p < n_profiles; ++p) {
    const std::size_t count = groups.count(p);
    if (count == 0) {
      ++stats.profiles_empty;
    } else {
      ++stats.profiles_inserted;
      stats.points_inserted += count;
      const octomap::point3d origin = sensorOrigin(cloud.profiles[p]);
      in_profile.clear();
      for (std::size_t n = groups.begin[p]; n < groups.begin[p + 1]; ++n) {
        const Eigen::Vector3f& q = cloud.points[groups.order[n]];
        const octomap::point3d point(q.x(), q.y(), q.z());
        // insertPointCloud's own range test, in its float arithmetic.
        if (max_range > 0.0 && (point - origin).norm() > max_range) {
          ++stats.points_beyond_range;
          continue;
        }
        octomap::OcTreeKey key;
        if (!tree.coordToKeyChecked(point, key)) continue;
        const PackedCell cell = packKey(key);
        in_profile.insert(cell, 0, inserted);
        if (!inserted) continue;
        const std::uint32_t at =
            in_map.insert(cell, static_cast<std::uint32_t>(cells.size()), inserted);
        if (inserted) {
          cells.push_back(cell);
          hits.push_back(0);
        }
        ++hits[at];
      }
    }
    if (progress) progress(p + 1, n_profiles);
  }

  // In the tree's depth-first order, so that each descent starts from the previous voxel's path.
  std::vector<std::pair<PackedCell, std::uint32_t>> sorted(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) sorted[i] = {cells[i], hits[i]};
  std::sort(sorted.begin(), sorted.end());
  TreeUpdater updater(tree);
  for (const auto& [cell, count] : sorted) updater.applyHits(cell, count);
  finishBuild(tree, options.prune,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
              stats);
  return result;
}

}  // namespace cellmap
