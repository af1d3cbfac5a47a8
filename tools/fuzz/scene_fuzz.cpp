// Fuzzes scene YAML (`cellmap simulate`) through loadSceneConfig(), beside small meshes and a
// process path it may name (floor.stl, pallet.stl, box.stl, process_path.yaml), so that every key
// can lead somewhere; the work it asks for is counted and bounded (max_rays) there.
#include <fstream>

#include "tools/fuzz/fuzz_support.hpp"
#include "tools/simulator/scene_config.hpp"

namespace {

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

std::filesystem::path makeSceneFolder() {
  const auto dir = cellmap::fuzz::scratch() / "scene";
  std::filesystem::create_directories(dir);
  const std::string tetrahedron =
      "solid t\nfacet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\n"
      "endloop\nendfacet\nfacet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
      "vertex 0 0 1\nendloop\nendfacet\nfacet normal -1 0 0\nouter loop\nvertex 0 0 0\n"
      "vertex 0 0 1\nvertex 0 1 0\nendloop\nendfacet\nfacet normal 1 1 1\nouter loop\n"
      "vertex 1 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\nendsolid t\n";
  for (const char* mesh : {"floor.stl", "pallet.stl", "box.stl"})
    writeText(dir / mesh, tetrahedron);
  writeText(dir / "process_path.yaml",
            "frame: part\nunits: m\nwaypoints:\n  - {position: [0, 0, 0]}\n");
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto dir = makeSceneFolder();
  const auto file = dir / "scene.yaml";
  writeText(file, cellmap::fuzz::bytes(data, size));
  cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::sim::loadSceneConfig(file); });
  return 0;
}
