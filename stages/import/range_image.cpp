// 16-bit range images (Keyence LJ-X height PNG/TIFF, SICK exports): rows = profiles.
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/core/error.hpp"
#include "stages/import/image_file.hpp"
#include "stages/import/readers.hpp"
#include "stages/import/text_table.hpp"

namespace cellmap::import {

namespace {

/// A range or intensity image, its header checked first: single-channel, 8 or 16 bits
/// (`depths`), at most max_pixels.
cv::Mat readChecked(const std::filesystem::path& file, const std::vector<int>& depths,
                    std::size_t max_pixels, const char* what) {
  const auto refuse = [&](const ImageHeader& h) {
    throw InputError(std::string("expected ") + what + ", the " + h.format + " holds " +
                         std::to_string(h.channels) + " channel(s) of " +
                         std::to_string(h.bit_depth) + "-bit values",
                     Location{file.string(), {}, {}});
  };
  cv::Mat image;
  const ImageHeader h =
      readImageFile(file, cv::IMREAD_UNCHANGED, max_pixels, "--max-points", image,
                    [&](const ImageHeader& header) {
                      if (header.channels != 1 ||
                          std::find(depths.begin(), depths.end(), header.bit_depth) == depths.end())
                        refuse(header);
                    });
  const int depth = image.depth() == CV_16U ? 16 : image.depth() == CV_8U ? 8 : 0;
  if (image.channels() != 1 || depth != h.bit_depth) refuse(h);
  return image;
}

/// One encoder count per row, from a text file (see RangeImageOptions::encoder).
std::vector<std::int64_t> readEncoderCounts(const std::filesystem::path& file, int rows) {
  const TextTable table(file, Separator::Whitespace, true);
  std::vector<std::int64_t> counts;
  for (const TextRow& row : table.rows()) {
    if (counts.empty() && row.cells.size() == 1 && row.cells[0] == "encoder") continue;
    if (row.cells.size() != 1)
      throw InputError("expected one integer encoder count per line, got " +
                           std::to_string(row.cells.size()) + " values",
                       table.at(row));
    counts.push_back(table.integer(row, 0, "encoder"));
    if (counts.size() > static_cast<std::size_t>(rows)) break;
  }
  if (static_cast<int>(counts.size()) != rows)
    throw InputError("holds " +
                         std::string(counts.size() > static_cast<std::size_t>(rows)
                                         ? "more"
                                         : std::to_string(counts.size())) +
                         " encoder counts for an image of " + std::to_string(rows) + " rows",
                     Location{file.string(), {}, {}});
  return counts;
}

}  // namespace

VendorPass readRangeImage(const std::filesystem::path& file, const RangeImageOptions& options) {
  const cv::Mat image =
      readChecked(file, {16}, options.max_points, "a single-channel 16-bit range image");
  cv::Mat intensity;
  if (options.intensity) {
    intensity = readChecked(*options.intensity, {8, 16}, options.max_points,
                            "a single-channel 8- or 16-bit intensity image");
    if (intensity.size() != image.size())
      throw InputError("the intensity image is " + std::to_string(intensity.cols) + "x" +
                           std::to_string(intensity.rows) + " but the range image " +
                           file.filename().string() + " is " + std::to_string(image.cols) + "x" +
                           std::to_string(image.rows),
                       Location{options.intensity->string(), {}, {}});
    intensity.convertTo(intensity, CV_32F);
  }

  VendorPass pass;
  (void)checkedPointCount(static_cast<std::uint64_t>(image.rows),
                          static_cast<std::uint64_t>(image.cols), options.max_points,
                          Location{file.string(), {}, {}});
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
