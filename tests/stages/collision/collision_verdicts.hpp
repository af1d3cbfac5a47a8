#pragma once
/// Our engine's verdicts beside FCL's on one tree, with every reported obstacle checked.
#include <octomap/OcTree.h>

#include <cstddef>
#include <string>
#include <vector>

#include "stages/collision/shapes.hpp"

namespace cellmap::collision::test {

struct VerdictComparison {
  std::size_t queries = 0;
  std::size_t collisions = 0;     ///< by FCL
  std::size_t disagreements = 0;  ///< our verdict differs from FCL's
  /// Our reported voxel is not an occupied leaf of the tree touching the shape.
  std::size_t bad_voxels = 0;
  std::string first_disagreement;  ///< readable, for the failure message
  std::vector<bool> verdicts;      ///< FCL's, one per shape
};

/// Queries every shape on its own with both engines.
[[nodiscard]] VerdictComparison compareWithFcl(const octomap::OcTree& tree,
                                               const std::vector<Shape>& shapes);

}  // namespace cellmap::collision::test
