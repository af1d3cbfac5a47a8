#include "tools/cellmap/import_command.hpp"

#include <spdlog/spdlog.h>

#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/import/import.hpp"

namespace cellmap::cli {

namespace fs = std::filesystem;
using namespace cellmap::import;

struct ImportCommand::Args {
  std::string format, output, name, units = "mm", preset, values = "mm", section, z_direction,
                                    pose_format = "tum", pose_frame = "flange", poses, hand_eye;
  std::vector<std::string> inputs, intensity, encoder;
  bool force = false, quiet = false;
  RangeImageOptions image;
  int source = 0;
  double standoff = 0, mm_per_tick = 0, row_pitch = 0, time_offset = 0, rate = 0, start_time = 0;
  std::vector<double> valid_z, axis, start_pose;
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

}  // namespace

ImportCommand::ImportCommand(CLI::App& app) : args_(std::make_unique<Args>()) {
  Args& a = *args_;
  sub_ = app.add_subcommand("import",
                            "a vendor's export -> a dataset folder (formats: datasets/README.md)");
  sub_->add_option("FORMAT", a.format, formatNames())
      ->required()
      ->check(
          CLI::IsMember({"xz-csv", "range-image", "sick-json", "gocator-csv", "robot-profiles"}));
  sub_->add_option("INPUT", a.inputs,
                   "the exported files, one pass each (robot-profiles: the profile files of one "
                   "pass, or their folder)")
      ->required();
  sub_->add_option("-o,--output", a.output, "the dataset folder to write")->required();
  sub_->add_flag("--force", a.force, "replace a non-empty output folder");
  sub_->add_flag("-q,--quiet", a.quiet, "only warnings and errors");
  sub_->add_option("--name", a.name, "the dataset's name (default: the folder's)");
  // Formats.
  sub_->add_option("--units", a.units, "xz-csv: units of x and z")
      ->check(CLI::IsMember({"mm", "m"}))
      ->capture_default_str();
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
  sub_->add_option("--values", a.values, "gocator-csv: values in mm or in counts")
      ->check(CLI::IsMember({"mm", "counts"}))
      ->capture_default_str();
  sub_->add_option("--section", a.section, "gocator-csv: Profile or RawProfile")
      ->check(CLI::IsMember({"Profile", "RawProfile"}));
  sub_->add_option("--source", a.source, "gocator-csv: the sensor Source (0 = top)")
      ->capture_default_str();
  // The sensor frame.
  sub_->add_option("--z-direction", a.z_direction,
                   "the vendor's z: height (towards the sensor) or range (away)")
      ->check(CLI::IsMember({"height", "range"}));
  sub_->add_option("--standoff", a.standoff,
                   "mm between the sensor and the vendor's z = 0 (height default: 100 mm above "
                   "the highest point)");
  sub_->add_option("--valid-z", a.valid_z, "MIN MAX: vendor z outside is no return (mm)")
      ->expected(2);
  // Motion.
  sub_->add_option("--mm-per-tick", a.mm_per_tick, "a linear axis driven by the encoder");
  sub_->add_option("--row-pitch", a.row_pitch, "a linear axis with a fixed mm per profile");
  sub_->add_option("--axis", a.axis, "X Y Z: the axis direction in the world (default 0 1 0)")
      ->expected(3);
  sub_->add_option("--start-pose", a.start_pose,
                   "x y z qx qy qz qw: the vendor frame in the world at the first profile (m)")
      ->expected(7);
  sub_->add_option("--poses", a.poses,
                   "a robot pose log (robot-profiles: the pose of every profile)");
  sub_->add_option("--pose-format", a.pose_format, "tum, kuka, abb or xyzwpr")
      ->check(CLI::IsMember({"tum", "kuka", "abb", "xyzwpr"}))
      ->capture_default_str();
  sub_->add_option("--pose-frame", a.pose_frame, "the log's poses: flange or sensor")
      ->check(CLI::IsMember({"flange", "sensor"}))
      ->capture_default_str();
  sub_->add_option("--hand-eye", a.hand_eye,
                   "T_flange_sensor: YAML (m) or RobCalibrator calibration.sec (mm)");
  sub_->add_option("--time-offset", a.time_offset, "s: robot time = sensor time + offset");
  sub_->add_option("--rate", a.rate, "profiles per second, for inputs without time stamps");
  sub_->add_option("--start-time", a.start_time, "s: the first stamp, with --rate");
}

ImportCommand::~ImportCommand() = default;

bool ImportCommand::chosen() const { return sub_->parsed(); }

int ImportCommand::run() const {
  const Args& a = *args_;
  const auto given = [this](const char* option) { return sub_->get_option(option)->count() > 0; };
  ImportRequest r;
  r.format = *formatFromName(a.format);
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
  if (!a.valid_z.empty()) {
    if (!(a.valid_z[0] < a.valid_z[1])) throw optionError("--valid-z", "expected MIN < MAX");
    r.frame.valid_z_min_mm = a.valid_z[0];
    r.frame.valid_z_max_mm = a.valid_z[1];
  }

  MotionOptions& m = r.motion;
  if (given("--mm-per-tick")) {
    if (a.mm_per_tick == 0.0) throw optionError("--mm-per-tick", "must not be 0");
    m.mm_per_tick = a.mm_per_tick;
  }
  if (given("--row-pitch")) {
    if (a.row_pitch == 0.0) throw optionError("--row-pitch", "must not be 0");
    m.row_pitch_mm = a.row_pitch;
  }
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
  const ImportSummary s = importRecording(r);
  spdlog::info("imported {} pass(es), {} profiles, {} of {} points valid -> {}", s.passes,
               s.profiles, s.valid_points, s.points, s.folder.string());
  spdlog::info("poses from {}; sensor {:.3f} mm from the vendor's z = 0", s.motion, s.standoff_mm);
  return 0;
}

}  // namespace cellmap::cli
