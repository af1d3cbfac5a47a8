#include "tools/cellmap/merge_command.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "stages/mapping/tile_folder.hpp"

namespace cellmap::cli {

MergeCommand::MergeCommand(CLI::App& app) {
  sub_ = app.add_subcommand(
      "merge", "a tile folder (map.octomap output: tiles, or MPI ranks) -> one map, tile by tile");
  sub_->add_option("TILES", folder_, "the tile folder (tiles-N.yaml parts and tile files)")
      ->required();
  sub_->add_option("-o,--output", output_,
                   "the map to write: .bt or .ot, the bytes `method: stock` writes")
      ->required();
}

int MergeCommand::run() const {
  const std::filesystem::path out(output_);
  const std::string ext = lowerExtension(out);
  if (ext != ".bt" && ext != ".ot")
    throw ConfigError("the merged map must end in .bt or .ot",
                      Location{output_, std::nullopt, "-o"});
  checkWritable(out, "-o");
  const auto t0 = std::chrono::steady_clock::now();
  const tiles::TileFolder folder = tiles::TileFolder::open(folder_);
  tiles::mergeTileFolder(folder, out);
  spdlog::info("merged {} tiles ({} nodes) into {} in {:.2f} s", folder.tiles().size(),
               folder.mergedNodes(), output_,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace cellmap::cli
