// Fuzzes the one OctoMap reader every command uses (stages/mapping/octree_io.hpp), built once per
// extension (CELLMAP_FUZZ_EXTENSION): .bt through readOctree() and readBinaryOctree(), .ot
// through readOctree().
#include <string>

#include "stages/mapping/octree_io.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string extension = CELLMAP_FUZZ_EXTENSION;
  const auto path = cellmap::fuzz::asFile(cellmap::fuzz::bytes(data, size), "map" + extension);
  cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::readOctree(path); });
  if (extension == ".bt")
    cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::readBinaryOctree(path); });
  return 0;
}
