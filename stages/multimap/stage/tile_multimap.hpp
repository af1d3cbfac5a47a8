#pragma once
/// The Multimap of a tile folder (stages/mapping/tile_folder.hpp), built one tile at a time: the
/// same Multimap, node for node, and the same statistics as from the merged map.
#include "stages/mapping/tile_folder.hpp"
#include "stages/multimap/multimap.hpp"

namespace cellmap::multimap {

/// build(the merged tree, path, config) from the folder, holding its nodes above the tile depth
/// and one tile at a time; the source columns of the statistics filled in as addSourceStats()
/// fills them (a second pass over the tiles). Throws as build() does, and InputError for a tile
/// that is not what the folder's manifest says.
[[nodiscard]] Multimap buildFromTiles(const tiles::TileFolder& folder, const ProcessPath& path,
                                      const MultimapConfig& config,
                                      const ProgressCallback& progress = {});

}  // namespace cellmap::multimap
