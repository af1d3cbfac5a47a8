#pragma once
/// Runs one stage through the framework the way the runner does — its config read from YAML,
/// its inputs checked, its outputs staged — so each stage can be tested alone.
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/registry.hpp"

namespace cellmap::test {

struct StageRun {
  nlohmann::json config;  ///< the config the stage ran with
  nlohmann::json stats;   ///< its statistics for the report
  std::vector<std::string> warnings;
  std::vector<std::filesystem::path> files;  ///< the files it wrote (in the staging folder)
};

/// Makes the stage `name` of `registry` from `yaml` (its keys, as under `- stage: name`), checks
/// that `artifacts` hold its inputs, runs it. `work_dir` receives its files; `dataset` is the
/// config's dataset folder. Config errors come out as ConfigError, exactly as from a config file
/// called "stage.yaml".
StageRun runStage(const Registry& registry, const std::string& name, const std::string& yaml,
                  Artifacts& artifacts, const std::filesystem::path& work_dir,
                  const std::filesystem::path& dataset = {});

/// Only makes the stage (reads and checks its config); for config error tests.
std::unique_ptr<Stage> makeStage(const Registry& registry, const std::string& name,
                                 const std::string& yaml);

/// The ConfigError message of making the stage from `yaml`, or "no error".
[[nodiscard]] std::string configErrorOf(const Registry& registry, const std::string& name,
                                        const std::string& yaml);

}  // namespace cellmap::test
