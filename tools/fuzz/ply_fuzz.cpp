// Fuzzes cellmap's PLY reader (pipeline/io/ply.hpp) both ways the commands read a PLY: as a mesh
// (loadModel, render --model, localize, robot and simulator meshes: io::parseMesh) and as a
// point cloud (readPointFile's .ply branch: io::parsePlyCloud).
#include "pipeline/io/mesh.hpp"
#include "pipeline/io/ply.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = cellmap::fuzz::bytes(data, size);
  cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::io::parseMesh(bytes, "fuzz.ply"); });
  cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::io::parsePlyCloud(bytes, "fuzz.ply"); });
  return 0;
}
