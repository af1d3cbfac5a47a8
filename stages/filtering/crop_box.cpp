#include "stages/filtering/crop_box.hpp"

#include <sstream>

#include "pipeline/core/error.hpp"

namespace cellmap {

void CropBoxOptions::validate() const {
  if (!min.allFinite()) throw ConfigError("must be finite", Location{{}, {}, "min"});
  if (!max.allFinite()) throw ConfigError("must be finite", Location{{}, {}, "max"});
  for (int a = 0; a < 3; ++a) {
    if (min[a] > max[a]) {
      std::ostringstream msg;
      msg << "must not exceed max on axis "
          << "xyz"[a] << ": " << min[a] << " > " << max[a];
      throw ConfigError(msg.str(), Location{{}, {}, "min"});
    }
  }
}

CropBoxResult cropBox(const SensorCloud& cloud, const CropBoxOptions& options) {
  options.validate();
  checkConsistent(cloud);
  const Eigen::Vector3d& lo = options.min;
  const Eigen::Vector3d& hi = options.max;
  std::vector<bool> keep(cloud.size());
  std::size_t kept = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    const bool inside = (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    keep[i] = inside != options.negative;
    kept += keep[i] ? 1 : 0;
  }
  CropBoxResult result;
  result.points_in = cloud.size();
  result.points_kept = kept;
  result.points_removed = cloud.size() - kept;
  result.cloud = selectPoints(cloud, keep);
  return result;
}

}  // namespace cellmap
