#pragma once
/// The export.* stages: artifacts to files every OctoMap and PCL tool opens.
#include "pipeline/registry.hpp"

namespace cellmap {
void registerExportStages(Registry& registry);
}  // namespace cellmap
