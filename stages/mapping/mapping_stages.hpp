#pragma once
/// The map.* stages: a SensorCloud in, an octomap::OcTree out.
#include <octomap/OcTree.h>

#include "pipeline/artifacts.hpp"
#include "pipeline/registry.hpp"

namespace cellmap {

template <>
struct ArtifactTraits<octomap::OcTree> {
  static constexpr const char* name = "OcTree";
  static std::size_t count(const octomap::OcTree& tree) { return tree.size(); }
};

void registerMappingStages(Registry& registry);

}  // namespace cellmap
