// Fuzzes the one OctoMap reader every command uses (stages/mapping/octree_io.hpp), built once per
// extension (CELLMAP_FUZZ_EXTENSION): .bt through readOctree() and readBinaryOctree(), which must
// accept and refuse the same files and agree on what they accept, and the records readBinaryOctree
// accepts through the walk `cellmap multimap` counts the source's Table 1 columns with
// (addSourceStatsFromBinary), which must count the read tree's nodes; .ot through readOctree().
#include <cstdlib>
#include <optional>
#include <string>

#include "stages/mapping/octree_io.hpp"
#include "stages/multimap/multimap_stats.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string extension = CELLMAP_FUZZ_EXTENSION;
  const auto path = cellmap::fuzz::asFile(cellmap::fuzz::bytes(data, size), "map" + extension);
  std::optional<std::size_t> tree_nodes;
  double resolution = 0.0;
  cellmap::fuzz::refusalsAllowed([&] {
    const auto tree = cellmap::readOctree(path);
    tree_nodes = tree->size();
    resolution = tree->getResolution();
  });
  if (extension == ".bt") {
    std::optional<std::size_t> binary_nodes;
    cellmap::fuzz::refusalsAllowed([&] {
      const cellmap::BinaryOctree binary = cellmap::readBinaryOctree(path);
      binary_nodes = binary.nodes;
      if (tree_nodes && binary.resolution_m != resolution) std::abort();
      if (tree_nodes) {
        cellmap::multimap::MultimapStats stats;
        const octomap::OcTree empty(binary.resolution_m);
        cellmap::multimap::addSourceStatsFromBinary(stats, binary.data(), binary.resolution_m,
                                                    binary.nodes, empty);
        if (stats.source_nodes != *tree_nodes) std::abort();  // the walk counts another tree
      }
    });
    if (tree_nodes != binary_nodes) std::abort();  // the two readers read the file differently
  }
  return 0;
}
