#pragma once
/// `cellmap import cloud FILE.pcd|FILE.ply ... -o DIR`: world-frame point clouds -> a dataset
/// folder of world-cloud passes (datasets/README.md, "World-cloud passes"). One input is one
/// pass. The inputs are copied untouched into raw/ and the passes read them from there: nothing
/// is derived from them but dataset.yaml and README.md.
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/progress_callback.hpp"
#include "stages/import/dataset_folder.hpp"
#include "stages/import/recording.hpp"
#include "stages/profiles/dataset.hpp"

namespace cellmap::import {

/// Everything one cloud import needs. At most one of trajectory, origin_m and no_origins; with
/// none of them each input's origins are its vp_x vp_y vp_z where it has them, else none.
struct CloudImportRequest {
  std::vector<std::filesystem::path> inputs;  ///< .pcd or .ply, world frame
  std::filesystem::path output;
  std::string units = "m";  ///< of the coordinates (and origins): "m" or "mm"
  std::optional<std::filesystem::path> trajectory;  ///< TUM: T_world_sensor, the cloud's clock
  std::string time_field = "time";                  ///< with trajectory: the per-point time (s)
  std::optional<Eigen::Vector3d> origin_m;          ///< one fixed sensor position (world, m)
  bool no_origins = false;                          ///< origins unknown, even if the file has some
  std::optional<RangeWindow> range;  ///< |point - origin| must lie in it; default kDefaultRange
  std::size_t max_points = kDefaultMaxPoints;  ///< over every input
  FolderOptions folder;
};

/// One imported pass.
struct CloudPassSummary {
  std::string name;  ///< the pass (folder) name
  CloudOrigins origins = CloudOrigins::None;
  bool origins_implied = false;  ///< none because the file has none and no option gave any
  std::size_t points = 0;        ///< points in the file
  std::size_t valid_points = 0;  ///< finite points
  std::size_t profiles = 0;      ///< profiles the origins group into
};

/// What a cloud import wrote.
struct CloudImportSummary {
  std::filesystem::path folder;
  std::vector<CloudPassSummary> passes;
};

/// Checks the options (ConfigError naming the option), the output folder, then loads every input
/// as profiles.load will (cloud_pass.hpp: every point, origin and time checked, the range window,
/// the span against the units), and only then writes the folder (writeDatasetWhole). Throws
/// InputError / ConfigError naming the file (and point) or the option; nothing is written then.
/// `progress` counts the inputs read ("clouds").
CloudImportSummary importCloud(const CloudImportRequest& request,
                               const ProgressCallback& progress = {});

}  // namespace cellmap::import
