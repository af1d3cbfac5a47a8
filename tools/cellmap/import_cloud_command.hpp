#pragma once
/// `cellmap import cloud FILE.pcd|FILE.ply ... -o DIR`: the command line of
/// stages/import/cloud_import.hpp, a subcommand of `import`.
#include <CLI/CLI.hpp>
#include <memory>

namespace cellmap::cli {

/// The `import cloud` subcommand: its options live here until run().
class ImportCloudCommand {
 public:
  /// Adds the subcommand and its options to `import_app` (the `import` subcommand).
  explicit ImportCloudCommand(CLI::App& import_app);
  ~ImportCloudCommand();
  ImportCloudCommand(const ImportCloudCommand&) = delete;
  ImportCloudCommand& operator=(const ImportCloudCommand&) = delete;

  /// True if the command line chose `import cloud`.
  [[nodiscard]] bool chosen() const;
  /// Runs the import; throws cellmap::Error on bad input, returns the exit code.
  [[nodiscard]] int run() const;

 private:
  struct Args;
  CLI::App* sub_ = nullptr;
  std::unique_ptr<Args> args_;
};

}  // namespace cellmap::cli
