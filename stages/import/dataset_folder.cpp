#include "stages/import/dataset_folder.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/output_folder.hpp"
#include "pipeline/progress.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/profiles/ray_check.hpp"

namespace cellmap::import {

namespace fs = std::filesystem;

namespace {

ConfigError optionError(const std::string& option, const std::string& message) {
  return ConfigError(message, Location{{}, {}, option});
}

std::string fixed(double v, int decimals) {
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;  // no "-0.000"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string poseYaml(const Pose& T) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  emitPose(out, T);
  return out.c_str();
}

std::string quoted(const std::string& s) {
  YAML::Emitter out;
  out << YAML::DoubleQuoted << s;
  return out.c_str();
}

/// T_vendor_sensor: where cellmap's sensor frame (z away from the sensor) lies in the vendor's
/// profile frame.
Pose vendorFromSensor(ZDirection direction, double standoff_mm) {
  Pose T = Pose::Identity();
  if (direction == ZDirection::Height) {
    T.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();  // 180 deg about x
    T.translation() = Eigen::Vector3d(0.0, 0.0, standoff_mm * 1e-3);
  } else {
    T.translation() = Eigen::Vector3d(0.0, 0.0, -standoff_mm * 1e-3);
  }
  return T;
}

/// Per-pass values the folder needs, derived from the recording and the options.
struct PassPlan {
  const VendorPass* pass = nullptr;
  std::string folder;  ///< pass folder name
  std::vector<double> time_s;
  std::vector<std::int64_t> encoder;
  std::vector<StampedPose> poses;  ///< what poses.tum holds
  std::size_t valid = 0;
};

}  // namespace

std::string passFolderName(const std::string& pass_name, std::size_t index,
                           std::set<std::string>& used) {
  std::string name;
  for (const char c : pass_name)
    name +=
        (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  if (name.empty() || name == "." || name == ".." || name == "raw")
    name = "pass_" + std::to_string(index);
  if (!used.insert(name).second) {
    name += "_" + std::to_string(index);
    used.insert(name);
  }
  return name;
}

namespace {

Location passLocation(const VendorPass& pass, std::size_t row) {
  return Location{pass.sources.empty() ? std::string() : pass.sources.front().string(),
                  {},
                  "profile " + std::to_string(row)};
}

std::vector<double> stampsOf(const VendorPass& pass, const MotionOptions& motion) {
  std::vector<double> t = pass.time_s;
  if (t.empty()) {
    // Without stamps of its own a profile is 1 ms after the last, or 1 / rate.
    const double period = motion.rate_hz ? 1.0 / *motion.rate_hz : 1e-3;
    for (std::size_t r = 0; r < pass.rows; ++r)
      t.push_back(motion.start_time_s + static_cast<double>(r) * period);
  }
  for (std::size_t r = 1; r < t.size(); ++r)
    if (!(t[r] > t[r - 1]))
      throw InputError("time stamps must increase strictly: " + fixed(t[r], 9) + " s follows " +
                           fixed(t[r - 1], 9) + " s",
                       passLocation(pass, r));
  return t;
}

/// The farthest a linear axis travels from its first row: 10 km.
constexpr double kMaxTravelMm = 1e7;

/// A length of any size in a few characters (3.2e+300).
std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

/// The linear axis: positions (mm) of the rows along the axis.
std::vector<double> axisPositions(const VendorPass& pass, const MotionOptions& motion,
                                  std::string& how) {
  std::vector<double> pos;
  if (motion.mm_per_tick) {
    if (pass.encoder.empty())
      throw optionError("--mm-per-tick", "the input " + passLocation(pass, 0).file +
                                             " has no encoder values; use --row-pitch instead");
    // In double: the difference of two 64-bit counts may not fit in one.
    for (const auto e : pass.encoder)
      pos.push_back((static_cast<double>(e) - static_cast<double>(pass.encoder.front())) *
                    *motion.mm_per_tick);
    how = "encoder ticks x " + fixed(*motion.mm_per_tick, 6) + " mm per tick";
  } else if (motion.row_pitch_mm) {
    for (std::size_t r = 0; r < pass.rows; ++r)
      pos.push_back(static_cast<double>(r) * *motion.row_pitch_mm);
    how = "a fixed row pitch of " + fixed(*motion.row_pitch_mm, 6) + " mm";
  } else if (!pass.y_mm.empty()) {
    for (const double y : pass.y_mm) pos.push_back(y - pass.y_mm.front());
    how = "the sensor's own row positions (mm)";
    for (const double p : pos)
      if (!(std::abs(p) <= kMaxTravelMm))
        throw InputError("a row lies " + shortNumber(p) +
                             " mm along the axis from the first: more " +
                             "than the 10 km any axis travels",
                         passLocation(pass, 0));
    return pos;
  } else {
    throw optionError("--poses",
                      "the input " + passLocation(pass, 0).file +
                          " says nothing about where its profiles were: give a pose log "
                          "(--poses), encoder ticks (--mm-per-tick) or a row pitch (--row-pitch)");
  }
  // A linear axis of a robot cell travels metres: kilometres are a wrong --mm-per-tick or pitch.
  for (const double p : pos)
    if (!(std::abs(p) <= kMaxTravelMm))
      throw optionError(motion.mm_per_tick ? "--mm-per-tick" : "--row-pitch",
                        "puts a profile of " + passLocation(pass, 0).file + " " + shortNumber(p) +
                            " mm along the axis from the first: more than the 10 km any axis "
                            "travels");
  return pos;
}

/// Refuses a pass with points that make no physical sense as rays from their sensor
/// (profiles.load's rule, here before anything is written). Points in mm, vendor frame; z already
/// filtered by
/// --valid-z.
void checkRays(const VendorPass& pass, const std::vector<float>& z, const Pose& T_sensor_vendor_mm,
               const RangeWindow& window, bool window_given, const std::string& pass_name) {
  const Eigen::Matrix3d R = T_sensor_vendor_mm.linear();
  const Eigen::Vector3d t = T_sensor_vendor_mm.translation();
  RayCheck rays(window, RayCheck::Unit::Millimetre, "point");
  std::size_t valid = 0;
  for (std::size_t r = 0; r < pass.rows; ++r)
    for (std::size_t c = 0; c < pass.width; ++c) {
      const std::size_t i = pass.index(r, c);
      const Eigen::Vector3d p(pass.x[i], pass.y[i], z[i]);
      if (!p.allFinite()) continue;
      ++valid;
      rays.plausible((R * p + t) * 1e-3, r, c);
    }
  if (!rays.any()) return;
  throw InputError(
      rays.finding(pass_name, valid, window_given ? "--range" : "the default; --range") +
          "; give --standoff (mm from the sensor to the vendor's z = 0), "
          "--z-direction or --range MIN MAX",
      Location{passLocation(pass, 0).file, {}, {}});
}

void writeProfiles(const fs::path& path, const VendorPass& pass, std::size_t width,
                   const Pose& T_sensor_vendor_mm) {
  const bool with_intensity = !pass.intensity.empty();
  const Eigen::Matrix3f R = T_sensor_vendor_mm.linear().cast<float>();
  const Eigen::Vector3f t = T_sensor_vendor_mm.translation().cast<float>();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto fill = [&](auto& cloud) {
    cloud.is_dense = false;
    for (std::size_t r = 0; r < pass.rows; ++r)
      for (std::size_t c = 0; c < width; ++c) {
        auto& q = cloud[r * width + c];  // at(c, r) refuses a single-row cloud
        q.x = q.y = q.z = nan;
        if (c >= pass.width) continue;
        const std::size_t i = pass.index(r, c);
        const Eigen::Vector3f p(pass.x[i], pass.y[i], pass.z[i]);
        if (!p.allFinite()) continue;
        const Eigen::Vector3f s = R * p + t;
        q.x = s.x();
        q.y = s.y();
        q.z = s.z();
      }
  };
  const auto w = static_cast<std::uint32_t>(width);
  const auto h = static_cast<std::uint32_t>(pass.rows);
  // writeAtomically: a failed write (PCL's result, or its exception) says why in errno's words.
  if (with_intensity) {
    pcl::PointCloud<pcl::PointXYZI> cloud(w, h);
    fill(cloud);
    for (std::size_t r = 0; r < pass.rows; ++r)
      for (std::size_t c = 0; c < width; ++c)
        cloud[r * width + c].intensity = c < pass.width ? pass.intensity[pass.index(r, c)] : 0.0f;
    writeAtomically(path, [&](const fs::path& tmp) {
      const SilenceStderr quiet;  // PCL prints its own line for a full disk
      return pcl::io::savePCDFileBinaryCompressed(tmp.string(), cloud) == 0;
    });
  } else {
    pcl::PointCloud<pcl::PointXYZ> cloud(w, h);
    fill(cloud);
    writeAtomically(path, [&](const fs::path& tmp) {
      const SilenceStderr quiet;  // PCL prints its own line for a full disk
      return pcl::io::savePCDFileBinaryCompressed(tmp.string(), cloud) == 0;
    });
  }
}

void writeText(const fs::path& path, const std::string& text) { writeFileBytes(path, text); }

std::string stampsCsv(const PassPlan& p) {
  std::string out = "index,time,encoder\n";
  for (std::size_t r = 0; r < p.time_s.size(); ++r)
    out += std::to_string(r) + "," + fixed(p.time_s[r], 9) + "," +
           std::to_string(p.encoder.empty() ? 0 : p.encoder[r]) + "\n";
  return out;
}

/// Copies the inputs into raw/ under their own names (a clash gets the input's number in front).
std::vector<std::string> copyRaw(const std::vector<fs::path>& files, const fs::path& raw) {
  fs::create_directories(raw);
  std::set<std::string> used;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::string name = files[i].filename().string();
    if (!used.insert(name).second) {
      name = std::to_string(i) + "_" + name;
      used.insert(name);
    }
    std::error_code ec;
    fs::copy_file(files[i], raw / name, ec);
    if (ec)
      throw InputError("could not copy into raw/: " + ec.message(),
                       Location{files[i].string(), {}, {}});
    names.push_back(name);
  }
  return names;
}

}  // namespace

void checkOutputFolder(const fs::path& folder, const std::vector<fs::path>& inputs, bool force) {
  std::error_code ec;
  if (!fs::exists(folder, ec)) {
    checkWritable(folder, "-o", true);
    return;
  }
  const Location at{folder.string(), {}, {}};
  if (!fs::is_directory(folder, ec)) throw InputError("the output exists and is not a folder", at);
  if (!fs::is_empty(folder, ec) && !force)
    throw InputError("the output folder is not empty (give --force to replace it)", at);
  const fs::path out = fs::weakly_canonical(folder, ec);
  for (const auto& input : inputs) {
    const fs::path in = fs::weakly_canonical(input, ec);
    const auto rel = in.lexically_relative(out);
    if (!rel.empty() && *rel.begin() != "..")
      throw InputError("the input " + input.string() +
                           " lies inside the output folder, which an import replaces",
                       at);
  }
}

void writeDatasetWhole(const fs::path& folder, const std::vector<fs::path>& sources, bool force,
                       const DatasetWriter& write) {
  // Everything goes into a staging folder beside the target, holding the folder's lock, and is
  // swapped in whole (pipeline/output_folder.hpp); --force replaces the whole old dataset.
  OutputFolder out(folder, OutputFolderOptions{OldFiles::Drop, {}, false});
  const fs::path& tmp = out.staging();
  try {
    const std::vector<std::string> raw_names = copyRaw(sources, tmp / "raw");
    write(tmp, raw_names);
    (void)readDataset(tmp);  // the folder must read back as a dataset
    // Again under the lock: another writer may have filled the folder since checkOutputFolder.
    std::error_code ec;
    if (!force && fs::exists(folder, ec) && !fs::is_empty(folder, ec))
      throw InputError("the output folder is not empty (give --force to replace it)",
                       Location{folder.string(), {}, {}});
    (void)out.commit();
  } catch (const OutputError& e) {
    throw OutputError(out.inOutputTerms(e.message()), e.where());
  }
}

std::string yamlQuoted(const std::string& text) { return quoted(text); }

ImportSummary writeDatasetFolder(const VendorRecording& recording, const MotionOptions& motion,
                                 const FrameOptions& frame, const fs::path& folder,
                                 const FolderOptions& options) {
  if (recording.passes.empty()) throw Error("the recording holds no pass");
  ImportSummary summary;
  summary.folder = folder;

  // Which kind of motion, and are the options consistent with it.
  const bool per_profile = !recording.passes.front().T_world_flange.empty();
  const bool axis = motion.mm_per_tick || motion.row_pitch_mm;
  if (motion.mm_per_tick && motion.row_pitch_mm)
    throw optionError("--mm-per-tick", "give either --mm-per-tick or --row-pitch, not both");
  if (motion.pose_log && (axis || per_profile))
    throw optionError("--poses", per_profile ? "this format carries its own pose per profile"
                                             : "give either a pose log or a linear axis, not both");
  if (motion.rate_hz && !(*motion.rate_hz > 0))
    throw optionError("--rate", "must be > 0, got " + fixed(*motion.rate_hz, 6));
  if (motion.time_offset_s != 0.0 && !motion.pose_log)
    throw optionError("--time-offset", "a time offset only applies to a robot pose log (--poses)");
  const bool flange = per_profile || (motion.pose_log && motion.pose_frame == PoseFrame::Flange);
  if (flange && !motion.hand_eye)
    throw optionError(
        "--hand-eye",
        "flange poses need the hand-eye calibration T_flange_sensor (--hand-eye FILE)");
  if (!flange && motion.hand_eye)
    throw optionError("--hand-eye", "a hand-eye calibration applies only to flange poses");
  if (motion.pose_log && !motion.rate_hz)
    for (const auto& p : recording.passes)
      if (p.time_s.empty())
        throw optionError("--rate", "the input " + passLocation(p, 0).file +
                                        " has no time stamps to look its poses up in the log; "
                                        "give the profile rate (--rate HZ, --start-time S)");
  const Eigen::Vector3d axis_dir = motion.axis.norm() > 0 ? motion.axis.normalized() : motion.axis;
  if (!(motion.axis.norm() > 0)) throw optionError("--axis", "the axis direction must not be zero");

  // The frame: z direction and standoff.
  const ZDirection direction = frame.z_direction.value_or(recording.z_direction);
  std::size_t width = 0;
  double max_z = -std::numeric_limits<double>::infinity();
  std::vector<std::vector<float>> z_filtered;
  for (const auto& p : recording.passes) {
    width = std::max(width, p.width);
    std::vector<float> z = p.z;
    for (auto& v : z)
      if ((frame.valid_z_min_mm && v < *frame.valid_z_min_mm) ||
          (frame.valid_z_max_mm && v > *frame.valid_z_max_mm))
        v = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < z.size(); ++i)
      if (std::isfinite(z[i]) && std::isfinite(p.x[i])) max_z = std::max(max_z, double(z[i]));
    z_filtered.push_back(std::move(z));
  }
  if (!std::isfinite(max_z))
    throw InputError("holds no valid point at all", passLocation(recording.passes.front(), 0));
  double standoff = frame.standoff_mm.value_or(0.0);
  if (direction == ZDirection::Height && !frame.standoff_mm)
    standoff = std::ceil((max_z + 100.0) / 10.0) * 10.0;
  if (direction == ZDirection::Height && !(standoff > max_z))
    throw optionError("--standoff", "the sensor must lie above every point: the highest lies at " +
                                        fixed(max_z, 3) + " mm, the standoff is " +
                                        fixed(standoff, 3) + " mm");
  summary.standoff_mm = standoff;
  const bool own_frame = recording.T_vendor_sensor.has_value();
  if (own_frame && (frame.z_direction || frame.standoff_mm))
    throw optionError(frame.z_direction ? "--z-direction" : "--standoff",
                      "does not apply: this format's sensor frame follows from its calibration");
  const Pose T_vendor_sensor =
      own_frame ? *recording.T_vendor_sensor : vendorFromSensor(direction, standoff);
  Pose T_sensor_vendor_mm = T_vendor_sensor.inverse();
  T_sensor_vendor_mm.translation() *= 1e3;  // for points in mm

  // Every ray from the sensor origin must make physical sense before anything is written.
  const RangeWindow window = frame.range.value_or(kDefaultRange);
  if (!(window.min_m >= 0.0 && window.min_m < window.max_m && std::isfinite(window.max_m)))
    throw optionError("--range", "expected 0 <= MIN < MAX (mm)");
  {
    std::set<std::string> names;
    for (std::size_t k = 0; k < recording.passes.size(); ++k)
      checkRays(recording.passes[k], z_filtered[k], T_sensor_vendor_mm, window,
                frame.range.has_value(), passFolderName(recording.passes[k].name, k, names));
  }

  std::optional<Pose> T_flange_sensor;
  if (motion.hand_eye) T_flange_sensor = readHandEye(*motion.hand_eye) * T_vendor_sensor;
  std::vector<StampedPose> log;
  if (motion.pose_log) log = readPoseLog(*motion.pose_log, motion.pose_format);

  // Per pass: stamps and poses.
  std::vector<PassPlan> plans;
  std::set<std::string> used;
  for (std::size_t k = 0; k < recording.passes.size(); ++k) {
    const VendorPass& pass = recording.passes[k];
    PassPlan plan;
    plan.pass = &pass;
    plan.folder = passFolderName(pass.name, k, used);
    plan.time_s = stampsOf(pass, motion);
    plan.encoder = pass.encoder;
    for (std::size_t i = 0; i < pass.z.size(); ++i)
      plan.valid += std::isfinite(z_filtered[k][i]) && std::isfinite(pass.x[i]);
    if (per_profile) {
      for (std::size_t r = 0; r < pass.rows; ++r)
        plan.poses.push_back({plan.time_s[r], pass.T_world_flange[r]});
      summary.motion =
          "one robot flange pose per profile (" +
          (pass.sources.size() > pass.rows + 1 ? std::string("one file each")
                                               : pass.sources.back().filename().string()) +
          ")";
    } else if (motion.pose_log) {
      const double t0 = log.front().t, t1 = log.back().t;
      for (std::size_t r = 0; r < pass.rows; ++r) {
        const double t = plan.time_s[r] + motion.time_offset_s;
        if (t < t0 || t > t1)
          throw InputError("profile " + std::to_string(r) + " of " + passLocation(pass, r).file +
                               " at robot time " + fixed(t, 6) + " s (sensor time + time offset " +
                               fixed(motion.time_offset_s, 6) + " s) lies outside the log [" +
                               fixed(t0, 6) + ", " + fixed(t1, 6) +
                               "] s; poses are interpolated, never extrapolated",
                           Location{motion.pose_log->string(), {}, {}});
      }
      for (const auto& s : log) plan.poses.push_back({s.t, flange ? s.T : s.T * T_vendor_sensor});
      summary.motion = "the robot pose log " + motion.pose_log->filename().string() + " (" +
                       (flange ? "flange" : "sensor") + " poses, time offset " +
                       fixed(motion.time_offset_s, 6) + " s)";
    } else {
      std::string how;
      const std::vector<double> pos = axisPositions(pass, motion, how);
      for (std::size_t r = 0; r < pass.rows; ++r) {
        Pose T_world_vendor = motion.T_world_start;
        T_world_vendor.translation() += axis_dir * pos[r] * 1e-3;
        plan.poses.push_back({plan.time_s[r], T_world_vendor * T_vendor_sensor});
      }
      summary.motion = "a linear axis along (" + fixed(axis_dir.x(), 4) + ", " +
                       fixed(axis_dir.y(), 4) + ", " + fixed(axis_dir.z(), 4) + ") by " + how;
    }
    summary.profiles += pass.rows;
    summary.points += pass.rows * width;
    summary.valid_points += plan.valid;
    plans.push_back(std::move(plan));
  }
  summary.passes = plans.size();

  std::vector<fs::path> sources;
  for (const auto& p : plans)
    sources.insert(sources.end(), p.pass->sources.begin(), p.pass->sources.end());
  if (motion.pose_log) sources.push_back(*motion.pose_log);
  if (motion.hand_eye) sources.push_back(*motion.hand_eye);
  sources.insert(sources.end(), recording.extra_sources.begin(), recording.extra_sources.end());
  writeDatasetWhole(
      folder, sources, options.force,
      [&](const fs::path& tmp, const std::vector<std::string>& raw_names) {
        for (std::size_t k = 0; k < plans.size(); ++k) {
          const PassPlan& p = plans[k];
          const fs::path dir = tmp / p.folder;
          fs::create_directories(dir);
          VendorPass filtered = *p.pass;
          filtered.z = z_filtered[k];
          writeProfiles(dir / "profiles.pcd", filtered, width, T_sensor_vendor_mm);
          writeText(dir / "stamps.csv", stampsCsv(p));
          writeText(dir / "poses.tum",
                    tumText(p.poses,
                            flange ? "T_world_flange as the robot reported it, robot clock"
                                   : "T_world_sensor, sensor clock",
                            9));
        }
        const std::string name = options.name.empty()
                                     ? fs::absolute(folder).lexically_normal().filename().string()
                                     : options.name;
        std::ostringstream md;
        md << "# " << name << "\n\n";
        md << "Imported by `cellmap import " << options.format_name
           << "` from the vendor's export, "
           << "kept untouched in `raw/`. Everything else here is derived from it and can be made "
              "again with\n\n```\n"
           << options.command_line << "\n```\n\n";
        md << "## What was read\n\n";
        for (const auto& n : recording.notes) md << "- " << n << "\n";
        if (own_frame)
          md << "- Sensor frame: T_vendor_sensor = " << poseYaml(T_vendor_sensor)
             << " (m); points in `profiles.pcd` are in cellmap's sensor frame (x along the line, z "
                "away from the sensor, mm).\n";
        else
          md << "- Sensor frame: the vendor's z is "
             << (direction == ZDirection::Height ? "a height (towards the sensor)"
                                                 : "a range (away from the sensor)")
             << "; points in `profiles.pcd` are in cellmap's sensor frame (x along the line, z "
                "away "
                "from the sensor, mm): "
             << (direction == ZDirection::Height
                     ? "(x, −y, " + fixed(standoff, 3) + " − z), the sensor " + fixed(standoff, 3) +
                           " mm above the vendor's z = 0"
                     : "(x, y, z + " + fixed(standoff, 3) + ")")
             << ".\n";
        md << "- Poses: " << summary.motion << ".\n";
        md << "\n| pass | profiles | points per profile | valid points |\n| --- | --- | --- | --- "
              "|\n";
        for (const auto& p : plans)
          md << "| " << p.folder << " | " << p.pass->rows << " | " << width << " | " << p.valid
             << " |\n";
        md << "\n`raw/`: ";
        for (std::size_t i = 0; i < raw_names.size(); ++i)
          md << (i ? ", " : "") << "`" << raw_names[i] << "`";
        md << ".\n";
        writeText(tmp / "README.md", md.str());

        std::ostringstream y;
        y << "# Imported by cellmap import " << options.format_name
          << "; raw/ holds the export as it was. Format: datasets/README.md.\n";
        y << "format: cellmap-dataset/1\n";
        y << "name: " << quoted(name) << "\n";
        y << "sensor:\n";
        y << "  vendor: " << quoted(recording.vendor) << "\n";
        y << "  model: " << quoted(recording.model) << "\n";
        y << "  points_per_profile: " << width << "\n";
        y << "  units: mm\n";
        if (frame.range)
          y << "  range: [" << fixed(window.min_m * 1e3, 3) << " mm, "
            << fixed(window.max_m * 1e3, 3) << " mm]\n";
        y << "calibration:\n";
        y << "  poses: " << (flange ? "flange" : "sensor") << "\n";
        if (T_flange_sensor) y << "  T_flange_sensor: " << poseYaml(*T_flange_sensor) << "\n";
        y << "  time_offset: " << fixed(motion.pose_log ? motion.time_offset_s : 0.0, 9) << "\n";
        y << "passes:\n";
        for (const auto& p : plans) {
          y << "  - name: " << p.folder << "\n";
          y << "    profiles: " << p.folder << "/profiles.pcd\n";
          y << "    stamps: " << p.folder << "/stamps.csv\n";
          y << "    poses: " << p.folder << "/poses.tum\n";
        }
        writeText(tmp / "dataset.yaml", y.str());
      });
  return summary;
}

}  // namespace cellmap::import
