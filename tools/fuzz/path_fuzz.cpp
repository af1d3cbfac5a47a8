// Fuzzes process path files through readProcessPath() (check --path, render --path,
// profiles.path) and, for a world-frame path, the pose count and sampling of `cellmap check`
// (samplePath refuses beyond max_poses before it allocates).
#include "pipeline/process_path_io.hpp"
#include "stages/check/path_check.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = cellmap::fuzz::asFile(cellmap::fuzz::bytes(data, size), "path.yaml");
  cellmap::fuzz::refusalsAllowed([&] {
    const cellmap::ProcessPath path = cellmap::readProcessPath(file);
    if (path.frame != cellmap::ProcessPath::Frame::World) return;
    cellmap::check::PathCheckOptions options;
    options.step_m = 0.01;
    options.max_poses = 10000;  // what a fuzz run affords per input
    (void)cellmap::check::samplePath(path, options);
  });
  return 0;
}
