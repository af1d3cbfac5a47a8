#pragma once
/// `cellmap import FORMAT INPUT... -o DIR`: a vendor's export -> a dataset folder
/// (datasets/README.md). One input file is one pass; the robot-profiles and laser-images formats
/// take all their profile files or frames (robot-profiles: or their folder) as one pass.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "stages/import/dataset_folder.hpp"
#include "stages/import/readers.hpp"

namespace cellmap::import {

enum class Format {
  XzCsv,          ///< "xz-csv": profile, point, x, z[, intensity] (scanCONTROL, Wenglor)
  RangeImage,     ///< "range-image": 16-bit PNG/TIFF, rows = profiles (Keyence LJ-X, SICK)
  SickJson,       ///< "sick-json": SICK AppEngine height map JSON
  GocatorCsv,     ///< "gocator-csv": LMI Gocator CSV export
  RobotProfiles,  ///< "robot-profiles": OpenCV YAML profiles + one robot pose each
  LaserImages,    ///< "laser-images": raw laser-line camera frames + one robot pose each
};

/// "xz-csv" -> XzCsv, ...; nullopt for an unknown name.
[[nodiscard]] std::optional<Format> formatFromName(const std::string& name);
/// "xz-csv, range-image, sick-json, gocator-csv, robot-profiles".
[[nodiscard]] std::string formatNames();
[[nodiscard]] std::string formatName(Format format);

/// Everything one import needs.
struct ImportRequest {
  Format format = Format::XzCsv;
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path output;

  XzCsvOptions xz;
  RangeImageOptions image;  ///< `intensity` is taken from intensity_images per input
  std::vector<std::filesystem::path> intensity_images;  ///< range-image: one per input, or none
  std::vector<std::filesystem::path> encoder_files;     ///< range-image: one per input, or none
  GocatorOptions gocator;
  /// robot-profiles: the pose list (one pose per profile); default: RobPoses.rob or robpose.txt
  /// beside the profiles.
  std::optional<std::filesystem::path> profile_poses;
  LaserImagesOptions laser;  ///< laser-images: camera, laser plane, per-frame poses, stripe

  MotionOptions motion;
  FrameOptions frame;
  FolderOptions folder;
  /// The points the import may make over every pass (--max-points): each reader checks its
  /// counts against it before anything is sized from them.
  std::size_t max_points = kDefaultMaxPoints;
};

/// Reads the inputs and writes the dataset folder. Checks the options first (every number finite
/// and in its range, a ConfigError naming the option), then the output folder (not empty: an
/// error unless folder.force). robot-profiles needs frame.standoff_mm (--standoff): its files do
/// not say where the laser's emitter is. Throws InputError / ConfigError naming the file and line,
/// key or option; nothing is written then.
ImportSummary importRecording(ImportRequest request);

}  // namespace cellmap::import
