#include "pipeline/core/plausibility.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cellmap {
namespace {

template <typename V>
double extentOf(const std::vector<V>& points) {
  if (points.size() < 2) return 0.0;
  V lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return static_cast<double>((hi - lo).maxCoeff());
}

}  // namespace

std::string lengthText(double metres) {
  char buffer[48];
  if (metres != 0.0 && std::abs(metres) < 1e-4)
    std::snprintf(buffer, sizeof buffer, "%.4g um", metres * 1e6);
  else if (std::abs(metres) < 1.0)
    std::snprintf(buffer, sizeof buffer, "%.4g mm", metres * 1e3);
  else
    std::snprintf(buffer, sizeof buffer, "%.4g m", metres);
  return buffer;
}

double largestExtent(const std::vector<Eigen::Vector3f>& points) { return extentOf(points); }
double largestExtent(const std::vector<Eigen::Vector3d>& points) { return extentOf(points); }

std::optional<std::string> implausibleExtent(double extent_m, const std::string& what,
                                             const std::string& hint) {
  if (!(extent_m > kLargestCellM)) return std::nullopt;
  return what + " spans " + lengthText(extent_m) + ", more than any robot cell (" +
         lengthText(kLargestCellM) + "): were its coordinates millimetres? " + hint;
}

std::optional<std::string> coarseVoxel(double voxel_m, double extent_m, const std::string& key,
                                       const std::string& what) {
  if (!(extent_m > 0.0) || voxel_m * 4.0 <= extent_m) return std::nullopt;
  return key + " " + lengthText(voxel_m) + " is more than a quarter of the cloud's extent (" +
         lengthText(extent_m) + "): " + what + "; was " + lengthText(voxel_m * 1e-3) + " meant?";
}

}  // namespace cellmap
