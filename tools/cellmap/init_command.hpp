#pragma once
/// `cellmap init DATASET [-o CONFIG] [--robot ROBOT.yaml] [--force]`: a ready, commented pipeline
/// config for a dataset folder, its stages picked from what dataset.yaml holds (ray origins, a
/// part, a process path) and its resolution from the data's scale.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <string>

namespace cellmap::cli {

/// A path as a shell takes it: as is when it needs no quoting, else in single quotes.
[[nodiscard]] std::string shellQuoted(const std::string& text);

/// The line a command that wrote the dataset `folder` ends with: what to run next,
/// "next: cellmap init DS && cellmap run DS/cellmap.yaml".
[[nodiscard]] std::string nextAfterImport(const std::filesystem::path& folder);

/// The `init` subcommand: its options live here until run().
class InitCommand {
 public:
  /// Adds the subcommand and its options to `app`.
  explicit InitCommand(CLI::App& app);
  ~InitCommand();
  InitCommand(const InitCommand&) = delete;
  InitCommand& operator=(const InitCommand&) = delete;

  /// True if the command line chose `init`.
  [[nodiscard]] bool chosen() const;
  /// Writes the config; throws cellmap::Error on bad input, returns the exit code (0).
  [[nodiscard]] int run() const;

 private:
  struct Args;
  CLI::App* sub_ = nullptr;
  std::unique_ptr<Args> args_;
};

}  // namespace cellmap::cli
