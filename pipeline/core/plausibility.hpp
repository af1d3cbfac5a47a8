#pragma once
/// Plausibility of sizes, for the warnings that name a likely unit mistake (README "Units"):
/// millimetre data read as metres spans kilometres, a voxel typed in the wrong unit holds the
/// whole cloud, a path in metres labelled mm shrinks to a speck.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace cellmap {

/// No robot cell is larger: a cloud or mesh beyond this was most likely read in the wrong unit.
inline constexpr double kLargestCellM = 100.0;

/// A length for messages: "5 um" below 0.1 mm, "350 mm" below 1 m, "1.25 m" from 1 m, at most 4
/// significant digits.
[[nodiscard]] std::string lengthText(double metres);

/// The largest edge of the points' bounding box, m (0 for fewer than two points).
[[nodiscard]] double largestExtent(const std::vector<Eigen::Vector3f>& points);
[[nodiscard]] double largestExtent(const std::vector<Eigen::Vector3d>& points);

/// "WHAT spans 226 m, more than any robot cell (100 m): were its coordinates millimetres? HINT",
/// or nullopt when the extent is plausible.
[[nodiscard]] std::optional<std::string> implausibleExtent(double extent_m, const std::string& what,
                                                           const std::string& hint);

/// "KEY 200 mm is more than a quarter of the cloud's extent (350 mm): WHAT; was 200 um or
/// 0.2 mm meant?", or nullopt when the voxel is below a quarter of the extent.
[[nodiscard]] std::optional<std::string> coarseVoxel(double voxel_m, double extent_m,
                                                     const std::string& key,
                                                     const std::string& what);

}  // namespace cellmap
