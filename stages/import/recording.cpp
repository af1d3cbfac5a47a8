#include "stages/import/recording.hpp"

#include <limits>

namespace cellmap::import {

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
