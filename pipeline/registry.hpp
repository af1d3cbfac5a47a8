#pragma once
/// The closed table of stages by name (`family.variant`, STYLE 5). Each stage family registers
/// its stages in one function; `registerAllStages` (stages/all_stages.hpp) calls them all.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/config.hpp"
#include "pipeline/stage.hpp"

namespace cellmap {

struct StageInfo {
  std::string name;  ///< "filter.voxel_grid"
  std::string doc;   ///< one line
  std::function<std::vector<FieldInfo>()> describe;
  /// Reads the config (throws ConfigError), returns the stage and the config it will run with.
  std::function<std::unique_ptr<Stage>(ConfigReader&, nlohmann::json& config_used)> make;
  /// A stage made from the default config, to list its ports.
  std::function<std::unique_ptr<Stage>()> make_default;
};

/// For a stage class S with `using Config = ...;` and a constructor `explicit S(Config)`.
template <class S>
[[nodiscard]] StageInfo stageInfo(std::string name, std::string doc) {
  using Config = typename S::Config;
  StageInfo info;
  info.name = std::move(name);
  info.doc = std::move(doc);
  info.describe = [] { return describeConfig<Config>(); };
  info.make = [](ConfigReader& reader, nlohmann::json& used) -> std::unique_ptr<Stage> {
    Config config = readConfig<Config>(reader);
    used = dumpConfig(config);
    return std::make_unique<S>(std::move(config));
  };
  info.make_default = []() -> std::unique_ptr<Stage> {
    const Config defaults;  // a named object: GCC 12 misreads a Config{} temporary's vectors
    return std::make_unique<S>(defaults);
  };
  return info;
}

class Registry {
 public:
  /// Throws if the name is taken or not of the form family.variant.
  void add(StageInfo info);
  /// The stage, or nullptr.
  [[nodiscard]] const StageInfo* find(const std::string& name) const;
  /// The stage, or a ConfigError at `where` listing the names that exist.
  [[nodiscard]] const StageInfo& get(const std::string& name, const Location& where) const;
  [[nodiscard]] const std::vector<StageInfo>& all() const { return stages_; }
  [[nodiscard]] std::vector<std::string> names() const;

 private:
  std::vector<StageInfo> stages_;
};

}  // namespace cellmap
