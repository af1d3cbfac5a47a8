// Fuzzes a pass's stamps.csv through readStamps(), the reader profiles.load uses.
#include "stages/profiles/load.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = cellmap::fuzz::asFile(cellmap::fuzz::bytes(data, size), "stamps.csv");
  cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::readStamps(path); });
  return 0;
}
