#pragma once
/// The format readers: each turns a vendor's export into VendorPasses (recording.hpp), checking
/// every value on the way; a malformed file throws InputError naming the file and the line or key.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "stages/import/laser_line.hpp"
#include "stages/import/recording.hpp"

namespace cellmap::import {

/// Generic XZ CSV (scanCONTROL, Wenglor dumps): a header naming the columns `profile`, `point`,
/// `x`, `z` and optionally `intensity`, `time` (s) and `encoder`, in any order, separated by
/// commas, semicolons or tabs; then one row per point. Rows of a profile stay together; the point
/// number is the column in the profile. An empty or `nan` x or z is a missing return. Without an
/// `encoder` column the profile number serves as the encoder count.
struct XzCsvOptions {
  double to_mm = 1.0;  ///< scale from the file's units to mm (1 for mm, 1000 for m)
  std::size_t max_points = kDefaultMaxPoints;  ///< profiles × points per profile (--max-points)
};
[[nodiscard]] VendorPass readXzCsv(const std::filesystem::path& file, const XzCsvOptions& options);

/// A 16-bit range image (PNG/TIFF): rows = profiles, columns = points;
/// x = x_offset + column * x_pitch, z = z_offset + (pixel - value_offset) * z_scale (mm); a pixel
/// equal to `invalid` is a missing return.
struct RangeImageOptions {
  double x_pitch_mm = 0.0;    ///< required, > 0
  double x_offset_mm = 0.0;   ///< x of column 0
  double z_scale_mm = 0.0;    ///< required, != 0: mm per count
  double z_offset_mm = 0.0;   ///< z of a pixel equal to value_offset
  double value_offset = 0.0;  ///< e.g. 32768 for Keyence LJ-X's unsigned encoding
  long invalid = 0;           ///< the pixel value of a missing return (0 for Keyence LJ-X, SICK)
  std::optional<std::filesystem::path> intensity;  ///< an 8/16-bit image of the same size
  /// A text file of the rows' encoder counts, one integer per line in row order (blank lines and
  /// `#` comments skipped; a first line `encoder` is a header): for `--mm-per-tick`.
  std::optional<std::filesystem::path> encoder;
  /// Pixels of the image (checked in its header before it is decoded): --max-points.
  std::size_t max_points = kDefaultMaxPoints;
};
[[nodiscard]] VendorPass readRangeImage(const std::filesystem::path& file,
                                        const RangeImageOptions& options);

/// A SICK AppEngine height map (`Object.save` JSON): [Image(uint16 range), Image(uint8
/// reflectance), SensorData(MetaData EncoderValue per row)]; pixels base64 in the endianness the
/// file states; physical = Origin + pixel * PixelSize; 0 = missing where HandleZeroPixels is
/// MissingData. Rows lie Origin.y + row * PixelSize.y along the motion (y_mm).
/// Width × Height is checked for overflow and against `max_points` before anything is decoded.
[[nodiscard]] VendorPass readSickJson(const std::filesystem::path& file,
                                      std::size_t max_points = kDefaultMaxPoints);

/// A Gocator CSV export (LMI's recorded-data export): the `Info` section (XResolution,
/// ZResolution), and a `Profile` (resampled: the header row's x positions) or `RawProfile`
/// (per-frame X and Z rows) section with Frame, Source, Time (µs), Encoder, Y (mm), Axis columns;
/// −32768 or an empty cell is invalid.
struct GocatorOptions {
  /// Values are counts: x = X Offset + count * XResolution, z = Z Offset + count * ZResolution
  /// (and a resampled column's x = X Offset + index * XResolution). Otherwise they are mm.
  bool counts = false;
  std::string section;  ///< "Profile" or "RawProfile"; empty: the one the file has
  int source = 0;       ///< the Source to import (0 = top)
  std::size_t max_points = kDefaultMaxPoints;  ///< frames × columns (--max-points)
};
[[nodiscard]] VendorPass readGocatorCsv(const std::filesystem::path& file,
                                        const GocatorOptions& options);

/// RobCalibrator-style profiles: one OpenCV FileStorage YAML per profile with `scan_line`, a flat
/// list of x, y, z triplets (mm, sensor frame, .Nan = no return), plus one flange pose per profile
/// (poses_io.hpp readPoseList). The profiles are taken in the natural order of their names
/// (p1, p2, ..., p10). Rows are padded with NaN to the longest profile.
[[nodiscard]] VendorPass readRobotProfiles(std::vector<std::filesystem::path> files,
                                           const std::filesystem::path& poses,
                                           std::size_t max_points = kDefaultMaxPoints);

/// The largest profile file read: 64 MB (RobCalibrator's hold 2048 points in ~100 kB).
inline constexpr std::uintmax_t kMaxProfileFileBytes = std::uintmax_t{64} << 20;

/// One RobCalibrator profile file, read by cellmap itself (not OpenCV's FileStorage): an optional
/// `%YAML:1.0` line and `---`, then `scan_line: [x, y, z, ...]`, a flow list of numbers over any
/// number of lines (mm; `.Nan` = no return). Any other key, a control character, a non-number,
/// infinity, or a count that is not a multiple of 3 is refused naming the file and line.
[[nodiscard]] std::vector<Eigen::Vector3f> parseScanLine(const std::string& text,
                                                         const std::string& file);

/// Raw laser-line camera frames (PNG, grey or colour read as grey), one profile each: per image
/// row the stripe's centre (laser_line.hpp detectStripe), its camera ray met with the laser plane.
/// The points are in the camera frame (mm); the recording's sensor frame is laserSensorFrame of
/// the plane. Every frame needs a robot flange pose.
struct LaserImagesOptions {
  std::optional<std::filesystem::path> camera;       ///< intrinsics (readCameraYaml)
  std::optional<std::filesystem::path> laser_plane;  ///< readLaserPlane
  /// A folder of per-frame pose files poseNNNN.txt (readTuplePose; NNNN = the frame name's
  /// number), or one pose list (readPoseList) with a pose per frame in name order. Default: the
  /// poseNNNN.txt beside each frame.
  std::optional<std::filesystem::path> poses;
  StripeOptions stripe;
  Board board;                                 ///< for calibrateLaserCamera
  std::size_t max_points = kDefaultMaxPoints;  ///< frames × image rows (--max-points)
};

/// The largest camera frame: 64 million pixels (checked in its header before it is decoded).
inline constexpr std::uint64_t kMaxFramePixels = std::uint64_t{1} << 26;

/// The frames in natural name order as one pass (width = image rows, NaN where a row has no
/// stripe), the peak grey value as intensity. Throws InputError naming the frame when it is not a
/// readable image, differs in size from the first, or shows no stripe; or naming a missing pose.
[[nodiscard]] VendorRecording readLaserImages(std::vector<std::filesystem::path> frames,
                                              const LaserImagesOptions& options);

/// The robot flange pose of every frame (see LaserImagesOptions::poses), frames in the given
/// order, and the files read.
[[nodiscard]] std::vector<Pose> readFramePoses(const std::vector<std::filesystem::path>& frames,
                                               const std::optional<std::filesystem::path>& poses,
                                               std::vector<std::filesystem::path>& files_read);

/// Calibration of a laser-line camera from frames that show a checkerboard with the stripe on
/// its plate: the intrinsics (unless options.camera is given), the laser plane, and, when every
/// frame has a robot pose, the hand-eye T_flange_camera. Writes camera.yaml (when calibrated),
/// laser_plane.yaml and hand_eye.yaml into `folder` (each atomically) and returns the numbers.
struct LaserCalibrationReport {
  std::vector<std::filesystem::path> frames;  ///< in the order used
  std::optional<CameraCalibration> camera;    ///< when calibrated here
  std::vector<double> board_rms_px;           ///< per frame: the board's reprojection RMS
  LaserPlaneFit laser;
  std::optional<HandEyeFit> hand_eye;
  std::vector<std::filesystem::path> written;
};
[[nodiscard]] LaserCalibrationReport calibrateLaserCamera(std::vector<std::filesystem::path> frames,
                                                          const LaserImagesOptions& options,
                                                          const std::filesystem::path& folder);

/// Sorts paths by name with numbers compared by value (p2 before p10).
void sortNaturally(std::vector<std::filesystem::path>& files);

}  // namespace cellmap::import
