#pragma once
/// The closed table of every stage cellmap has (STYLE 5).
#include "pipeline/registry.hpp"

namespace cellmap {
/// Registers every stage family's stages.
void registerAllStages(Registry& registry);
}  // namespace cellmap
