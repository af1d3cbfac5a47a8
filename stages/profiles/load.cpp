#include "stages/profiles/load.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "pipeline/io/pcd.hpp"
#include "stages/profiles/cloud_pass.hpp"
#include "stages/profiles/ray_check.hpp"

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

  // The PCD header (checked against the file's size): organized, width = points per profile,
  // x y z [intensity], one value each.
  const io::PcdHeader header = io::readPcdHeader(pass.profiles);
  if (header.width != dataset.sensor.points_per_profile)
    throw InputError("PCD width is " + std::to_string(header.width) +
                         " but sensor.points_per_profile is " +
                         std::to_string(dataset.sensor.points_per_profile) +
                         " (the PCD must be organized: one row per profile)",
                     Location{pass.profiles.string(), {}, key + ".profiles"});
  for (const char* f : {"x", "y", "z"})
    if (!header.scalar(f))
      throw InputError(std::string("PCD has no field '") + f + "' (expected x y z [intensity])",
                       Location{pass.profiles.string(), {}, key + ".profiles"});
  plan.has_intensity = header.scalar("intensity") != nullptr;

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

/// Adds a loaded pass's counts to the load's.
void addPass(LoadStats& total, PassLoadStats pass) {
  total.profiles += pass.profiles;
  total.points_read += pass.points_read;
  total.points_kept += pass.points_kept;
  total.points_dropped += pass.points_dropped;
  total.points_behind += pass.points_behind;
  total.points_outside_range += pass.points_outside_range;
  total.passes.push_back(std::move(pass));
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

std::vector<std::size_t> selectPasses(const Dataset& dataset,
                                      const std::vector<std::string>& names) {
  std::vector<std::size_t> selected;
  if (names.empty()) {
    for (std::size_t i = 0; i < dataset.passes.size(); ++i) selected.push_back(i);
    return selected;
  }
  for (const auto& name : names) {
    const auto i = dataset.findPass(name);
    if (!i) {
      std::string all;
      for (const auto& p : dataset.passes) all += (all.empty() ? "" : ", ") + p.name;
      throw ConfigError(
          "dataset " + dataset.yaml.string() + " has no pass '" + name + "'; it has: " + all,
          Location{{}, {}, "passes"});
    }
    if (std::find(selected.begin(), selected.end(), *i) != selected.end())
      throw ConfigError("pass '" + name + "' is listed twice", Location{{}, {}, "passes"});
    selected.push_back(*i);
  }
  return selected;
}

SensorCloud expectedCloud(const Dataset& dataset, const LoadOptions& options) {
  SensorCloud cloud;
  for (const auto i : selectPasses(dataset, options.passes)) {
    const PassSpec& pass = dataset.passes[i];
    cloud.passes.push_back(pass.name);
    if (pass.cloud) cloud.origins = std::max(cloud.origins, rayOriginsOf(pass.cloud->origins));
  }
  return cloud;
}

LoadResult loadDataset(const Dataset& dataset, const LoadOptions& options,
                       const LoadProgress& progress) {
  const auto start = Clock::now();

  const std::vector<std::size_t> selected = selectPasses(dataset, options.passes);

  // Everything cheap first (headers, stamps, poses), so a bad file fails before the heavy reading.
  // World-cloud passes are planned as they load (their trajectory first) and carry no intensity.
  std::vector<PassPlan> plans;
  std::size_t total_profiles = 0;
  std::size_t total_slots = 0;
  bool all_intensity = options.keep_intensity;
  for (const auto i : selected) {
    if (dataset.passes[i].cloud) {
      all_intensity = false;
      continue;
    }
    plans.push_back(planPass(dataset, i));
    total_profiles += plans.back().stamps.size();
    total_slots += plans.back().stamps.size() * dataset.sensor.points_per_profile;
    all_intensity = all_intensity && plans.back().has_intensity;
  }

  // The range window every point must lie in.
  LoadResult result;
  result.stats.range = kDefaultRange;
  result.stats.range_from = "default";
  std::string range_source =
      "the default range; give the sensor's own as sensor.range in " + dataset.yaml.string();
  if (options.range) {
    result.stats.range = *options.range;
    result.stats.range_from = "profiles.load range";
    range_source = "profiles.load range";
  } else if (dataset.sensor.range) {
    result.stats.range = *dataset.sensor.range;
    result.stats.range_from = "sensor.range";
    range_source = "sensor.range of " + dataset.yaml.string();
  }

  SensorCloud& cloud = result.cloud;
  cloud.reserve(total_slots);  // every PCD's size was checked against its file
  if (all_intensity) cloud.intensity.reserve(total_slots);
  cloud.profiles.reserve(total_profiles);
  const double scale = dataset.sensor.scale_to_m;
  std::size_t profiles_done = 0;
  if (progress) progress(0, total_profiles);

  CloudPassCheck cloud_check;
  cloud_check.range = result.stats.range;
  cloud_check.range_from = range_source;
  cloud_check.implausible_rays = options.implausible_rays;
  std::size_t next_plan = 0;
  for (const auto selected_index : selected) {
    if (dataset.passes[selected_index].cloud) {
      PassLoadStats stats = loadCloudPass(dataset, selected_index, cloud_check, cloud);
      cloud.origins =
          std::max(cloud.origins, rayOriginsOf(dataset.passes[selected_index].cloud->origins));
      addPass(result.stats, std::move(stats));
      continue;
    }
    const PassPlan& plan = plans[next_plan++];
    const auto pass_start = Clock::now();
    const PassSpec& pass = dataset.passes[plan.dataset_index];
    const std::string key =
        "passes[" + std::to_string(plan.dataset_index) + "] (" + pass.name + ")";
    const Location at{pass.profiles.string(), {}, key + ".profiles"};
    const auto pass_id = static_cast<std::uint32_t>(cloud.passes.size());
    cloud.passes.push_back(pass.name);

    const io::PcdCloud pcd = io::readPcd(pass.profiles);
    const io::PcdHeader& h = pcd.header();
    const auto x = pcd.scalar("x");
    const auto y = pcd.scalar("y");
    const auto z = pcd.scalar("z");
    const auto intensity = pcd.scalar("intensity");
    if (h.width != dataset.sensor.points_per_profile || h.height != plan.stamps.size() || !x ||
        !y || !z || (all_intensity && !intensity))
      throw InputError("PCD changed while reading (its header differs from the first read)", at);
    const bool xyz_float = x->type() == io::PcdType::Float32 && y->type() == io::PcdType::Float32 &&
                           z->type() == io::PcdType::Float32;

    PassLoadStats stats;
    stats.name = pass.name;
    stats.profiles = h.height;
    stats.points_read = static_cast<std::size_t>(h.points);
    stats.has_intensity = intensity.has_value();
    RayCheck rays(result.stats.range);
    std::size_t implausible_dropped = 0;

    for (std::uint32_t row = 0; row < h.height; ++row) {
      const auto profile_id = static_cast<std::uint32_t>(cloud.profiles.size());
      ProfileInfo info;
      info.pass = pass_id;
      info.index = row;
      info.stamp = plan.stamps[row].time;
      info.T_world_sensor = plan.T_world_sensor[row];
      const Pose T_world_sensor = info.T_world_sensor;
      cloud.profiles.push_back(info);

      std::size_t kept = 0;
      const std::size_t first = static_cast<std::size_t>(row) * h.width;
      for (std::uint32_t col = 0; col < h.width; ++col) {
        const std::size_t i = first + col;
        Eigen::Vector3d p_sensor =
            xyz_float ? Eigen::Vector3d(x->float32(i), y->float32(i), z->float32(i))
                      : Eigen::Vector3d((*x)[i], (*y)[i], (*z)[i]);
        if (p_sensor.hasNaN()) continue;  // no return
        if (!p_sensor.allFinite())
          throw InputError("pass '" + pass.name + "' profile " + std::to_string(row) + ", column " +
                               std::to_string(col) +
                               ": an infinite coordinate (NaN is the only 'no return')",
                           at);
        p_sensor *= scale;
        if (!rays.plausible(p_sensor, row, col) &&
            options.implausible_rays == ImplausibleRays::Drop) {
          ++implausible_dropped;
          continue;
        }
        const Eigen::Vector3f p_world = (T_world_sensor * p_sensor).cast<float>();
        if (!p_world.allFinite()) continue;  // overflow to float: as unusable as no return
        float value = 0.0f;
        if (all_intensity) {
          value = static_cast<float>((*intensity)[i]);
          if (!std::isfinite(value))
            throw InputError("pass '" + pass.name + "' profile " + std::to_string(row) +
                                 ", column " + std::to_string(col) +
                                 ": the intensity of a valid point is not a finite float",
                             at);
        }
        cloud.push(p_world, profile_id);
        if (all_intensity) cloud.intensity.push_back(value);
        ++kept;
      }
      stats.points_kept += kept;
      if (kept == 0) ++stats.empty_profiles;
      ++profiles_done;
      if (progress && (profiles_done % 256 == 0)) progress(profiles_done, total_profiles);
    }
    stats.points_behind = rays.behind();
    stats.points_outside_range = rays.outside();
    if (options.implausible_rays == ImplausibleRays::Refuse && rays.any())
      throw InputError(rays.finding(pass.name, stats.points_read, range_source) +
                           "; check the sensor frame (z is the range away from the sensor) and "
                           "T_flange_sensor, or set profiles.load implausible_rays: drop or keep",
                       at);
    stats.points_dropped = stats.points_read - stats.points_kept - implausible_dropped;
    stats.seconds = secondsSince(pass_start);

    addPass(result.stats, std::move(stats));
  }
  if (progress) progress(profiles_done, total_profiles);
  result.stats.seconds = secondsSince(start);
  return result;
}

}  // namespace cellmap
