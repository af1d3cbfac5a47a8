#pragma once
/// A stage: one class, one job, chosen by name in the pipeline config. It declares the artifacts
/// it reads and writes, and runs on a context that gives it those artifacts, the dataset, a place
/// for its output files, and ways to report progress, warnings and statistics.
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/artifacts.hpp"
#include "pipeline/core/progress_callback.hpp"

namespace cellmap {

class StageContext {
 public:
  StageContext(Artifacts& artifacts, std::filesystem::path dataset, std::filesystem::path staging,
               ProgressCallback progress)
      : artifacts_(artifacts),
        dataset_(std::move(dataset)),
        staging_(std::move(staging)),
        progress_(std::move(progress)) {}

  [[nodiscard]] Artifacts& artifacts() { return artifacts_; }
  /// The dataset folder named in the config (empty if none).
  [[nodiscard]] const std::filesystem::path& dataset() const { return dataset_; }
  /// Where a stage writes the output file `name` (e.g. "map.bt"). Files land in a staging folder
  /// and are moved into the output folder only when the whole pipeline has succeeded.
  [[nodiscard]] std::filesystem::path output(const std::string& name);
  [[nodiscard]] const std::vector<std::string>& outputs() const { return outputs_; }

  /// Progress of a long stage: `done` of `total` `unit`s of its current step (ProgressCallback).
  /// A stage that may take over a second reports; the runner draws it (rate, ETA) on a terminal.
  void progress(std::uint64_t done, std::uint64_t total, const char* unit) const {
    if (progress_) progress_(done, total, unit);
  }
  /// The same, for the computations below the pipeline that take a ProgressCallback.
  [[nodiscard]] const ProgressCallback& progressCallback() const { return progress_; }
  /// A warning goes to the log and into the report.
  void warn(const std::string& message);
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }
  /// A judgement of the run's result (plan.check_path: is the path feasible?): `pass` with a
  /// one-line summary. The run's verdict (report.json `verdict`, the last line it logs, its exit
  /// code) is "fail" if any stage judged so, "pass" if every judging stage passed, "unchecked" if
  /// none judged. A failing judgement also goes into the warnings.
  void judge(bool pass, const std::string& summary);
  struct Judgement {
    bool pass = true;
    std::string summary;
  };
  [[nodiscard]] const std::vector<Judgement>& judgements() const { return judgements_; }
  /// Stage-specific numbers for the report (point counts, nodes per depth, ...).
  [[nodiscard]] nlohmann::json& stats() { return stats_; }

 private:
  Artifacts& artifacts_;
  std::filesystem::path dataset_;
  std::filesystem::path staging_;
  ProgressCallback progress_;
  std::vector<std::string> warnings_;
  std::vector<Judgement> judgements_;
  std::vector<std::string> outputs_;
  nlohmann::json stats_ = nlohmann::json::object();
};

/// What a stage can check when the plan is read, before any stage runs (STYLE 10: a missing file
/// surfaces before the work, not after it). Stages see it in plan order; `known()` holds what the
/// earlier stages' preflights learned of their outputs without doing the work: profiles.load puts
/// the parsed dataset description and a cloud without points that says which passes it holds and
/// whether it will have ray origins.
class PreflightContext {
 public:
  PreflightContext(Artifacts& known, std::filesystem::path dataset)
      : known_(known), dataset_(std::move(dataset)) {}
  /// The dataset folder named in the config (empty if none).
  [[nodiscard]] const std::filesystem::path& dataset() const { return dataset_; }
  [[nodiscard]] Artifacts& known() { return known_; }

 private:
  Artifacts& known_;
  std::filesystem::path dataset_;
};

class Stage {
 public:
  virtual ~Stage() = default;
  [[nodiscard]] virtual std::vector<Port> inputs() const = 0;
  [[nodiscard]] virtual std::vector<Port> outputs() const = 0;
  /// Checks, when the plan is read, what can fail without doing the work: the files it will read,
  /// what its inputs will be. Throws cellmap::Error; one without a file is located at the stage's
  /// entry in the config.
  virtual void preflight(PreflightContext& /*context*/) const {}
  virtual void run(StageContext& context) = 0;
  /// Whether the stage shares its work among the ranks of an mpirun launch (pipeline/mpi): the
  /// ranks other than 0 run the stages up to the first such one, and stop after it.
  [[nodiscard]] virtual bool spreadsOverRanks() const { return false; }
};

}  // namespace cellmap
