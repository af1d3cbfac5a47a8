#include "tools/cellmap/import_command.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/import/import.hpp"
#include "tools/cellmap/cli_progress.hpp"
#include "tools/cellmap/import_cloud_command.hpp"
#include "tools/cellmap/init_command.hpp"

namespace cellmap::cli {

namespace fs = std::filesystem;
using namespace cellmap::import;

struct ImportCommand::Args {
  std::string format, output, name, units = "mm", preset, values = "mm", section, z_direction,
                                    pose_format = "tum", pose_frame = "flange", poses, hand_eye,
                                    camera, laser_plane, calibrate, board = "7x6";
  std::vector<std::string> inputs, intensity, encoder;
  bool force = false, quiet = false;
  RangeImageOptions image;
  int source = 0;
  double standoff = 0, mm_per_tick = 0, row_pitch = 0, time_offset = 0, rate = 0, start_time = 0,
         square = 10, threshold = 180;
  bool parabola = false;
  std::vector<double> valid_z, axis, start_pose, range;
  std::size_t max_points = kDefaultMaxPoints;
};

namespace {

ConfigError optionError(const std::string& option, const std::string& message) {
  return ConfigError(message, Location{{}, {}, option});
}

/// The command as given, for the dataset's README.
std::string commandLine(const CLI::App& sub) {
  std::ostringstream out;
  out << "cellmap import";
  for (const CLI::Option* o : sub.get_options()) {
    if (o->count() == 0 || o->get_name() == "--help") continue;
    const bool positional = o->get_lnames().empty();
    if (!positional) out << " --" << o->get_lnames().front();
    if (o->get_expected_max() == 0) continue;  // a flag
    for (const auto& r : o->results())
      out << " " << (r.find(' ') == std::string::npos ? r : "'" + r + "'");
  }
  return out.str();
}

/// laser-images: the stripe and board options, and --calibrate (which writes the calibration and
/// points the import at it). Returns false when there is nothing more to do (no --output).
template <typename Args>  // ImportCommand::Args, private to the class
bool laserImageOptions(const Args& a, ImportRequest& r) {
  LaserImagesOptions& l = r.laser;
  if (!a.camera.empty()) l.camera = fs::path(a.camera);
  if (!a.laser_plane.empty()) l.laser_plane = fs::path(a.laser_plane);
  l.stripe.threshold = a.threshold;
  l.stripe.parabola = a.parabola;
  const auto x = a.board.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument("no x");
    std::size_t used_cols = 0, used_rows = 0;
    l.board.cols = std::stoi(a.board.substr(0, x), &used_cols);
    l.board.rows = std::stoi(a.board.substr(x + 1), &used_rows);
    if (used_cols != x || used_rows != a.board.size() - x - 1 || l.board.cols < 2 ||
        l.board.rows < 2 || l.board.cols > 100 || l.board.rows > 100)
      throw std::invalid_argument("bad");
  } catch (const std::exception&) {
    throw optionError(
        "--board",
        "expected COLSxROWS inner corners, 2 to 100 each (e.g. 7x6), got '" + a.board + "'");
  }
  if (!(a.square > 0 && std::isfinite(a.square)))
    throw optionError("--square", "must be a finite number > 0 (mm)");
  if (!(a.threshold >= 0 && a.threshold <= 255))
    throw optionError("--threshold", "expected a grey value 0 to 255");
  l.board.square_m = a.square * 1e-3;
  if (a.calibrate.empty()) return true;
  const fs::path dir(a.calibrate);
  const LaserCalibrationReport c = calibrateLaserCamera(r.inputs, l, dir);
  if (c.camera)
    spdlog::info(
        "camera calibrated from {} board views: RMS reprojection {:.3f} px, fx {:.1f} fy "
        "{:.1f} cx {:.1f} cy {:.1f}",
        c.frames.size(), c.camera->rms_px, c.camera->camera.K(0, 0), c.camera->camera.K(1, 1),
        c.camera->camera.K(0, 2), c.camera->camera.K(1, 2));
  for (std::size_t i = 0; i < c.frames.size(); ++i)
    spdlog::info(
        "{}: board reprojection RMS {:.3f} px; profile with the laser plane {:.2f} mm "
        "(median) off the board",
        c.frames[i].filename().string(), c.board_rms_px[i], c.laser.median_off_m[i] * 1e3);
  spdlog::info(
      "laser plane n ({:.5f}, {:.5f}, {:.5f}) d {:.3f} mm: {} stripe points, RMS {:.3f} mm",
      c.laser.plane.n.x(), c.laser.plane.n.y(), c.laser.plane.n.z(), c.laser.plane.d * 1e3,
      c.laser.points, c.laser.rms_m * 1e3);
  if (c.hand_eye)
    spdlog::info(
        "hand-eye T_flange_camera: the boards land within {:.2f} mm and {:.3f} deg of "
        "each other in the world",
        c.hand_eye->board_spread_m * 1e3, c.hand_eye->board_spread_deg);
  else
    spdlog::info("no robot pose per frame: no hand-eye calibration");
  for (const auto& f : c.written) spdlog::info("wrote {}", f.string());
  if (!l.camera) l.camera = dir / "camera.yaml";
  if (!l.laser_plane) l.laser_plane = dir / "laser_plane.yaml";
  if (!r.motion.hand_eye && c.hand_eye) r.motion.hand_eye = dir / "hand_eye.yaml";
  return !a.output.empty();
}

/// The formats an option applies to; every other format refuses it (an option a format does not
/// use is not silently ignored).
struct OptionUse {
  const char* option;
  std::vector<Format> formats;
  const char* why;  ///< what the option is for
};

const std::vector<OptionUse>& optionUses() {
  using F = Format;
  static const std::vector<F> pose_log = {F::XzCsv, F::RangeImage, F::SickJson, F::GocatorCsv};
  static const std::vector<OptionUse> uses = {
      {"--units", {F::XzCsv}, "the units of an XZ CSV"},
      {"--preset", {F::RangeImage}, "range images"},
      {"--x-pitch", {F::RangeImage}, "range images"},
      {"--x-offset", {F::RangeImage}, "range images"},
      {"--z-scale", {F::RangeImage}, "range images"},
      {"--z-offset", {F::RangeImage}, "range images"},
      {"--value-offset", {F::RangeImage}, "range images"},
      {"--invalid", {F::RangeImage}, "range images"},
      {"--intensity", {F::RangeImage}, "range images"},
      {"--encoder", {F::RangeImage}, "range images"},
      {"--values", {F::GocatorCsv}, "Gocator exports"},
      {"--section", {F::GocatorCsv}, "Gocator exports"},
      {"--source", {F::GocatorCsv}, "Gocator exports"},
      {"--camera", {F::LaserImages}, "laser-line camera frames"},
      {"--laser-plane", {F::LaserImages}, "laser-line camera frames"},
      {"--calibrate", {F::LaserImages}, "laser-line camera frames"},
      {"--board", {F::LaserImages}, "laser-line camera frames"},
      {"--square", {F::LaserImages}, "laser-line camera frames"},
      {"--threshold", {F::LaserImages}, "laser-line camera frames"},
      {"--parabola", {F::LaserImages}, "laser-line camera frames"},
      {"--z-direction",
       {F::XzCsv, F::RangeImage, F::SickJson, F::GocatorCsv, F::RobotProfiles},
       "formats whose sensor frame is not calibrated"},
      {"--standoff",
       {F::XzCsv, F::RangeImage, F::SickJson, F::GocatorCsv, F::RobotProfiles},
       "formats whose sensor frame is not calibrated"},
      {"--mm-per-tick", pose_log, "a linear axis"},
      {"--row-pitch", pose_log, "a linear axis"},
      {"--axis", pose_log, "a linear axis"},
      {"--start-pose", pose_log, "a linear axis"},
      {"--pose-format", pose_log, "a robot pose log with time stamps"},
      {"--pose-frame", pose_log, "a robot pose log with time stamps"},
      {"--time-offset", pose_log, "a robot pose log with time stamps"},
  };
  return uses;
}

}  // namespace

ImportCommand::ImportCommand(CLI::App& app) : args_(std::make_unique<Args>()) {
  Args& a = *args_;
  sub_ = app.add_subcommand("import",
                            "a vendor's export -> a dataset folder (formats: datasets/README.md)");
  // Not required by CLI11: `import cloud` is a subcommand of its own (import_cloud_command.cpp).
  sub_->add_option("FORMAT", a.format, formatNames() + "; or cloud (cellmap import cloud --help)")
      ->check(CLI::IsMember(
          {"xz-csv", "range-image", "sick-json", "gocator-csv", "robot-profiles", "laser-images"}));
  sub_->add_option("INPUT", a.inputs,
                   "the exported files, one pass each (robot-profiles: the profile files of one "
                   "pass, or their folder; laser-images: the camera frames of one pass)");
  sub_->add_option("-o,--output", a.output,
                   "the dataset folder to write (required unless laser-images --calibrate)");
  sub_->add_flag("--force", a.force, "replace a non-empty output folder");
  sub_->add_flag("-q,--quiet", a.quiet, "only warnings and errors");
  sub_->add_option("--name", a.name, "the dataset's name (default: the folder's)");
  // Formats.
  sub_->add_option("--units", a.units, "xz-csv: units of x and z (default mm)")
      ->check(CLI::IsMember({"mm", "m"}));
  sub_->add_option("--preset", a.preset,
                   "range-image: keyence-ljx (invalid 0, value offset 32768) or sick (invalid 0)")
      ->check(CLI::IsMember({"keyence-ljx", "sick"}));
  sub_->add_option("--x-pitch", a.image.x_pitch_mm, "range-image: mm between columns");
  sub_->add_option("--x-offset", a.image.x_offset_mm, "range-image: x of column 0, mm");
  sub_->add_option("--z-scale", a.image.z_scale_mm, "range-image: mm per count");
  sub_->add_option("--z-offset", a.image.z_offset_mm, "range-image: z of the value offset, mm");
  sub_->add_option("--value-offset", a.image.value_offset,
                   "range-image: the count of z = z-offset (32768 for Keyence LJ-X)");
  sub_->add_option("--invalid", a.image.invalid, "range-image: the pixel value of no return");
  sub_->add_option("--intensity", a.intensity, "range-image: an intensity image per input");
  sub_->add_option("--encoder", a.encoder,
                   "range-image: per input a text file of the rows' encoder counts, one per line "
                   "(with --mm-per-tick)");
  sub_->add_option("--values", a.values, "gocator-csv: values in mm or in counts (default mm)")
      ->check(CLI::IsMember({"mm", "counts"}));
  sub_->add_option("--section", a.section, "gocator-csv: Profile or RawProfile")
      ->check(CLI::IsMember({"Profile", "RawProfile"}));
  sub_->add_option("--source", a.source, "gocator-csv: the sensor Source (default 0 = top)");
  sub_->add_option("--camera", a.camera,
                   "laser-images: camera intrinsics (camera.yaml: mat, coef)");
  sub_->add_option("--laser-plane", a.laser_plane,
                   "laser-images: the laser plane (laser_plane.yaml, or etna's profile3d.yaml)");
  sub_->add_option("--calibrate", a.calibrate,
                   "laser-images: calibrate from the frames' checkerboard and write camera.yaml "
                   "(without --camera), laser_plane.yaml and hand_eye.yaml (with poses) into DIR");
  sub_->add_option("--board", a.board,
                   "laser-images --calibrate: inner corners COLSxROWS (default 7x6)");
  sub_->add_option("--square", a.square,
                   "laser-images --calibrate: checkerboard square, mm (default 10)");
  sub_->add_option("--threshold", a.threshold,
                   "laser-images: stripe threshold (grey, 8-bit, default 180)");
  sub_->add_flag("--parabola", a.parabola,
                 "laser-images: refine the stripe centre by a parabola through the peak");
  // The sensor frame.
  sub_->add_option("--z-direction", a.z_direction,
                   "the vendor's z: height (towards the sensor) or range (away)")
      ->check(CLI::IsMember({"height", "range"}));
  sub_->add_option("--standoff", a.standoff,
                   "mm between the sensor and the vendor's z = 0 (height default: 100 mm above "
                   "the highest point; range default 0; robot-profiles: required)");
  sub_->add_option("--valid-z", a.valid_z, "MIN MAX: vendor z outside is no return (mm)")
      ->expected(2);
  sub_->add_option("--range", a.range,
                   "MIN MAX: the sensor's range, mm (default 10 10000): a point behind the "
                   "sensor or outside it refuses the import; written to dataset.yaml")
      ->expected(2);
  sub_->add_option("--max-points", a.max_points,
                   "the most points (profiles x points per profile) an import may make; the "
                   "default, 40000000, keeps it under ~4 GB");
  // Motion.
  sub_->add_option("--mm-per-tick", a.mm_per_tick, "a linear axis driven by the encoder");
  sub_->add_option("--row-pitch", a.row_pitch, "a linear axis with a fixed mm per profile");
  sub_->add_option("--axis", a.axis, "X Y Z: the axis direction in the world (default 0 1 0)")
      ->expected(3);
  sub_->add_option("--start-pose", a.start_pose,
                   "x y z qx qy qz qw: the vendor frame in the world at the first profile (m)")
      ->expected(7);
  sub_->add_option(
      "--poses", a.poses,
      "a robot pose log (robot-profiles: the pose of every profile; laser-images: a "
      "folder of poseNNNN.txt or a pose list, default poseNNNN.txt beside the frames)");
  sub_->add_option("--pose-format", a.pose_format,
                   "a pose log of xz-csv, range-image, sick-json, gocator-csv: tum, kuka, abb or "
                   "xyzwpr (default tum)")
      ->check(CLI::IsMember({"tum", "kuka", "abb", "xyzwpr"}));
  sub_->add_option("--pose-frame", a.pose_frame,
                   "that log's poses: flange or sensor (default flange)")
      ->check(CLI::IsMember({"flange", "sensor"}));
  sub_->add_option("--hand-eye", a.hand_eye,
                   "T_flange_sensor: YAML (m) or RobCalibrator calibration.sec (mm)");
  sub_->add_option("--time-offset", a.time_offset, "s: robot time = sensor time + offset");
  sub_->add_option("--rate", a.rate, "profiles per second, for inputs without time stamps");
  sub_->add_option("--start-time", a.start_time, "s: the first stamp, with --rate");
  cloud_ = std::make_unique<ImportCloudCommand>(*sub_);
}

ImportCommand::~ImportCommand() = default;

bool ImportCommand::chosen() const { return sub_->parsed(); }

int ImportCommand::run() const {
  if (cloud_->chosen()) return cloud_->run();
  const Args& a = *args_;
  if (a.format.empty()) throw optionError("FORMAT", "give a format: cloud, " + formatNames());
  if (a.inputs.empty()) throw optionError("INPUT", "give the exported files to import");
  const auto given = [this](const char* option) { return sub_->get_option(option)->count() > 0; };
  ImportRequest r;
  r.format = *formatFromName(a.format);
  for (const OptionUse& use : optionUses()) {
    if (!given(use.option)) continue;
    if (std::find(use.formats.begin(), use.formats.end(), r.format) != use.formats.end()) continue;
    std::string formats;
    for (const Format f : use.formats) formats += (formats.empty() ? "" : ", ") + formatName(f);
    throw optionError(use.option, std::string("does not apply to ") + a.format + ": it is for " +
                                      use.why + " (" + formats + ")");
  }
  r.max_points = a.max_points;
  for (const auto& i : a.inputs) r.inputs.emplace_back(i);
  r.output = a.output;
  r.folder.force = a.force;
  r.folder.name = a.name;
  r.folder.command_line = commandLine(*sub_);

  r.xz.to_mm = a.units == "m" ? 1000.0 : 1.0;
  r.image = a.image;
  if (!a.preset.empty()) {
    if (!given("--invalid")) r.image.invalid = 0;
    if (!given("--value-offset")) r.image.value_offset = a.preset == "keyence-ljx" ? 32768.0 : 0.0;
  }
  for (const auto& i : a.intensity) r.intensity_images.emplace_back(i);
  for (const auto& e : a.encoder) r.encoder_files.emplace_back(e);
  r.gocator.counts = a.values == "counts";
  r.gocator.section = a.section;
  r.gocator.source = a.source;

  if (!a.z_direction.empty())
    r.frame.z_direction = a.z_direction == "height" ? ZDirection::Height : ZDirection::Range;
  if (given("--standoff")) r.frame.standoff_mm = a.standoff;
  if (!a.range.empty()) r.frame.range = RangeWindow{a.range[0] * 1e-3, a.range[1] * 1e-3};
  if (!a.valid_z.empty()) {
    if (!(a.valid_z[0] < a.valid_z[1])) throw optionError("--valid-z", "expected MIN < MAX");
    r.frame.valid_z_min_mm = a.valid_z[0];
    r.frame.valid_z_max_mm = a.valid_z[1];
  }

  MotionOptions& m = r.motion;
  if (given("--mm-per-tick")) m.mm_per_tick = a.mm_per_tick;
  if (given("--row-pitch")) m.row_pitch_mm = a.row_pitch;
  if (!a.axis.empty()) m.axis = Eigen::Vector3d(a.axis[0], a.axis[1], a.axis[2]);
  if (!a.start_pose.empty()) {
    const auto& p = a.start_pose;
    try {
      m.T_world_start = makePose({p[0], p[1], p[2]}, {p[3], p[4], p[5], p[6]});
    } catch (const Error& e) {
      throw optionError("--start-pose", e.message());
    }
  }
  if (!a.poses.empty()) {
    if (r.format == Format::RobotProfiles)
      r.profile_poses = fs::path(a.poses);
    else if (r.format == Format::LaserImages)
      r.laser.poses = fs::path(a.poses);
    else
      m.pose_log = fs::path(a.poses);
  }
  m.pose_format = *poseFormatFromName(a.pose_format);
  m.pose_frame = a.pose_frame == "sensor" ? PoseFrame::Sensor : PoseFrame::Flange;
  if (!a.hand_eye.empty()) m.hand_eye = fs::path(a.hand_eye);
  m.time_offset_s = a.time_offset;
  if (given("--rate")) m.rate_hz = a.rate;
  m.start_time_s = a.start_time;

  if (a.quiet) spdlog::set_level(spdlog::level::warn);
  if (!a.calibrate.empty() && r.format != Format::LaserImages)
    throw optionError("--calibrate", "only laser-images calibrates (from checkerboard frames)");
  if (r.format == Format::LaserImages && !laserImageOptions(a, r)) return 0;
  if (a.output.empty()) throw optionError("--output", "give the dataset folder to write");
  ImportSummary s;
  {
    ProgressLine line("import " + a.format, showProgress());  // reading, converting, writing
    line.start();
    s = importRecording(r);
  }
  spdlog::info("imported {} pass(es), {} profiles, {} of {} points valid -> {}", s.passes,
               s.profiles, s.valid_points, s.points, s.folder.string());
  if (r.format == Format::LaserImages)
    spdlog::info("poses from {}; sensor frame from the laser plane", s.motion);
  else
    spdlog::info("poses from {}; sensor {:.3f} mm from the vendor's z = 0", s.motion,
                 s.standoff_mm);
  spdlog::info("{}", nextAfterImport(r.output));
  return 0;
}

}  // namespace cellmap::cli
