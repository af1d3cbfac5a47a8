#pragma once
/// The filter.* stages: SensorCloud in, SensorCloud out, every surviving point keeping its ray.
#include "pipeline/registry.hpp"

namespace cellmap {
void registerFilteringStages(Registry& registry);
}  // namespace cellmap
