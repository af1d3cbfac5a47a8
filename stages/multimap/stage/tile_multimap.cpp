#include "stages/multimap/stage/tile_multimap.hpp"

#include <limits>

namespace cellmap::multimap {

Multimap buildFromTiles(const tiles::TileFolder& folder, const ProcessPath& path,
                        const MultimapConfig& config, const ProgressCallback& progress) {
  TiledSource source;
  source.model = &folder.model();
  source.upper = folder.upperRoot();
  source.tile_depth = static_cast<int>(folder.tree().depth);
  source.load = [&folder](std::uint64_t code) -> std::shared_ptr<const octomap::OcTreeNode> {
    auto tile = std::make_shared<tiles::TileFolder::Loaded>(
        folder.load(static_cast<std::size_t>(folder.tileAt(code))));
    return {tile, tile->set.tiles.front().root};  // the tile freed with the last reference
  };
  // The known space: the union of the tiles' boxes of leaf keys.
  if (!folder.tiles().empty()) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    const double res = folder.tree().resolution_m;
    for (const tiles::TileEntry& t : folder.tiles())
      for (int j = 0; j < 3; ++j) {
        lo[j] = std::min(lo[j], (static_cast<double>(t.known[j]) - 32768.0) * res);
        hi[j] = std::max(hi[j], (static_cast<double>(t.known[3 + j]) - 32768.0) * res);
      }
    source.known = AlignedBox(lo, hi);
  }
  Multimap m = build(source, path, config, progress);
  const OctreeStats counts = tiles::tileFolderStats(folder);
  std::vector<std::size_t> nodes, leaves;
  for (const DepthStats& d : counts.per_depth) {
    nodes.push_back(d.nodes);
    leaves.push_back(d.leaves);
  }
  addSourceStats(m.stats, counts.resolution_m, nodes, leaves, counts.memory_bytes, *m.tree,
                 progress);
  return m;
}

}  // namespace cellmap::multimap
