#pragma once
/// Reading and writing process_path.yaml (format: datasets/README.md).
#include <cstddef>
#include <filesystem>

#include "pipeline/core/process_path.hpp"

namespace cellmap {

/// The most waypoints a process path may have.
inline constexpr std::size_t kMaxWaypoints = 100'000;

/// Reads a path: `frame: part|world`, `units: m|mm`, `waypoints: [{position, orientation?,
/// tolerance?}]`, converted to metres. Throws InputError naming file:line:key for unknown keys,
/// NaN or missing coordinates, a non-unit-able quaternion, a negative tolerance, or fewer than
/// one waypoint, or more than kMaxWaypoints.
[[nodiscard]] ProcessPath readProcessPath(const std::filesystem::path& file);

/// Writes a path in metres (atomically).
void writeProcessPath(const ProcessPath& path, const std::filesystem::path& file);

}  // namespace cellmap
