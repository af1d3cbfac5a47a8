#pragma once
/// `cellmap merge DIR -o map.bt|map.ot`: a tile folder (stages/mapping/tile_folder.hpp) merged
/// into one OctoMap file, one tile at a time.
#include <CLI/CLI.hpp>
#include <string>

namespace cellmap::cli {

/// The `merge` subcommand: its options live here until run().
class MergeCommand {
 public:
  /// Adds the subcommand and its options to `app`.
  explicit MergeCommand(CLI::App& app);

  /// True if the command line chose `merge`.
  [[nodiscard]] bool chosen() const { return sub_->parsed(); }
  /// Merges; throws cellmap::Error on bad input, returns the exit code.
  [[nodiscard]] int run() const;

 private:
  CLI::App* sub_ = nullptr;
  std::string folder_, output_;
};

}  // namespace cellmap::cli
