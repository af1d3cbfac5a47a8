#include "stages/export/octree_writer.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/progress.hpp"

namespace cellmap {

void writeOctree(const octomap::OcTree& tree, const std::filesystem::path& path) {
  const std::string ext = lowerExtension(path);
  if (ext != ".bt" && ext != ".ot")
    throw Error("unknown OctoMap file extension '" + path.extension().string() +
                    "'; allowed: .bt (binary), .ot (full)",
                Location{path.string(), std::nullopt, {}});
  const bool binary = ext == ".bt";
  writeAtomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    // OctoMap's file-name writers do not report stream failures; check the stream ourselves.
    bool ok = false;
    {
      const SilenceStderr quiet;
      ok = binary ? tree.writeBinaryConst(out) : tree.write(out);
    }
    out.close();
    return ok && static_cast<bool>(out);
  });
}

}  // namespace cellmap
