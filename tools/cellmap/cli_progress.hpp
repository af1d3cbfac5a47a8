#pragma once
/// Progress of the commands that run outside a pipeline (localize, multimap, check, stats,
/// import): a ProgressLine on stderr per long step, none with --quiet.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <string>

#include "pipeline/progress.hpp"
#include "stages/mapping/octree_io.hpp"

namespace cellmap::cli {

/// Whether a command shows progress: not with --quiet (only warnings and errors).
[[nodiscard]] inline bool showProgress() { return spdlog::should_log(spdlog::level::info); }

/// An OctoMap file read (checked, then built) under a progress line `label`.
[[nodiscard]] inline std::unique_ptr<octomap::OcTree> readMapShowingProgress(
    const std::filesystem::path& map, const std::string& label) {
  ProgressLine line(label, showProgress());
  line.start();
  auto tree = readOctree(map, line.callback());
  line.finish();
  return tree;
}

}  // namespace cellmap::cli
