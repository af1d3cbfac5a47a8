#pragma once
/// `cellmap render MAP.bt|.ot|SCAN.pcd|.ply -o PICTURE.png [...]`: the command line of
/// tools/render/render.hpp. Every length and angle option carries its unit (`--look-at 0 0 0.5 m`,
/// `--cloud-voxel 2 mm`, `--azimuth 30 deg`); a bare number is refused.
#include <CLI/CLI.hpp>
#include <memory>

namespace cellmap::cli {

/// The `render` subcommand: its options live here until run().
class RenderCommand {
 public:
  /// Adds the subcommand and its options to `app`.
  explicit RenderCommand(CLI::App& app);
  ~RenderCommand();
  RenderCommand(const RenderCommand&) = delete;
  RenderCommand& operator=(const RenderCommand&) = delete;

  /// True if the command line chose `render`.
  [[nodiscard]] bool chosen() const;
  /// Draws and writes the picture; throws cellmap::Error on bad input, returns the exit code.
  [[nodiscard]] int run() const;

 private:
  struct Args;
  CLI::App* sub_ = nullptr;
  std::unique_ptr<Args> args_;
};

}  // namespace cellmap::cli
