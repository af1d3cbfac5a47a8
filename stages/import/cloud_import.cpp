#include "stages/import/cloud_import.hpp"

#include <cmath>
#include <set>
#include <sstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/io/pcd.hpp"
#include "stages/profiles/cloud_pass.hpp"

namespace cellmap::import {

namespace fs = std::filesystem;

namespace {

ConfigError optionError(const std::string& option, const std::string& message) {
  return ConfigError(message, Location{{}, {}, option});
}

/// A length in m as dataset.yaml writes it: with its unit, exactly enough digits to read back.
std::string metres(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v << " m";
  return s.str();
}

void checkOptions(const CloudImportRequest& r) {
  if (r.inputs.empty()) throw optionError("INPUT", "give at least one .pcd or .ply cloud");
  if (r.units != "m" && r.units != "mm")
    throw optionError("--units", "expected m or mm, got '" + r.units + "'");
  const int given = (r.trajectory ? 1 : 0) + (r.origin_m ? 1 : 0) + (r.no_origins ? 1 : 0);
  if (given > 1)
    throw optionError(r.no_origins ? "--no-origins" : "--origin",
                      "give at most one of --trajectory, --origin and --no-origins: each says "
                      "where the rays came from");
  if (r.origin_m && !r.origin_m->allFinite())
    throw optionError("--origin", "expected three finite lengths");
  if (r.trajectory && r.time_field.empty())
    throw optionError("--time-field", "expected the name of the per-point time field");
  if (r.max_points == 0) throw optionError("--max-points", "must be > 0");
  if (r.range &&
      !(r.range->min_m >= 0.0 && r.range->min_m < r.range->max_m && std::isfinite(r.range->max_m)))
    throw optionError("--range", "expected 0 <= MIN < MAX, finite");
  for (const auto& input : r.inputs) {
    const std::string ext = lowerExtension(input);
    if (ext != ".pcd" && ext != ".ply")
      throw InputError("expected a .pcd or .ply point cloud", Location{input.string(), {}, {}});
  }
}

/// The inputs' points, refused above --max-points: a PCD by its header before it is read; a PLY
/// is read whole (its file size bounds it) and counted.
void checkPointBudget(const CloudImportRequest& r) {
  std::uint64_t total = 0;
  for (const auto& input : r.inputs) {
    if (lowerExtension(input) != ".pcd") continue;
    total += io::readPcdHeader(input).points;
    if (total > r.max_points)
      throw InputError("the clouds hold " + std::to_string(total) +
                           " points up to this one, more than --max-points " +
                           std::to_string(r.max_points) +
                           " (raise it if the cloud really is that large)",
                       Location{input.string(), {}, {}});
  }
}

}  // namespace

CloudImportSummary importCloud(const CloudImportRequest& r, const ProgressCallback& progress) {
  checkOptions(r);
  std::vector<fs::path> sources = r.inputs;
  if (r.trajectory) sources.push_back(*r.trajectory);
  checkOutputFolder(r.output, sources, r.folder.force);
  checkPointBudget(r);

  // The dataset as it will be, but reading the inputs where they are: every message names the
  // user's own file.
  Dataset dataset;
  dataset.folder = r.output;
  dataset.yaml = r.output / "dataset.yaml";
  dataset.sensor.units = r.units;
  dataset.sensor.scale_to_m = r.units == "mm" ? 1e-3 : 1.0;
  dataset.sensor.range = r.range;
  CloudImportSummary summary;
  summary.folder = r.output;
  std::set<std::string> used;
  for (std::size_t k = 0; k < r.inputs.size(); ++k) {
    const fs::path& input = r.inputs[k];
    PassSpec pass;
    pass.name = passFolderName(input.stem().string(), k, used);
    CloudPassSpec cloud;
    cloud.file = input;
    CloudPassSummary s;
    s.name = pass.name;
    if (r.trajectory) {
      cloud.origins = CloudOrigins::Trajectory;
      cloud.trajectory = *r.trajectory;
      cloud.time_field = r.time_field;
    } else if (r.origin_m) {
      cloud.origins = CloudOrigins::Fixed;
      cloud.origin_m = *r.origin_m;
    } else if (!r.no_origins) {
      // What the file has, its own origins or none, is known once it is read (below).
      cloud.origins = CloudOrigins::PerPoint;
    }
    pass.cloud = cloud;
    dataset.passes.push_back(pass);
    summary.passes.push_back(s);
  }

  CloudPassCheck check;
  check.range = r.range.value_or(kDefaultRange);
  check.range_from = r.range ? "--range" : "the default; --range";
  check.units_key = "--units";
  check.time_key = "--time-field";
  check.refuse_hint = "or give --range MIN MAX";
  check.per_point_if_present = !r.trajectory && !r.origin_m && !r.no_origins;
  std::size_t total = 0;
  ProgressTicker ticker(progress, dataset.passes.size(), "clouds", 1);
  for (std::size_t k = 0; k < dataset.passes.size(); ++k, ticker.tick()) {
    SensorCloud cloud;
    CloudOrigins loaded = CloudOrigins::None;
    const PassLoadStats stats = loadCloudPass(dataset, k, check, cloud, &loaded);
    // The dataset says what the pass was loaded with.
    dataset.passes[k].cloud->origins = loaded;
    summary.passes[k].origins = loaded;
    summary.passes[k].origins_implied = check.per_point_if_present && loaded == CloudOrigins::None;
    total += stats.points_read;
    if (total > r.max_points)
      throw InputError("the clouds hold " + std::to_string(total) +
                           " points up to this one, more than --max-points " +
                           std::to_string(r.max_points),
                       Location{r.inputs[k].string(), {}, {}});
    summary.passes[k].points = stats.points_read;
    summary.passes[k].valid_points = stats.points_kept;
    summary.passes[k].profiles = stats.profiles;
  }

  writeDatasetWhole(
      r.output, sources, r.folder.force,
      [&](const fs::path& tmp, const std::vector<std::string>& raw) {
        const std::string name = r.folder.name.empty()
                                     ? fs::absolute(r.output).lexically_normal().filename().string()
                                     : r.folder.name;
        std::ostringstream y;
        y << "# Imported by cellmap import cloud; each pass reads its cloud from raw/ as it was "
             "given. Format: datasets/README.md.\n";
        y << "format: cellmap-dataset/1\n";
        y << "name: " << yamlQuoted(name) << "\n";
        y << "sensor:\n";
        y << "  vendor: \"\"\n";
        y << "  model: \"world-frame point cloud\"\n";
        y << "  units: " << r.units << "      # of the clouds' coordinates and origins\n";
        if (r.range)
          y << "  range: [" << metres(r.range->min_m) << ", " << metres(r.range->max_m) << "]\n";
        y << "passes:\n";
        for (std::size_t k = 0; k < dataset.passes.size(); ++k) {
          const CloudPassSpec& c = *dataset.passes[k].cloud;
          y << "  - name: " << dataset.passes[k].name << "\n";
          y << "    cloud: raw/" << raw[k] << "\n";
          y << "    origins: " << cloudOriginsName(c.origins) << "\n";
          if (c.origins == CloudOrigins::Trajectory) {
            y << "    trajectory: raw/" << raw.back() << "\n";
            y << "    time_field: " << yamlQuoted(c.time_field) << "\n";
          }
          if (c.origins == CloudOrigins::Fixed)
            y << "    origin: [" << metres(c.origin_m.x()) << ", " << metres(c.origin_m.y()) << ", "
              << metres(c.origin_m.z()) << "]\n";
        }
        writeFileBytes(tmp / "dataset.yaml", y.str());

        std::ostringstream md;
        md << "# " << name << "\n\n";
        md << "Imported by `cellmap import cloud` from world-frame point clouds, kept untouched in "
              "`raw/`; the passes read them from there. Made with\n\n```\n"
           << r.folder.command_line << "\n```\n\n";
        md << "Coordinates in " << r.units << ", world frame.\n\n";
        md << "| pass | file | points | valid | origins | profiles |\n"
              "| --- | --- | --- | --- | --- | --- |\n";
        for (std::size_t k = 0; k < summary.passes.size(); ++k) {
          const CloudPassSummary& s = summary.passes[k];
          md << "| " << s.name << " | `raw/" << raw[k] << "` | " << s.points << " | "
             << s.valid_points << " | " << cloudOriginsName(s.origins)
             << (s.origins_implied ? " (the file has no vp_x vp_y vp_z)" : "") << " | "
             << s.profiles << " |\n";
        }
        md << "\nOrigins: `per_point` = the file's vp_x vp_y vp_z; `trajectory` = T_world_sensor "
              "of "
              "the TUM file at each point's time; `fixed` = one sensor position; `none` = unknown: "
              "only map.endpoints maps this data (map.octomap refuses it: it would carve free "
              "space "
              "along rays nobody knows).\n";
        writeFileBytes(tmp / "README.md", md.str());
      });
  return summary;
}

}  // namespace cellmap::import
