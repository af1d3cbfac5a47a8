#pragma once
/// A demonstration path for a map that comes without one (tests, benchmark): waypoints at evenly
/// spaced points of the diagonal of the occupied leaves' bounding box at its mid-height, each
/// moved to the nearest occupied leaf centre, so the path runs through the map's occupied space.
#include <octomap/OcTree.h>

#include "pipeline/core/process_path.hpp"

namespace cellmap::multimap {

/// `waypoints` >= 1 waypoints (one pass over the leaves). Empty path for a map without occupied
/// leaves.
[[nodiscard]] ProcessPath pathThroughOccupiedSpace(const octomap::OcTree& tree,
                                                   std::size_t waypoints);

}  // namespace cellmap::multimap
