#pragma once
/// The profiles.* stages: a dataset folder in, a world-frame SensorCloud out.
#include "pipeline/artifacts.hpp"
#include "pipeline/registry.hpp"
#include "stages/profiles/dataset.hpp"

namespace cellmap {

template <>
struct ArtifactTraits<Dataset> {
  static constexpr const char* name = "Dataset";
  static std::size_t count(const Dataset& d) { return d.passes.size(); }
};

void registerProfilesStages(Registry& registry);

}  // namespace cellmap
