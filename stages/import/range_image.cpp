// 16-bit range images (Keyence LJ-X height PNG/TIFF, SICK exports): rows = profiles.
#include <opencv2/imgcodecs.hpp>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/core/error.hpp"
#include "stages/import/readers.hpp"

namespace cellmap::import {

namespace {

cv::Mat readImage(const std::filesystem::path& file) {
  const Location at{file.string(), {}, {}};
  if (!std::filesystem::is_regular_file(file)) throw InputError("file does not exist", at);
  cv::Mat image;
  try {
    image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(std::string("OpenCV could not read the image: ") + e.what(), at);
  }
  if (image.empty()) throw InputError("not a readable image (expected a 16-bit PNG or TIFF)", at);
  return image;
}

/// One encoder count per row, from a text file (see RangeImageOptions::encoder).
std::vector<std::int64_t> readEncoderCounts(const std::filesystem::path& file, int rows) {
  if (!std::filesystem::is_regular_file(file))
    throw InputError("file does not exist", Location{file.string(), {}, {}});
  std::ifstream in(file);
  std::vector<std::int64_t> counts;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::string word, extra;
    if (!(fields >> word)) continue;
    if (counts.empty() && word == "encoder") continue;
    std::size_t used = 0;
    std::int64_t value = 0;
    try {
      value = std::stoll(word, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != word.size() || (fields >> extra))
      throw InputError("expected one integer encoder count, got '" + line + "'",
                       Location{file.string(), number, {}});
    counts.push_back(value);
  }
  if (static_cast<int>(counts.size()) != rows)
    throw InputError("holds " + std::to_string(counts.size()) + " encoder counts for an image of " +
                         std::to_string(rows) + " rows",
                     Location{file.string(), {}, {}});
  return counts;
}

}  // namespace

VendorPass readRangeImage(const std::filesystem::path& file, const RangeImageOptions& options) {
  const Location at{file.string(), {}, {}};
  const cv::Mat image = readImage(file);
  if (image.channels() != 1 || image.depth() != CV_16U)
    throw InputError(
        "expected a single-channel 16-bit image, got " + std::to_string(image.channels()) +
            " channel(s) of " +
            (image.depth() == CV_8U ? "8-bit" : "depth " + std::to_string(image.depth())) +
            " values",
        at);
  cv::Mat intensity;
  if (options.intensity) {
    intensity = readImage(*options.intensity);
    if (intensity.channels() != 1 || (intensity.depth() != CV_8U && intensity.depth() != CV_16U))
      throw InputError("expected a single-channel 8- or 16-bit intensity image",
                       Location{options.intensity->string(), {}, {}});
    if (intensity.size() != image.size())
      throw InputError("the intensity image is " + std::to_string(intensity.cols) + "x" +
                           std::to_string(intensity.rows) + " but the range image " +
                           file.filename().string() + " is " + std::to_string(image.cols) + "x" +
                           std::to_string(image.rows),
                       Location{options.intensity->string(), {}, {}});
    intensity.convertTo(intensity, CV_32F);
  }

  VendorPass pass;
  pass.resize(static_cast<std::size_t>(image.rows), static_cast<std::size_t>(image.cols),
              options.intensity.has_value());
  for (int r = 0; r < image.rows; ++r) {
    const auto* row = image.ptr<std::uint16_t>(r);
    for (int c = 0; c < image.cols; ++c) {
      const std::size_t i = pass.index(static_cast<std::size_t>(r), static_cast<std::size_t>(c));
      if (!intensity.empty()) pass.intensity[i] = intensity.at<float>(r, c);
      if (static_cast<long>(row[c]) == options.invalid) continue;
      pass.x[i] = static_cast<float>(options.x_offset_mm + c * options.x_pitch_mm);
      pass.z[i] = static_cast<float>(options.z_offset_mm +
                                     (row[c] - options.value_offset) * options.z_scale_mm);
    }
  }
  if (options.encoder) pass.encoder = readEncoderCounts(*options.encoder, image.rows);
  pass.sources.push_back(file);
  if (options.intensity) pass.sources.push_back(*options.intensity);
  if (options.encoder) pass.sources.push_back(*options.encoder);
  return pass;
}

}  // namespace cellmap::import
