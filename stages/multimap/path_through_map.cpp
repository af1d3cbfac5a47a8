#include "stages/multimap/path_through_map.hpp"

#include <limits>

namespace cellmap::multimap {

ProcessPath pathThroughOccupiedSpace(const octomap::OcTree& tree, std::size_t waypoints) {
  ProcessPath path;
  Eigen::AlignedBox3d box;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const auto c = it.getCoordinate();
    box.extend(Eigen::Vector3d(c.x(), c.y(), c.z()));
  }
  if (box.isEmpty() || waypoints == 0) return path;
  std::vector<Eigen::Vector3d> targets;
  for (std::size_t i = 0; i < waypoints; ++i) {
    const double f = waypoints == 1
                         ? 0.5
                         : 0.2 + 0.6 * static_cast<double>(i) / static_cast<double>(waypoints - 1);
    Eigen::Vector3d p = box.min() + f * (box.max() - box.min());
    p.z() = box.center().z();
    targets.push_back(p);
  }
  std::vector<Eigen::Vector3d> best(targets.size());
  std::vector<double> best_d2(targets.size(), std::numeric_limits<double>::infinity());
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const auto c = it.getCoordinate();
    const Eigen::Vector3d p(c.x(), c.y(), c.z());
    for (std::size_t i = 0; i < targets.size(); ++i) {
      const double d2 = (p - targets[i]).squaredNorm();
      if (d2 < best_d2[i]) {
        best_d2[i] = d2;
        best[i] = p;
      }
    }
  }
  for (const auto& p : best) {
    Waypoint w;
    w.position = p;
    path.waypoints.push_back(w);
  }
  return path;
}

}  // namespace cellmap::multimap
