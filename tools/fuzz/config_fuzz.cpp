// Fuzzes pipeline configs through loadPlan() with every stage registered (`cellmap run`): the
// YAML checks of yaml_io, then every stage's keys, units and ranges.
#include "pipeline/registry.hpp"
#include "pipeline/runner.hpp"
#include "stages/all_stages.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const cellmap::Registry registry = [] {
    cellmap::Registry r;
    cellmap::registerAllStages(r);
    return r;
  }();
  const auto file = cellmap::fuzz::asFile(cellmap::fuzz::bytes(data, size), "run.yaml");
  cellmap::fuzz::refusalsAllowed(
      [&] { (void)cellmap::loadPlan(registry, file, {}, cellmap::fuzz::scratch() / "out"); });
  return 0;
}
