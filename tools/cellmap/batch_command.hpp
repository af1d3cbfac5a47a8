#pragma once
/// `cellmap batch CONFIG DATASET... -o OUTDIR [--jobs N] [--set KEY=VALUE...]`: one pipeline config
/// run over many datasets, each into its own output folder OUTDIR/<dataset folder name>, then a
/// summary table (status, verdict, times) on stdout and in OUTDIR/batch.json.
///
/// Each dataset runs as a child `cellmap run` process (this executable again), not in this one:
/// the logger, the progress line and stderr silencing are process-wide, a run holds gigabytes
/// that must go back when it ends, and a crash or an out-of-memory in one dataset must not take
/// the others with it. Its log (what `cellmap run` prints) goes to OUTDIR/<name>/cellmap.log.
#include <CLI/CLI.hpp>
#include <memory>

namespace cellmap::cli {

/// The `batch` subcommand: its options live here until run().
class BatchCommand {
 public:
  /// Adds the subcommand and its options to `app`.
  explicit BatchCommand(CLI::App& app);
  ~BatchCommand();
  BatchCommand(const BatchCommand&) = delete;
  BatchCommand& operator=(const BatchCommand&) = delete;

  /// True if the command line chose `batch`.
  [[nodiscard]] bool chosen() const;
  /// The exit code: 0 every run succeeded and no verdict failed, 5 a verdict failed and no run
  /// stopped on an error, else the highest exit code of the runs that stopped (2, 3, 4).
  [[nodiscard]] int run() const;

 private:
  struct Args;
  CLI::App* sub_ = nullptr;
  std::unique_ptr<Args> args_;
};

}  // namespace cellmap::cli
