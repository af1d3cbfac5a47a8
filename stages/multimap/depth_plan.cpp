#include "stages/multimap/depth_plan.hpp"

#include <algorithm>
#include <cmath>

namespace cellmap::multimap {

double voxelSizeAtDepth(double resolution_m, int depth) {
  return std::ldexp(resolution_m, kTreeDepth - depth);
}

int depthForVoxelSize(double size_m, double resolution_m) {
  // log2 of an exact power-of-two ratio may come out a hair below the integer (0.0256 / 0.0032):
  // round first when within a relative 1e-9 of an integer.
  const double l = std::log2(size_m / resolution_m);
  const double r = std::round(l);
  const double level = std::abs(l - r) < 1e-9 ? r : std::floor(l);
  const double d = kTreeDepth - level;
  return static_cast<int>(std::clamp(d, 0.0, static_cast<double>(kTreeDepth)));
}

int DepthPlan::maxAreaDepth() const {
  return area_depths.empty() ? d_out : *std::max_element(area_depths.begin(), area_depths.end());
}

DepthPlan planDepths(double resolution_m, double min_voxel_m, double max_voxel_m, std::size_t areas,
                     const std::vector<std::optional<double>>& area_voxel_m) {
  DepthPlan plan;
  plan.resolution_m = resolution_m;
  plan.d_min = depthForVoxelSize(min_voxel_m, resolution_m);
  plan.d_out = depthForVoxelSize(max_voxel_m, resolution_m);
  const double k = static_cast<double>(areas);
  int inner = plan.d_min;
  for (std::size_t i = 0; i < areas; ++i) {
    int d;
    if (i < area_voxel_m.size() && area_voxel_m[i]) {
      d = depthForVoxelSize(*area_voxel_m[i], resolution_m);
    } else {
      const double x = plan.d_min - static_cast<double>(i) * (plan.d_min - plan.d_out) / k;
      // Halves go to the finer (larger) depth; the tolerance absorbs 13 − 1.5 = 11.4999….
      d = static_cast<int>(std::floor(x + 0.5 + 1e-9));
    }
    d = std::max(std::min(d, inner), plan.d_out);
    plan.area_depths.push_back(d);
    inner = d;
  }
  return plan;
}

}  // namespace cellmap::multimap
