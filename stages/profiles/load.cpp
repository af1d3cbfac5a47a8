#include "stages/profiles/load.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

#include "pipeline/core/error.hpp"

namespace cellmap {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string_view trim(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return s;
}

std::optional<double> parseDouble(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
    return std::nullopt;
  return v;
}

std::optional<long long> parseInteger(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  long long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const auto pos = s.find(sep, start);
    out.push_back(
        s.substr(start, pos == std::string_view::npos ? std::string_view::npos : pos - start));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return out;
}

std::vector<std::string_view> splitWhitespace(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

std::string readWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open the file", Location{path.string(), {}, {}});
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Calls f(line_number, line) for each line of text (without the newline).
template <typename F>
void forEachLine(const std::string& text, F&& f) {
  std::size_t start = 0;
  int line = 1;
  while (start < text.size()) {
    auto end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    f(line, std::string_view(text).substr(start, end - start));
    start = end + 1;
    ++line;
  }
}

/// Reads one numeric field of a PCLPointCloud2 point as double.
double fieldValue(const std::uint8_t* p, std::uint8_t type) {
  switch (type) {
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    case pcl::PCLPointField::INT8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::UINT8: {
      std::uint8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::INT16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::UINT16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::INT32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::UINT32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

bool isNumericType(std::uint8_t type) {
  switch (type) {
    case pcl::PCLPointField::FLOAT32:
    case pcl::PCLPointField::FLOAT64:
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
      return true;
    default:
      return false;
  }
}

struct FieldAccess {
  std::uint32_t offset = 0;
  std::uint8_t type = 0;
};

/// The field of that name, or nullopt; throws if it exists but is not one numeric value.
std::optional<FieldAccess> findField(const pcl::PCLPointCloud2& cloud, const std::string& name,
                                     const fs::path& file) {
  for (const auto& f : cloud.fields) {
    if (f.name != name) continue;
    if (f.count != 1 || !isNumericType(f.datatype))
      throw InputError("field '" + name + "' must be a single number per point",
                       Location{file.string(), {}, {}});
    return FieldAccess{f.offset, f.datatype};
  }
  return std::nullopt;
}

/// Everything of one pass read before its points: stamps, poses and the PCD header.
struct PassPlan {
  std::size_t dataset_index = 0;
  std::vector<ProfileStamp> stamps;
  std::vector<Pose> T_world_sensor;  ///< per row
  bool has_intensity = false;
};

PassPlan planPass(const Dataset& dataset, std::size_t pass_index) {
  const PassSpec& pass = dataset.passes[pass_index];
  const std::string key = "passes[" + std::to_string(pass_index) + "] (" + pass.name + ")";
  PassPlan plan;
  plan.dataset_index = pass_index;

  // The PCD header: organized, width = points per profile, x y z [intensity].
  pcl::PCLPointCloud2 header;
  pcl::PCDReader reader;
  if (reader.readHeader(pass.profiles.string(), header) < 0)
    throw InputError("not a readable PCD file (header)",
                     Location{pass.profiles.string(), {}, key + ".profiles"});
  if (header.width != dataset.sensor.points_per_profile)
    throw InputError("PCD width is " + std::to_string(header.width) +
                         " but sensor.points_per_profile is " +
                         std::to_string(dataset.sensor.points_per_profile) +
                         " (the PCD must be organized: one row per profile)",
                     Location{pass.profiles.string(), {}, key + ".profiles"});
  for (const char* f : {"x", "y", "z"})
    if (!findField(header, f, pass.profiles))
      throw InputError(std::string("PCD has no field '") + f + "' (expected x y z [intensity])",
                       Location{pass.profiles.string(), {}, key + ".profiles"});
  plan.has_intensity = findField(header, "intensity", pass.profiles).has_value();

  plan.stamps = readStamps(pass.stamps);
  if (plan.stamps.size() != header.height)
    throw InputError("has " + std::to_string(plan.stamps.size()) + " profile rows but " +
                         pass.profiles.filename().string() + " has " +
                         std::to_string(header.height) + " profiles (its height)",
                     Location{pass.stamps.string(), {}, key + ".stamps"});

  // Sensor poses of every profile.
  const Trajectory trajectory = readTumTrajectory(pass.poses);
  const auto& calib = dataset.calibration;
  plan.T_world_sensor.reserve(plan.stamps.size());
  for (const auto& s : plan.stamps) {
    const double t = s.time + calib.time_offset_s;
    if (!trajectory.covers(t)) {
      std::ostringstream msg;
      msg.precision(9);
      msg << "pass '" << pass.name << "' profile " << s.index << ": robot time " << t
          << " s (sensor time " << s.time << " s + time_offset " << calib.time_offset_s
          << " s) lies outside the pose log [" << trajectory.startTime() << ", "
          << trajectory.endTime() << "] s of " << pass.poses.string()
          << "; poses are interpolated, never extrapolated";
      throw InputError(msg.str(), Location{pass.stamps.string(), s.line, key + ".stamps"});
    }
    const Pose T_world_logged = trajectory.at(t);
    if (calib.poses == PoseFrame::Flange) {
      const Pose& T_world_flange = T_world_logged;
      plan.T_world_sensor.push_back(T_world_flange * *calib.T_flange_sensor);
    } else {
      plan.T_world_sensor.push_back(T_world_logged);
    }
  }
  return plan;
}

}  // namespace

std::vector<ProfileStamp> readStamps(const fs::path& path) {
  const std::string text = readWholeFile(path);
  const std::string file = path.string();
  std::vector<ProfileStamp> rows;
  bool header_seen = false;
  forEachLine(text, [&](int line, std::string_view raw) {
    const Location at{file, line, {}};
    if (!header_seen) {
      const auto names = split(raw, ',');
      bool ok = names.size() == 3;
      const char* expected[] = {"index", "time", "encoder"};
      for (std::size_t i = 0; ok && i < 3; ++i) ok = trim(names[i]) == expected[i];
      if (!ok)
        throw InputError(
            "expected the header 'index,time,encoder', got '" + std::string(trim(raw)) + "'", at);
      header_seen = true;
      return;
    }
    if (trim(raw).empty()) return;
    const auto cells = split(raw, ',');
    if (cells.size() != 3)
      throw InputError("expected 3 comma-separated values (index,time,encoder), got " +
                           std::to_string(cells.size()),
                       at);
    const auto index = parseInteger(cells[0]);
    if (!index || *index != static_cast<long long>(rows.size()))
      throw InputError("expected profile index " + std::to_string(rows.size()) +
                           " (the row), got '" + std::string(trim(cells[0])) + "'",
                       at);
    const auto time = parseDouble(cells[1]);
    if (!time)
      throw InputError("expected a finite time in s, got '" + std::string(trim(cells[1])) + "'",
                       at);
    if (!rows.empty() && !(*time > rows.back().time)) {
      std::ostringstream msg;
      msg.precision(12);
      msg << "stamps must increase strictly: " << *time << " s follows " << rows.back().time
          << " s";
      throw InputError(msg.str(), at);
    }
    const auto encoder = parseInteger(cells[2]);
    if (!encoder)
      throw InputError(
          "expected an integer encoder count, got '" + std::string(trim(cells[2])) + "'", at);
    rows.push_back({static_cast<std::uint32_t>(*index), *time, *encoder, line});
  });
  if (!header_seen)
    throw InputError("empty file; expected the header 'index,time,encoder'",
                     Location{file, {}, {}});
  return rows;
}

Trajectory readTumTrajectory(const fs::path& path) {
  const std::string text = readWholeFile(path);
  const std::string file = path.string();
  std::vector<StampedPose> poses;
  forEachLine(text, [&](int line, std::string_view raw) {
    const auto hash = raw.find('#');
    if (hash != std::string_view::npos) raw = raw.substr(0, hash);
    const auto tokens = splitWhitespace(raw);
    if (tokens.empty()) return;
    const Location at{file, line, {}};
    if (tokens.size() != 8)
      throw InputError(
          "expected 8 values 't x y z qx qy qz qw', got " + std::to_string(tokens.size()), at);
    double v[8];
    for (std::size_t i = 0; i < 8; ++i) {
      const auto d = parseDouble(tokens[i]);
      if (!d)
        throw InputError("value " + std::to_string(i + 1) + " is not a finite number: '" +
                             std::string(tokens[i]) + "'",
                         at);
      v[i] = *d;
    }
    if (!poses.empty() && !(v[0] > poses.back().t)) {
      std::ostringstream msg;
      msg.precision(12);
      msg << "pose stamps must increase strictly: " << v[0] << " s follows " << poses.back().t
          << " s";
      throw InputError(msg.str(), at);
    }
    try {
      poses.push_back({v[0], makePose({v[1], v[2], v[3]}, {v[4], v[5], v[6], v[7]})});
    } catch (const Error& e) {
      throw InputError(e.message(), at);
    }
  });
  if (poses.empty()) throw InputError("the pose log holds no poses", Location{file, {}, {}});
  return Trajectory(std::move(poses));
}

LoadResult loadDataset(const Dataset& dataset, const LoadOptions& options,
                       const LoadProgress& progress) {
  const auto start = Clock::now();

  // Which passes, in which order.
  std::vector<std::size_t> selected;
  if (options.passes.empty()) {
    for (std::size_t i = 0; i < dataset.passes.size(); ++i) selected.push_back(i);
  } else {
    for (const auto& name : options.passes) {
      const auto i = dataset.findPass(name);
      if (!i) {
        std::string names;
        for (const auto& p : dataset.passes) names += (names.empty() ? "" : ", ") + p.name;
        throw ConfigError(
            "dataset " + dataset.yaml.string() + " has no pass '" + name + "'; it has: " + names,
            Location{{}, {}, "passes"});
      }
      if (std::find(selected.begin(), selected.end(), *i) != selected.end())
        throw ConfigError("pass '" + name + "' is listed twice", Location{{}, {}, "passes"});
      selected.push_back(*i);
    }
  }

  // Everything cheap first (headers, stamps, poses), so a bad file fails before the heavy reading.
  std::vector<PassPlan> plans;
  std::size_t total_profiles = 0;
  std::size_t total_slots = 0;
  bool all_intensity = options.keep_intensity;
  for (const auto i : selected) {
    plans.push_back(planPass(dataset, i));
    total_profiles += plans.back().stamps.size();
    total_slots += plans.back().stamps.size() * dataset.sensor.points_per_profile;
    all_intensity = all_intensity && plans.back().has_intensity;
  }

  LoadResult result;
  SensorCloud& cloud = result.cloud;
  cloud.reserve(total_slots);
  if (all_intensity) cloud.intensity.reserve(total_slots);
  cloud.profiles.reserve(total_profiles);
  const double scale = dataset.sensor.scale_to_m;
  std::size_t profiles_done = 0;
  if (progress) progress(0, total_profiles);

  for (const auto& plan : plans) {
    const auto pass_start = Clock::now();
    const PassSpec& pass = dataset.passes[plan.dataset_index];
    const std::string key =
        "passes[" + std::to_string(plan.dataset_index) + "] (" + pass.name + ")";
    const auto pass_id = static_cast<std::uint32_t>(cloud.passes.size());
    cloud.passes.push_back(pass.name);

    pcl::PCLPointCloud2 pcd;
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // our message says what went wrong
    if (pcl::io::loadPCDFile(pass.profiles.string(), pcd) < 0)
      throw InputError("not a readable PCD file",
                       Location{pass.profiles.string(), {}, key + ".profiles"});
    if (pcd.width != dataset.sensor.points_per_profile || pcd.height != plan.stamps.size())
      throw InputError("PCD changed while reading (width/height differ from its header)",
                       Location{pass.profiles.string(), {}, key + ".profiles"});
    const std::size_t expected_bytes = static_cast<std::size_t>(pcd.row_step) * pcd.height;
    if (pcd.row_step < pcd.width * pcd.point_step || pcd.data.size() < expected_bytes)
      throw InputError("PCD data is shorter than its header says",
                       Location{pass.profiles.string(), {}, key + ".profiles"});
    const FieldAccess fx = *findField(pcd, "x", pass.profiles);
    const FieldAccess fy = *findField(pcd, "y", pass.profiles);
    const FieldAccess fz = *findField(pcd, "z", pass.profiles);
    const auto fi = findField(pcd, "intensity", pass.profiles);
    const bool xyz_float =
        fx.type == pcl::PCLPointField::FLOAT32 && fy.type == fx.type && fz.type == fx.type;

    PassLoadStats stats;
    stats.name = pass.name;
    stats.profiles = pcd.height;
    stats.points_read = static_cast<std::size_t>(pcd.width) * pcd.height;
    stats.has_intensity = fi.has_value();

    for (std::uint32_t row = 0; row < pcd.height; ++row) {
      const auto profile_id = static_cast<std::uint32_t>(cloud.profiles.size());
      ProfileInfo info;
      info.pass = pass_id;
      info.index = row;
      info.stamp = plan.stamps[row].time;
      info.T_world_sensor = plan.T_world_sensor[row];
      const Eigen::Matrix3d R = info.T_world_sensor.linear() * scale;
      const Eigen::Vector3d t = info.T_world_sensor.translation();
      cloud.profiles.push_back(info);

      const std::uint8_t* p = pcd.data.data() + static_cast<std::size_t>(row) * pcd.row_step;
      std::size_t kept = 0;
      for (std::uint32_t col = 0; col < pcd.width; ++col, p += pcd.point_step) {
        Eigen::Vector3d ps;
        if (xyz_float) {
          float v[3];
          std::memcpy(&v[0], p + fx.offset, 4);
          std::memcpy(&v[1], p + fy.offset, 4);
          std::memcpy(&v[2], p + fz.offset, 4);
          ps = Eigen::Vector3d(v[0], v[1], v[2]);
        } else {
          ps = Eigen::Vector3d(fieldValue(p + fx.offset, fx.type),
                               fieldValue(p + fy.offset, fy.type),
                               fieldValue(p + fz.offset, fz.type));
        }
        if (!ps.allFinite()) continue;
        const Eigen::Vector3f pw = (R * ps + t).cast<float>();
        if (!pw.allFinite()) continue;  // overflow to float: as unusable as a missing return
        cloud.push(pw, profile_id);
        if (all_intensity)
          cloud.intensity.push_back(static_cast<float>(fieldValue(p + fi->offset, fi->type)));
        ++kept;
      }
      stats.points_kept += kept;
      if (kept == 0) ++stats.empty_profiles;
      ++profiles_done;
      if (progress && (profiles_done % 256 == 0)) progress(profiles_done, total_profiles);
    }
    stats.points_dropped = stats.points_read - stats.points_kept;
    stats.seconds = secondsSince(pass_start);

    result.stats.profiles += stats.profiles;
    result.stats.points_read += stats.points_read;
    result.stats.points_kept += stats.points_kept;
    result.stats.points_dropped += stats.points_dropped;
    result.stats.passes.push_back(std::move(stats));
  }
  if (progress) progress(profiles_done, total_profiles);
  result.stats.seconds = secondsSince(start);
  return result;
}

}  // namespace cellmap
