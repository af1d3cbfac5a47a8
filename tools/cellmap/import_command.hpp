#pragma once
/// `cellmap import FORMAT INPUT... -o DIR`: the command line of stages/import/import.hpp.
#include <CLI/CLI.hpp>
#include <memory>

namespace cellmap::cli {

class ImportCloudCommand;

/// The `import` subcommand: its options live here until run().
class ImportCommand {
 public:
  /// Adds the subcommand and its options to `app`.
  explicit ImportCommand(CLI::App& app);
  ~ImportCommand();
  ImportCommand(const ImportCommand&) = delete;
  ImportCommand& operator=(const ImportCommand&) = delete;

  /// True if the command line chose `import`.
  [[nodiscard]] bool chosen() const;
  /// Runs the import; throws cellmap::Error on bad input, returns the exit code.
  [[nodiscard]] int run() const;

 private:
  struct Args;
  CLI::App* sub_ = nullptr;
  std::unique_ptr<Args> args_;
  std::unique_ptr<ImportCloudCommand> cloud_;  ///< `import cloud`
};

}  // namespace cellmap::cli
