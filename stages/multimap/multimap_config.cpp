#include "stages/multimap/multimap_config.hpp"

#include <cmath>
#include <sstream>

#include "pipeline/core/error.hpp"

namespace cellmap::multimap {

namespace {

[[noreturn]] void fail(const std::string& key, const std::string& message) {
  throw ConfigError(message, Location{{}, {}, key});
}

std::string str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

void MultimapConfig::validate() const {
  if (radii_m.empty()) fail("radii", "needs at least one radius");
  for (std::size_t i = 0; i < radii_m.size(); ++i) {
    if (!std::isfinite(radii_m[i]) || radii_m[i] <= 0.0)
      fail("radii", "must be > 0, got " + str(radii_m[i]) + " at index " + std::to_string(i));
    if (i > 0 && radii_m[i] <= radii_m[i - 1])
      fail("radii",
           "must be strictly increasing, got " + str(radii_m[i - 1]) + " then " + str(radii_m[i]));
  }
  if (!std::isfinite(min_voxel_m) || min_voxel_m <= 0.0)
    fail("min_voxel", "must be > 0, got " + str(min_voxel_m));
  if (!std::isfinite(max_voxel_m) || max_voxel_m <= 0.0)
    fail("max_voxel", "must be > 0, got " + str(max_voxel_m));
  if (max_voxel_m < min_voxel_m)
    fail("max_voxel", "must be >= min_voxel (" + str(min_voxel_m) + "), got " + str(max_voxel_m));
  if (voxel_m.size() > radii_m.size())
    fail("voxels", "has " + std::to_string(voxel_m.size()) + " entries for " +
                       std::to_string(radii_m.size()) + " radii");
  std::optional<double> inner;
  for (std::size_t i = 0; i < voxel_m.size(); ++i) {
    if (!voxel_m[i]) continue;
    const double v = *voxel_m[i];
    if (!std::isfinite(v) || v <= 0.0)
      fail("voxels", "must be > 0, got " + str(v) + " at index " + std::to_string(i));
    if (v > max_voxel_m)
      fail("voxels", "must be <= max_voxel (" + str(max_voxel_m) + "), got " + str(v) +
                         " at index " + std::to_string(i));
    if (inner && v < *inner)
      fail("voxels", "must not get finer outward, got " + str(*inner) + " then " + str(v));
    inner = v;
  }
}

const char* areaTestName(AreaTest test) {
  return test == AreaTest::Intersects ? "intersects" : "center";
}

const char* unknownPolicyName(UnknownPolicy policy) {
  return policy == UnknownPolicy::Keep ? "keep" : "occupied";
}

}  // namespace cellmap::multimap
