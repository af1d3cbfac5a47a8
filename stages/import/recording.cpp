#include "stages/import/recording.hpp"

#include <limits>
#include <string>

namespace cellmap::import {

std::size_t checkedPointCount(std::uint64_t rows, std::uint64_t width, std::size_t max_points,
                              const Location& at) {
  std::uint64_t n = 0;
  const bool overflow = __builtin_mul_overflow(rows, width, &n);
  if (overflow || n > max_points)
    throw InputError(std::to_string(rows) + " profiles of " + std::to_string(width) +
                         " points would make " +
                         (overflow ? std::string("more than 2^64") : std::to_string(n)) +
                         " points, more than --max-points " + std::to_string(max_points) +
                         " (raise it if the export really is that large)",
                     at);
  return static_cast<std::size_t>(n);
}

void VendorPass::resize(std::size_t rows_, std::size_t width_, bool with_intensity) {
  rows = rows_;
  width = width_;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  x.assign(rows * width, nan);
  y.assign(rows * width, 0.0f);
  z.assign(rows * width, nan);
  intensity.assign(with_intensity ? rows * width : 0, 0.0f);
}

}  // namespace cellmap::import
