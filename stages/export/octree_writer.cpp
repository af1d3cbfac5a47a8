#include "stages/export/octree_writer.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/progress.hpp"

namespace cellmap {

void writeOctree(const octomap::OcTree& tree, const std::filesystem::path& path,
                 const ProgressCallback& progress) {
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
      // The size to expect: .ot 5 bytes a node (value and child flags), .bt 2 bits per child of
      // an inner node, about a quarter of a byte a node.
      const std::uint64_t nodes = tree.size();
      CountingStreambuf counted(out.rdbuf(), progress, binary ? nodes / 4 : 5 * nodes);
      std::ostream counted_out(&counted);
      const SilenceStderr quiet;
      ok = binary ? tree.writeBinaryConst(counted_out) : tree.write(counted_out);
      counted_out.flush();
      ok = ok && static_cast<bool>(counted_out);
    }
    out.close();
    return ok && static_cast<bool>(out);
  });
}

}  // namespace cellmap
