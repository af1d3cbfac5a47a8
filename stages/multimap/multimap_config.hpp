#pragma once
/// The parameters of one Multimap request (SI units), validated with errors naming the key.
#include <optional>
#include <string>
#include <vector>

#include "stages/multimap/area.hpp"

namespace cellmap::multimap {

/// What a cut leaf says about the space below it that the source never saw.
enum class UnknownPolicy {
  Keep,      ///< absent space stays absent; a cut leaf carries its subtree's maximum log-odds
  Occupied,  ///< a cut leaf whose cube is not fully covered by known source leaves is occupied
};

struct MultimapConfig {
  /// Radii of the resolution areas around every path segment, innermost first; strictly
  /// increasing, > 0, at least one (key "radii").
  std::vector<double> radii_m{0.07, 0.14, 0.25};
  /// Requested finest voxel (innermost area), m, > 0; finer than the map's resolution it is
  /// clamped to the resolution with a warning (key "min_voxel").
  double min_voxel_m = 0.04;
  /// Requested coarsest voxel (outside every area), m, >= min_voxel_m (key "max_voxel").
  double max_voxel_m = 0.30;
  /// Optional explicit voxel size per area (same order as radii; missing or empty entries are
  /// interpolated), m, > 0, <= max_voxel_m, non-decreasing outward (key "voxels").
  std::vector<std::optional<double>> voxel_m;
  /// How an area accepts a node (key "area_test").
  AreaTest area_test = AreaTest::Intersects;
  /// What cut leaves say about unknown space (key "unknown").
  UnknownPolicy unknown = UnknownPolicy::Keep;
  /// A path whose areas (its capsules of the outermost radius) nowhere reach the map's known
  /// bounding box is an error unless this is set; then the result is the map at d_out with a
  /// warning (key "allow_path_outside_map").
  bool allow_path_outside_map = false;
  /// How the error names that switch: the config key, or a command's option (`--allow-outside`).
  std::string allow_path_outside_map_name = "allow_path_outside_map";

  /// Throws ConfigError naming the key and the rule.
  void validate() const;
};

[[nodiscard]] const char* areaTestName(AreaTest test);
[[nodiscard]] const char* unknownPolicyName(UnknownPolicy policy);

}  // namespace cellmap::multimap
