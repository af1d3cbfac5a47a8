// Fuzzes cellmap's OBJ reader (pipeline/io/obj.hpp) as every command reads a mesh:
// io::parseMesh, which io::readMesh hands the file's bytes.
#include "pipeline/io/mesh.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = cellmap::fuzz::bytes(data, size);
  cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::io::parseMesh(bytes, "fuzz.obj"); });
  return 0;
}
