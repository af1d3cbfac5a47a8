#pragma once
/// Loading a pipeline config into a validated plan, and running it.
///
/// A config:
///   dataset: ../datasets/box_on_pallet   # optional; relative to this file
///   output: ../out/default               # relative to this file
///   stages:
///     - stage: filter.voxel_grid
///       leaf_size: 1 mm
///
/// The whole plan is checked before any stage runs: every key of every stage is read and
/// validated, and every stage's inputs must be produced by an earlier stage.
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/registry.hpp"

namespace cellmap {

/// The top level of a pipeline config (besides `stages`).
struct PipelineConfig {
  std::filesystem::path dataset;
  std::filesystem::path output;
  std::string name;
  void visit(FieldVisitor& v);
  void check(ConfigCheck& c) const;
};

struct PlannedStage {
  int index = 0;
  std::string name;
  std::string label;  ///< "stages[3] (filter.voxel_grid)"
  std::unique_ptr<Stage> stage;
  nlohmann::json config;  ///< the config it runs with
};

struct Plan {
  std::filesystem::path config_file;
  std::vector<std::string> overrides;  ///< as given, "key=value"
  std::string name;                    ///< `name:`, or the config file's stem
  std::filesystem::path dataset;       ///< empty if the config names none
  std::filesystem::path output;
  std::vector<PlannedStage> stages;
};

/// Reads and validates a config. `overrides` are "key=value" with key `dataset`, `output`,
/// `<stage name>.<key>` or `stages[N].<key>`; value is YAML. `output` (if set) replaces the
/// config's output folder. Throws ConfigError/InputError naming file:line and key.
[[nodiscard]] Plan loadPlan(const Registry& registry, const std::filesystem::path& config_file,
                            const std::vector<std::string>& overrides = {},
                            const std::optional<std::filesystem::path>& output = std::nullopt);

struct RunOptions {
  bool show_progress = true;  ///< progress on a terminal (never when stderr is not a TTY)
};

/// What a run's judging stages (StageContext::judge) concluded.
enum class Verdict {
  Unchecked,  ///< no stage judged (the config has no plan.check_path)
  Pass,       ///< every judging stage passed
  Fail,       ///< at least one did not: exit code 5 (Exit::VerdictFail)
};
/// "unchecked", "pass", "fail": report.json's `verdict`.
[[nodiscard]] const char* verdictName(Verdict v);

struct RunResult {
  Verdict verdict = Verdict::Unchecked;
  std::vector<std::string> judgements;  ///< "stage: summary", in stage order
  nlohmann::json report;
  std::filesystem::path report_file;
  std::vector<std::filesystem::path> outputs;  ///< this run's files in the output folder
};

/// Runs every stage in order, holding the output folder's lock from the start (a second run into
/// the same folder stops at once: OutputError, exit 3). Stages write into a staging folder beside
/// the output folder; when all have succeeded, report.json (which names manifest.json) is added
/// and the whole folder is committed at once with its manifest (pipeline/output_folder.hpp): the
/// earlier outputs that this run does not make stay, a failed run's report.failed.json goes. If a
/// stage or the commit fails, nothing in the output folder is replaced; the failure report goes
/// to report.failed.json there, and the error is rethrown as one line naming the stage, the
/// untouched folder and that report.
RunResult runPlan(Plan& plan, const RunOptions& options = {});

/// cellmap's version, "0.1.0".
[[nodiscard]] std::string version();

}  // namespace cellmap
