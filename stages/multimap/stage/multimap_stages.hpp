#pragma once
/// The multimap.* stage and export.multimap: the pipeline's face of the Multimap library, which
/// itself knows nothing of the pipeline (so this adapter lives in its own target).
#include <nlohmann/json.hpp>

#include "pipeline/artifacts.hpp"
#include "pipeline/registry.hpp"
#include "stages/mapping/mapping_stages.hpp"
#include "stages/multimap/multimap.hpp"

namespace cellmap {

template <>
struct ArtifactTraits<multimap::Multimap> {
  static constexpr const char* name = "Multimap";
  static std::size_t count(const multimap::Multimap& m) { return m.tree ? m.tree->size() : 0; }
};

/// The statistics as JSON (report.json, multimap_stats.json, `cellmap multimap --json`).
[[nodiscard]] nlohmann::json toJson(const multimap::Multimap& m);

void registerMultimapStages(Registry& registry);

}  // namespace cellmap
