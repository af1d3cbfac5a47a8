// Fuzzes a pass's poses.tum through readTumTrajectory(), the reader profiles.load uses, and the
// interpolation the loader then asks of the log (lerp + slerp at and between its stamps).
#include "stages/profiles/load.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = cellmap::fuzz::asFile(cellmap::fuzz::bytes(data, size), "poses.tum");
  cellmap::fuzz::refusalsAllowed([&] {
    const cellmap::Trajectory log = cellmap::readTumTrajectory(path);
    const double t0 = log.startTime(), t1 = log.endTime();
    for (const double f : {0.0, 0.25, 0.5, 0.999, 1.0}) {
      const double t = t0 + f * (t1 - t0);
      if (log.covers(t)) (void)log.at(t);
    }
  });
  return 0;
}
