#pragma once
/// What the format readers produce: each pass as the sensor exported it, in the vendor's own
/// profile frame and in mm, before it becomes a dataset folder (dataset_folder.hpp).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/core/geometry.hpp"

namespace cellmap::import {

/// The default of --max-points: the points (profiles × points per profile, over every pass) one
/// import may make. An import holds about 80 bytes per point on its way to the dataset (the
/// vendor's x, y, z, intensity, a filtered copy and PCL's cloud), so 40 million keep it under
/// ~4 GB.
inline constexpr std::size_t kDefaultMaxPoints = 40'000'000;

/// rows × width, refused before anything is sized from it: an InputError at `at` if the product
/// overflows or exceeds `max_points` (naming --max-points and the count it would have made).
[[nodiscard]] std::size_t checkedPointCount(std::uint64_t rows, std::uint64_t width,
                                            std::size_t max_points, const Location& at);

/// Which way the vendor's z points.
enum class ZDirection {
  Range,   ///< away from the sensor (scanCONTROL, the RobCalibrator profiles): cellmap's sensor z
  Height,  ///< towards the sensor (Keyence, SICK, Gocator height maps)
};

/// One recorded pass in the vendor's profile frame: x along the laser line, z as the vendor
/// reports it (see ZDirection), y = 0 unless the vendor writes one; mm; NaN = no return.
struct VendorPass {
  std::string name;                   ///< pass name (folder name in the dataset)
  std::size_t width = 0;              ///< points per profile
  std::size_t rows = 0;               ///< profiles
  std::vector<float> x;               ///< rows * width, row-major
  std::vector<float> y;               ///< rows * width
  std::vector<float> z;               ///< rows * width
  std::vector<float> intensity;       ///< empty, or rows * width
  std::vector<double> time_s;         ///< empty, or per row: sensor clock, s
  std::vector<std::int64_t> encoder;  ///< empty, or per row: encoder count
  std::vector<double> y_mm;  ///< empty, or per row: the device's own position along its motion
  std::vector<Pose> T_world_flange;            ///< empty, or per row: the robot's flange pose (m)
  std::vector<std::filesystem::path> sources;  ///< every file read for this pass (copied to raw/)

  /// Makes room for rows x width NaN points.
  void resize(std::size_t rows_, std::size_t width_, bool with_intensity);
  [[nodiscard]] std::size_t index(std::size_t row, std::size_t col) const {
    return row * width + col;
  }
};

/// A whole recording: its passes and what the reader knows about the sensor.
struct VendorRecording {
  std::string vendor;                           ///< free text for dataset.yaml
  std::string model;                            ///< free text for dataset.yaml
  ZDirection z_direction = ZDirection::Height;  ///< the format's own convention
  std::vector<VendorPass> passes;
  std::vector<std::filesystem::path> extra_sources;  ///< pose logs, calibration: copied to raw/
  std::vector<std::string> notes;  ///< facts for the dataset's README (what was read, how)
  /// Formats whose sensor frame follows from their calibration (laser-images: the laser plane in
  /// the camera) give T_vendor_sensor here; the others get it from the z direction and standoff.
  std::optional<Pose> T_vendor_sensor;
};

}  // namespace cellmap::import
