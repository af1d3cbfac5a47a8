#include "stages/import/import.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "pipeline/core/file_status.hpp"
#include "stages/import/text_table.hpp"

namespace cellmap::import {

namespace fs = std::filesystem;

namespace {

ConfigError optionError(const std::string& option, const std::string& message) {
  return ConfigError(message, Location{{}, {}, option});
}

void requireFile(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw InputError(fs::exists(file, ec) ? "is not a file" : "file does not exist",
                     Location{file.string(), {}, {}});
}

/// robot-profiles: a folder becomes its *.yml/*.yaml files; the folder, or the one folder the
/// given profile files lie in, supplies the pose list and the hand-eye calibration when they are
/// not given.
void expandProfileFolder(ImportRequest& r) {
  fs::path dir;
  if (r.inputs.size() == 1 && isDirectory(r.inputs.front())) {
    dir = r.inputs.front();
    r.inputs.clear();
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string ext = lowerCase(entry.path().extension().string());
      if (entry.is_regular_file() && (ext == ".yml" || ext == ".yaml"))
        r.inputs.push_back(entry.path());
    }
    if (r.inputs.empty())
      throw InputError("the folder holds no profile files (*.yml)", Location{dir.string(), {}, {}});
  } else {
    dir = r.inputs.front().parent_path();
    for (const auto& f : r.inputs)
      if (f.parent_path() != dir) return;  // files from several folders: no default beside them
    if (dir.empty()) dir = ".";
  }
  if (!r.profile_poses)
    for (const char* name : {"RobPoses.rob", "robpose.txt"})
      if (isRegularFile(dir / name)) {
        r.profile_poses = dir / name;
        break;
      }
  if (!r.motion.hand_eye && isRegularFile(dir / "calibration.sec"))
    r.motion.hand_eye = dir / "calibration.sec";
}

/// ", got nan" / ", got 0": what the user gave, in the shortest form.
std::string got(double v) {
  std::ostringstream out;
  out << ", got " << std::setprecision(6) << v;
  return out.str();
}

void requireFinite(const char* option, double v) {
  if (!std::isfinite(v)) throw optionError(option, "expected a finite number" + got(v));
}

/// Every number of the request: finite, and in its range; named by its option.
void checkOptions(const ImportRequest& r) {
  if (r.max_points == 0) throw optionError("--max-points", "must be > 0");
  if (!(std::isfinite(r.xz.to_mm) && r.xz.to_mm > 0))
    throw optionError("--units", "the scale to mm must be > 0");
  const RangeImageOptions& i = r.image;
  if (r.format == Format::RangeImage) {
    if (!(std::isfinite(i.x_pitch_mm) && i.x_pitch_mm > 0))
      throw optionError("--x-pitch",
                        "must be a finite number > 0 (mm per column)" + got(i.x_pitch_mm));
    if (!(std::isfinite(i.z_scale_mm) && i.z_scale_mm != 0.0))
      throw optionError("--z-scale",
                        "must be a finite number other than 0 (mm per count)" + got(i.z_scale_mm));
  }
  requireFinite("--x-offset", i.x_offset_mm);
  requireFinite("--z-offset", i.z_offset_mm);
  requireFinite("--value-offset", i.value_offset);
  if (i.invalid < 0 || i.invalid > 65535)
    throw optionError("--invalid",
                      "expected a 16-bit pixel value 0 to 65535, got " + std::to_string(i.invalid));
  const FrameOptions& f = r.frame;
  if (f.standoff_mm) requireFinite("--standoff", *f.standoff_mm);
  if (f.valid_z_min_mm) requireFinite("--valid-z", *f.valid_z_min_mm);
  if (f.valid_z_max_mm) requireFinite("--valid-z", *f.valid_z_max_mm);
  if (f.valid_z_min_mm && f.valid_z_max_mm && !(*f.valid_z_min_mm < *f.valid_z_max_mm))
    throw optionError("--valid-z", "expected MIN < MAX");
  if (f.range && !(std::isfinite(f.range->min_m) && std::isfinite(f.range->max_m) &&
                   f.range->min_m >= 0.0 && f.range->min_m < f.range->max_m))
    throw optionError("--range", "expected 0 <= MIN < MAX, finite (mm)");
  const MotionOptions& m = r.motion;
  if (m.mm_per_tick && !(std::isfinite(*m.mm_per_tick) && *m.mm_per_tick != 0.0))
    throw optionError("--mm-per-tick",
                      "must be a finite number other than 0" + got(*m.mm_per_tick));
  if (m.row_pitch_mm && !(std::isfinite(*m.row_pitch_mm) && *m.row_pitch_mm != 0.0))
    throw optionError("--row-pitch", "must be a finite number other than 0" + got(*m.row_pitch_mm));
  if (!m.axis.allFinite() || !(m.axis.norm() > 0) || !std::isfinite(m.axis.norm()))
    throw optionError("--axis", "expected a finite direction X Y Z, not zero");
  if (!m.T_world_start.matrix().allFinite())
    throw optionError("--start-pose", "expected finite numbers");
  requireFinite("--time-offset", m.time_offset_s);
  if (m.rate_hz && !(std::isfinite(*m.rate_hz) && *m.rate_hz > 0))
    throw optionError("--rate",
                      "must be a finite number > 0 (profiles per second)" + got(*m.rate_hz));
  requireFinite("--start-time", m.start_time_s);
  const StripeOptions& s = r.laser.stripe;
  if (!(s.threshold >= 0 && s.threshold <= 255))
    throw optionError("--threshold", "expected a grey value 0 to 255");
  if (!(std::isfinite(r.laser.board.square_m) && r.laser.board.square_m > 0))
    throw optionError("--square", "must be a finite number > 0 (mm)");
}

}  // namespace

std::optional<Format> formatFromName(const std::string& name) {
  for (const Format f : {Format::XzCsv, Format::RangeImage, Format::SickJson, Format::GocatorCsv,
                         Format::RobotProfiles, Format::LaserImages})
    if (formatName(f) == name) return f;
  return std::nullopt;
}

std::string formatName(Format format) {
  switch (format) {
    case Format::XzCsv:
      return "xz-csv";
    case Format::RangeImage:
      return "range-image";
    case Format::SickJson:
      return "sick-json";
    case Format::GocatorCsv:
      return "gocator-csv";
    case Format::RobotProfiles:
      return "robot-profiles";
    case Format::LaserImages:
      return "laser-images";
  }
  return {};
}

std::string formatNames() {
  return "xz-csv, range-image, sick-json, gocator-csv, robot-profiles, laser-images";
}

ImportSummary importRecording(ImportRequest r) {
  if (r.inputs.empty()) throw optionError("INPUT", "give at least one input file");
  checkOptions(r);
  if (r.format == Format::RobotProfiles) expandProfileFolder(r);
  std::vector<fs::path> all = r.inputs;
  for (const auto& f : r.intensity_images) all.push_back(f);
  for (const auto& f : r.encoder_files) all.push_back(f);
  if (r.profile_poses) all.push_back(*r.profile_poses);
  if (r.motion.pose_log) all.push_back(*r.motion.pose_log);
  if (r.motion.hand_eye) all.push_back(*r.motion.hand_eye);
  if (r.laser.camera) all.push_back(*r.laser.camera);
  if (r.laser.laser_plane) all.push_back(*r.laser.laser_plane);
  for (const auto& f : all) requireFile(f);
  checkOutputFolder(r.output, all, r.folder.force);
  if (r.folder.format_name.empty()) r.folder.format_name = formatName(r.format);

  VendorRecording rec;
  // The point budget over every pass: each reader gets what the passes before it left.
  std::size_t used = 0;
  const auto left = [&] { return r.max_points - used; };
  const auto addPass = [&rec, &used](VendorPass pass, const fs::path& from) {
    pass.name = from.stem().string();
    used += pass.rows * pass.width;
    rec.passes.push_back(std::move(pass));
  };
  r.xz.max_points = r.image.max_points = r.gocator.max_points = r.laser.max_points = r.max_points;
  switch (r.format) {
    case Format::XzCsv:
      rec.vendor = "generic XZ CSV";
      rec.z_direction = ZDirection::Range;
      for (const auto& f : r.inputs) {
        r.xz.max_points = left();
        addPass(readXzCsv(f, r.xz), f);
      }
      rec.notes.push_back("XZ CSV rows `profile, point, x, z[, intensity]`, values × " +
                          std::to_string(r.xz.to_mm) + " to mm.");
      break;
    case Format::RangeImage: {
      if (!r.intensity_images.empty() && r.intensity_images.size() != r.inputs.size())
        throw optionError("--intensity", "give one intensity image per range image (" +
                                             std::to_string(r.inputs.size()) + ")");
      if (!r.encoder_files.empty() && r.encoder_files.size() != r.inputs.size())
        throw optionError("--encoder", "give one encoder file per range image (" +
                                           std::to_string(r.inputs.size()) + ")");
      rec.vendor = "range image";
      rec.z_direction = ZDirection::Height;
      for (std::size_t i = 0; i < r.inputs.size(); ++i) {
        RangeImageOptions o = r.image;
        o.max_points = left();
        if (!r.intensity_images.empty()) o.intensity = r.intensity_images[i];
        if (!r.encoder_files.empty()) o.encoder = r.encoder_files[i];
        addPass(readRangeImage(r.inputs[i], o), r.inputs[i]);
      }
      rec.notes.push_back("16-bit range image: x = " + std::to_string(r.image.x_offset_mm) +
                          " + column × " + std::to_string(r.image.x_pitch_mm) +
                          " mm, z = " + std::to_string(r.image.z_offset_mm) + " + (pixel − " +
                          std::to_string(r.image.value_offset) + ") × " +
                          std::to_string(r.image.z_scale_mm) + " mm, pixel " +
                          std::to_string(r.image.invalid) + " = no return.");
      break;
    }
    case Format::SickJson:
      rec.vendor = "SICK";
      rec.model = "AppEngine height map";
      rec.z_direction = ZDirection::Height;
      for (const auto& f : r.inputs) addPass(readSickJson(f, left()), f);
      rec.notes.push_back(
          "SICK height map JSON: physical = Origin + pixel × PixelSize (mm), pixel 0 = no return "
          "(HandleZeroPixels: MissingData), the reflectance image as intensity, EncoderValue as "
          "the encoder.");
      break;
    case Format::GocatorCsv:
      rec.vendor = "LMI";
      rec.model = "Gocator";
      rec.z_direction = ZDirection::Height;
      for (const auto& f : r.inputs) {
        r.gocator.max_points = left();
        addPass(readGocatorCsv(f, r.gocator), f);
      }
      rec.notes.push_back(
          std::string("Gocator CSV export, values in ") +
          (r.gocator.counts ? "counts × the Info resolutions + the offsets" : "mm") +
          "; −32768 or empty = no return; Time in µs; Source " + std::to_string(r.gocator.source) +
          ".");
      break;
    case Format::RobotProfiles: {
      if (!r.profile_poses)
        throw optionError(
            "--poses", "give the robot pose of every profile (RobPoses.rob or x y z W P R lines)");
      rec.vendor = "line profiles with robot poses";
      rec.z_direction = ZDirection::Range;
      VendorPass pass = readRobotProfiles(r.inputs, *r.profile_poses, r.max_points);
      pass.name = "pass_0";
      rec.passes.push_back(std::move(pass));
      // The profile frame's origin is not the emitter: without it every ray is made up.
      if (!r.frame.standoff_mm)
        throw optionError("--standoff",
                          "robot-profiles: the profile files say nothing of where the laser's "
                          "emitter is (the sensor origin); give --standoff MM, its distance "
                          "before the profile frame's z = 0");
      rec.notes.push_back(
          "OpenCV YAML profiles (`scan_line`: x, y, z in mm, sensor frame) in name order, one "
          "flange pose `x y z W P R` (mm, deg, R = Rz·Ry·Rx) per profile.");
      break;
    }
    case Format::LaserImages:
      if (r.motion.pose_log)
        throw optionError("--poses", "laser-images takes one pose per frame (see --poses)");
      rec = readLaserImages(r.inputs, r.laser);
      break;
  }
  return writeDatasetFolder(rec, r.motion, r.frame, r.output, r.folder);
}

}  // namespace cellmap::import
