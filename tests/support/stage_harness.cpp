#include "tests/support/stage_harness.hpp"

#include <gtest/gtest.h>

namespace cellmap::test {

namespace {
std::unique_ptr<Stage> make(const Registry& registry, const std::string& name,
                            const std::string& yaml, nlohmann::json& used) {
  static const ConfigSource source("stage.yaml");
  YAML::Node node = yaml.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::Load(yaml);
  const StageInfo& info = registry.get(name, Location{"stage.yaml", std::nullopt, "stage"});
  ConfigReader reader(YamlNode(node, "stage.yaml"), source, "stages[0] (" + name + ")", "stages[0]",
                      std::filesystem::current_path());
  return info.make(reader, used);
}
}  // namespace

std::unique_ptr<Stage> makeStage(const Registry& registry, const std::string& name,
                                 const std::string& yaml) {
  nlohmann::json used;
  return make(registry, name, yaml, used);
}

std::string configErrorOf(const Registry& registry, const std::string& name,
                          const std::string& yaml) {
  try {
    (void)makeStage(registry, name, yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

StageRun runStage(const Registry& registry, const std::string& name, const std::string& yaml,
                  Artifacts& artifacts, const std::filesystem::path& work_dir,
                  const std::filesystem::path& dataset) {
  StageRun run;
  auto stage = make(registry, name, yaml, run.config);
  for (const auto& in : stage->inputs())
    if (!artifacts.has(in.name))
      throw Error("test set-up: stage " + name + " needs the artifact '" + in.name + "'");
  StageContext context(artifacts, dataset, work_dir, {});
  stage->run(context);
  for (const auto& out : stage->outputs())
    EXPECT_TRUE(artifacts.has(out.name)) << name << " did not produce '" << out.name << "'";
  run.stats = context.stats();
  run.warnings = context.warnings();
  for (const auto& f : context.outputs()) run.files.push_back(work_dir / f);
  return run;
}

}  // namespace cellmap::test
