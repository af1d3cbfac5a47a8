#include "stages/import/image_file.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <cstring>

#include "pipeline/core/error.hpp"
#include "pipeline/io/file_bytes.hpp"

namespace cellmap::import {

namespace {

/// Bounds-checked reads of a header in memory.
class Bytes {
 public:
  Bytes(const std::string& bytes, const std::string& file, const char* format)
      : b_(bytes), file_(file), format_(format) {}

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(std::string("not a valid ") + format_ + " image: " + message,
                     Location{file_, {}, {}});
  }
  void need(std::uint64_t offset, std::uint64_t n) const {
    if (offset > b_.size() || n > b_.size() - offset)
      fail("the header is cut short (" + std::to_string(b_.size()) + " bytes)");
  }
  [[nodiscard]] std::uint32_t u8(std::uint64_t at) const {
    need(at, 1);
    return static_cast<unsigned char>(b_[at]);
  }
  [[nodiscard]] std::uint32_t u16(std::uint64_t at, bool big) const {
    return big ? u8(at) << 8 | u8(at + 1) : u8(at + 1) << 8 | u8(at);
  }
  [[nodiscard]] std::uint32_t u32(std::uint64_t at, bool big) const {
    return big ? u16(at, true) << 16 | u16(at + 2, true)
               : u16(at + 2, false) << 16 | u16(at, false);
  }

 private:
  const std::string& b_;
  const std::string& file_;
  const char* format_;
};

ImageHeader pngHeader(const std::string& bytes, const std::string& file) {
  const Bytes b(bytes, file, "PNG");
  b.need(8, 25);
  if (bytes.compare(12, 4, "IHDR") != 0) b.fail("the first chunk is not IHDR");
  ImageHeader h{"PNG", b.u32(16, true), b.u32(20, true), static_cast<int>(b.u8(24)), 0};
  switch (b.u8(25)) {
    case 0:
    case 3:
      h.channels = 1;
      break;
    case 2:
      h.channels = 3;
      break;
    case 4:
      h.channels = 2;
      break;
    case 6:
      h.channels = 4;
      break;
    default:
      b.fail("colour type " + std::to_string(b.u8(25)) + " does not exist");
  }
  const int d = h.bit_depth;
  if (d != 1 && d != 2 && d != 4 && d != 8 && d != 16)
    b.fail("bit depth " + std::to_string(d) + " does not exist");
  return h;
}

ImageHeader tiffHeader(const std::string& bytes, const std::string& file) {
  const Bytes b(bytes, file, "TIFF");
  const bool big = bytes[0] == 'M';
  if (b.u16(2, big) != 42) b.fail("expected a classic TIFF (BigTIFF is not read)");
  const std::uint64_t ifd = b.u32(4, big);
  const std::uint32_t entries = b.u16(ifd, big);
  b.need(ifd + 2, std::uint64_t{12} * entries);
  ImageHeader h{"TIFF", 0, 0, 1, 1};
  for (std::uint32_t k = 0; k < entries; ++k) {
    const std::uint64_t e = ifd + 2 + 12 * std::uint64_t{k};
    const std::uint32_t tag = b.u16(e, big), type = b.u16(e + 2, big), count = b.u32(e + 4, big);
    if (count == 0) continue;
    // A SHORT or LONG value: in the entry itself, or (several of them) at the offset it holds.
    const std::uint64_t size = type == 3 ? 2 : type == 4 ? 4 : 0;
    if (size == 0) continue;
    const std::uint64_t at = size * count <= 4 ? e + 8 : b.u32(e + 8, big);
    const std::uint32_t value = size == 2 ? b.u16(at, big) : b.u32(at, big);
    if (tag == 256) h.width = value;
    if (tag == 257) h.height = value;
    if (tag == 258) h.bit_depth = static_cast<int>(value);
    if (tag == 277) h.channels = static_cast<int>(value);
  }
  if (h.channels < 1 || h.channels > 8)
    b.fail("SamplesPerPixel " + std::to_string(h.channels) + " (expected 1 to 8)");
  if (h.bit_depth < 1 || h.bit_depth > 64)
    b.fail("BitsPerSample " + std::to_string(h.bit_depth) + " (expected 1 to 64)");
  return h;
}

ImageHeader pnmHeader(const std::string& bytes, const std::string& file) {
  const Bytes b(bytes, file, "PGM/PPM");
  const char kind = bytes[1];
  ImageHeader h{"PGM", 0, 0, 8, kind == '3' || kind == '6' ? 3 : 1};
  std::size_t i = 2;
  std::uint64_t v[3] = {0, 0, 0};
  for (auto& value : v) {
    // Whitespace and # comments, then a decimal number.
    for (;;) {
      b.need(i, 1);
      if (bytes[i] == '#') {
        while (i < bytes.size() && bytes[i] != '\n') ++i;
      } else if (std::isspace(static_cast<unsigned char>(bytes[i]))) {
        ++i;
      } else {
        break;
      }
    }
    if (!std::isdigit(static_cast<unsigned char>(bytes[i])))
      b.fail("expected the width, height and maximum value as numbers");
    // Saturating: a number of any length reads as "too large", not as several numbers.
    while (i < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[i])))
      value = std::min<std::uint64_t>(value * 10 + static_cast<std::uint64_t>(bytes[i++] - '0'),
                                      kMaxImageSide * 16);
  }
  h.width = v[0];
  h.height = v[1];
  if (v[2] == 0 || v[2] > 65535) b.fail("the maximum value must be 1 to 65535");
  h.bit_depth = v[2] > 255 ? 16 : 8;
  return h;
}

}  // namespace

ImageHeader parseImageHeader(const std::string& bytes, const std::string& file) {
  ImageHeader h;
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0)
    h = pngHeader(bytes, file);
  else if (bytes.size() >= 4 &&
           (bytes.compare(0, 4, "II*\0", 4) == 0 || bytes.compare(0, 4, "MM\0*", 4) == 0 ||
            bytes.compare(0, 4, "II+\0", 4) == 0 || bytes.compare(0, 4, "MM\0+", 4) == 0))
    h = tiffHeader(bytes, file);
  else if (bytes.size() >= 2 && bytes[0] == 'P' && bytes[1] >= '2' && bytes[1] <= '6' &&
           bytes[1] != '4')
    h = pnmHeader(bytes, file);
  else
    throw InputError("not a PNG, TIFF or PGM image (the first bytes say neither)",
                     Location{file, {}, {}});
  if (h.width == 0 || h.height == 0 || h.width > kMaxImageSide || h.height > kMaxImageSide)
    throw InputError("the " + h.format + " header declares " + std::to_string(h.width) + "x" +
                         std::to_string(h.height) + " pixels: expected 1 to " +
                         std::to_string(kMaxImageSide) + " on each side",
                     Location{file, {}, {}});
  return h;
}

ImageHeader readImageFile(const std::filesystem::path& file, int flags, std::uint64_t max_pixels,
                          const std::string& limit_option, cv::Mat& image,
                          const std::function<void(const ImageHeader&)>& accept) {
  const Location at{file.string(), {}, {}};
  const std::string bytes = io::readFileBytes(file, "image file", kMaxImageBytes);
  const ImageHeader h = parseImageHeader(bytes, file.string());
  if (h.width * h.height > max_pixels)
    throw InputError("the " + h.format + " header declares " + std::to_string(h.width) + "x" +
                         std::to_string(h.height) + " = " + std::to_string(h.width * h.height) +
                         " pixels, more than " + limit_option + " " + std::to_string(max_pixels),
                     at);
  if (accept) accept(h);
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8U,
                      const_cast<char*>(bytes.data()));  // imdecode only reads it
    image = cv::imdecode(raw, flags);
  } catch (const cv::Exception& e) {
    throw InputError("OpenCV could not decode the " + h.format + " image: " + e.err, at);
  }
  if (image.empty())
    throw InputError(
        "the " + h.format + " image could not be decoded (a damaged or unsupported " + "file)", at);
  if (static_cast<std::uint64_t>(image.cols) != h.width ||
      static_cast<std::uint64_t>(image.rows) != h.height)
    throw InputError("the image decodes to " + std::to_string(image.cols) + "x" +
                         std::to_string(image.rows) + " pixels, its header says " +
                         std::to_string(h.width) + "x" + std::to_string(h.height),
                     at);
  return h;
}

}  // namespace cellmap::import
