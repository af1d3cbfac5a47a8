// Fuzzes the SICK AppEngine height map reader (readSickJson): JSON, base64 pixels, sizes and the
// encoder list. The point budget is small so that Width x Height not bounded shows at once.
#include "stages/import/readers.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = cellmap::fuzz::bytes(data, size);
  const auto file = cellmap::fuzz::asFile(bytes, "map.json");
  cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::import::readSickJson(file, 1 << 20); });
  return 0;
}
