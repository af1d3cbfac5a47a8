#pragma once
/// Image inputs (range images, intensity images, laser-line camera frames) read by cellmap's own
/// header check before OpenCV decodes them: OpenCV sizes its buffers from the header, so the
/// width, height, bit depth and channels are read here (PNG, TIFF, PGM/PPM), absurd sizes refused
/// naming the file, and only then the same bytes handed to the decoder.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace cv {
class Mat;
}

namespace cellmap::import {

/// The largest image file read: 1 GB.
inline constexpr std::uintmax_t kMaxImageBytes = std::uintmax_t{1} << 30;
/// The largest width or height of an image: 65536 pixels (no profile sensor or camera has more).
inline constexpr std::uint64_t kMaxImageSide = 65536;

/// What an image file's header says.
struct ImageHeader {
  std::string format;  ///< "PNG", "TIFF", "PGM"
  std::uint64_t width = 0;
  std::uint64_t height = 0;
  int bit_depth = 0;  ///< bits per sample
  int channels = 0;   ///< samples per pixel (a palette PNG: 1)
};

/// The header of an image in memory; throws InputError naming `file` if it is not a PNG, TIFF or
/// PGM/PPM, is cut short, or declares a side of 0 or beyond kMaxImageSide.
[[nodiscard]] ImageHeader parseImageHeader(const std::string& bytes, const std::string& file);

/// An image file, checked and decoded into `image`: its header (parseImageHeader) must declare at
/// most `max_pixels` pixels (else an InputError naming the file, the size and `limit_option`),
/// and pass `accept` (which throws to refuse it: a bit depth or channel count the reader does not
/// take), then OpenCV decodes the bytes read (cv::IMREAD_* `flags`), which must give the header's
/// size. Returns the header.
ImageHeader readImageFile(const std::filesystem::path& file, int flags, std::uint64_t max_pixels,
                          const std::string& limit_option, cv::Mat& image,
                          const std::function<void(const ImageHeader&)>& accept = {});

}  // namespace cellmap::import
