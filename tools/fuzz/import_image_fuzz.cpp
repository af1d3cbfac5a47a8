// Fuzzes the image inputs of `cellmap import`: cellmap's own header check (PNG, TIFF, PGM) and
// then OpenCV's decoder on the checked bytes, as a range image (readRangeImage, 16-bit) and as a
// laser-line camera frame (readLaserImages, grey, with a fixed camera and laser plane).
#include <fstream>

#include "stages/import/image_file.hpp"
#include "stages/import/readers.hpp"
#include "tools/fuzz/fuzz_support.hpp"

namespace {

namespace fs = std::filesystem;

/// camera.yaml, laser_plane.yaml and pose0001.txt beside the frame, written once.
const fs::path& laserFiles() {
  static const fs::path dir = [] {
    const fs::path d = cellmap::fuzz::scratch() / "laser";
    fs::create_directories(d);
    std::ofstream(d / "camera.yaml") << "mat:\n- [800, 0, 320]\n- [0, 800, 240]\n- [0, 0, 1]\n"
                                        "coef:\n- [0, 0, 0, 0, 0]\n";
    std::ofstream(d / "laser_plane.yaml") << "laser_plane: {normal: [0, 0.7071, 0.7071], d: 0.2}\n";
    std::ofstream(d / "pose0001.txt") << "((0.1, 0.2, 0.3), (0, 0, 0, 1))\n";
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = cellmap::fuzz::bytes(data, size);
  using cellmap::fuzz::refusalsAllowed;
  const auto range = cellmap::fuzz::asFile(bytes, "range.png");
  cellmap::import::RangeImageOptions image;
  image.x_pitch_mm = 0.1;
  image.z_scale_mm = 0.01;
  image.max_points = 1 << 20;
  refusalsAllowed([&] { (void)cellmap::import::readRangeImage(range, image); });

  const fs::path frame = laserFiles() / "frame0001.png";
  std::ofstream(frame, std::ios::binary | std::ios::trunc) << bytes;
  cellmap::import::LaserImagesOptions laser;
  laser.camera = laserFiles() / "camera.yaml";
  laser.laser_plane = laserFiles() / "laser_plane.yaml";
  laser.max_points = 1 << 20;
  refusalsAllowed([&] { (void)cellmap::import::readLaserImages({frame}, laser); });
  return 0;
}
