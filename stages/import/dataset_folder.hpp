#pragma once
/// Turning a VendorRecording into a dataset folder (datasets/README.md): the vendor's profile
/// frame becomes cellmap's sensor frame, every profile gets its pose (a robot pose log, per-profile
/// robot poses, or a linear axis), and the folder is written under a temporary name and renamed
/// into place only when complete.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "stages/import/poses_io.hpp"
#include "stages/import/recording.hpp"
#include "stages/profiles/dataset.hpp"

namespace cellmap::import {

/// Where the profiles were: exactly one of a pose log, the recording's own per-profile poses, or a
/// linear axis (encoder ticks, a fixed row pitch, or the device's own positions).
struct MotionOptions {
  // A linear axis: position of row r along `axis` (world), from T_world_start at the first row.
  std::optional<double> mm_per_tick;   ///< position = (encoder - first encoder) * mm_per_tick
  std::optional<double> row_pitch_mm;  ///< position = row * row_pitch_mm
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();  ///< direction of travel in the world
  Pose T_world_start = Pose::Identity();  ///< the vendor frame in the world at the first row (m)

  // A robot pose log on the robot clock.
  std::optional<std::filesystem::path> pose_log;
  PoseFormat pose_format = PoseFormat::Tum;
  PoseFrame pose_frame = PoseFrame::Flange;  ///< what the log's poses are: flange or sensor
  double time_offset_s = 0.0;                ///< robot time = sensor time + time_offset_s

  /// Hand-eye calibration T_flange_vendor (poses_io.hpp readHandEye); needed for flange poses.
  std::optional<std::filesystem::path> hand_eye;

  // Time stamps for inputs without them: start_time_s + row / rate_hz.
  std::optional<double> rate_hz;
  double start_time_s = 0.0;
};

/// How the vendor's profile frame maps into cellmap's sensor frame (z away from the sensor).
struct FrameOptions {
  std::optional<ZDirection> z_direction;  ///< default: the format's own
  /// Height: the sensor origin lies standoff_mm above the vendor's z = 0, so range =
  /// standoff - height (default: 100 mm above the highest point, rounded up to 10 mm). Range: the
  /// vendor's z = 0 lies standoff_mm in front of the sensor (default 0).
  std::optional<double> standoff_mm;
  std::optional<double> valid_z_min_mm;  ///< vendor z below this is a missing return
  std::optional<double> valid_z_max_mm;  ///< vendor z above this is a missing return
  /// The sensor's range window (--range MIN MAX): every valid point must lie in front of the
  /// sensor (sensor-frame z > 0) at a distance within it, or the import is refused; written into
  /// dataset.yaml's sensor.range when given. Default: kDefaultRange, as profiles.load's.
  std::optional<RangeWindow> range;
};

/// Folder-level choices.
struct FolderOptions {
  std::string name;          ///< dataset name; default: the output folder's name
  std::string format_name;   ///< for the README ("sick-json")
  std::string command_line;  ///< for the README: how the folder was made
  bool force = false;        ///< replace a non-empty output folder
};

/// What an import wrote.
struct ImportSummary {
  std::filesystem::path folder;
  std::size_t passes = 0;
  std::size_t profiles = 0;
  std::size_t points = 0;        ///< width * profiles over all passes
  std::size_t valid_points = 0;  ///< finite points
  double standoff_mm = 0.0;
  std::string motion;  ///< one line: where the poses came from
};

/// Throws InputError if `folder` exists and is not an empty folder (unless force), or if an input
/// lies inside it; call before reading anything.
void checkOutputFolder(const std::filesystem::path& folder,
                       const std::vector<std::filesystem::path>& inputs, bool force);

/// Writes a dataset folder's files into the staging folder; `raw_names` are the names the sources
/// got in raw/, in their order.
using DatasetWriter = std::function<void(const std::filesystem::path& staging,
                                         const std::vector<std::string>& raw_names)>;

/// The one way an import writes a dataset folder: holding its lock (`.<folder>.lock`), copies
/// `sources` untouched into raw/ of a staging folder beside it (a clash of names gets the
/// source's number in front), lets `write` add the rest, checks that the result reads back as a
/// dataset (readDataset), and swaps it in whole. A non-empty folder is replaced only with
/// `force`. If anything throws, the staging folder is removed and the folder is as it was.
void writeDatasetWhole(const std::filesystem::path& folder,
                       const std::vector<std::filesystem::path>& sources, bool force,
                       const DatasetWriter& write);

/// A pass's folder name from its name: characters other than letters, digits, - _ . become _; an
/// empty name, ".", ".." or "raw" becomes pass_<index>; a name in `used` gets _<index> appended.
[[nodiscard]] std::string passFolderName(const std::string& pass_name, std::size_t index,
                                         std::set<std::string>& used);

/// A text as a double-quoted YAML scalar.
[[nodiscard]] std::string yamlQuoted(const std::string& text);

/// Writes the dataset folder. Throws InputError/ConfigError naming the file, line or option when
/// the recording and the options do not fit together; nothing is left behind then.
ImportSummary writeDatasetFolder(const VendorRecording& recording, const MotionOptions& motion,
                                 const FrameOptions& frame, const std::filesystem::path& folder,
                                 const FolderOptions& options);

}  // namespace cellmap::import
