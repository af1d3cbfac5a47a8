// Fuzzes the importers' text exports through the readers `cellmap import` uses: an XZ CSV
// (readXzCsv) or a Gocator CSV export (readGocatorCsv, in mm and in counts), chosen at build time
// by CELLMAP_FUZZ_GOCATOR. The point budget is small so that a count the reader does not bound
// shows as a slow or huge input.
#include <algorithm>

#include "stages/import/readers.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = cellmap::fuzz::bytes(data, std::min<std::size_t>(size, 256 * 1024));
  using cellmap::fuzz::refusalsAllowed;
#ifdef CELLMAP_FUZZ_GOCATOR
  const auto file = cellmap::fuzz::asFile(bytes, "export.csv");
  cellmap::import::GocatorOptions options;
  options.max_points = 1 << 20;
  options.counts = size % 2 == 1;
  refusalsAllowed([&] { (void)cellmap::import::readGocatorCsv(file, options); });
#else
  const auto file = cellmap::fuzz::asFile(bytes, "scan.csv");
  cellmap::import::XzCsvOptions options;
  options.max_points = 1 << 20;
  options.to_mm = size % 2 == 1 ? 1000.0 : 1.0;
  refusalsAllowed([&] { (void)cellmap::import::readXzCsv(file, options); });
#endif
  return 0;
}
