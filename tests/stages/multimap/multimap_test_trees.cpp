#include "tests/stages/multimap/multimap_test_trees.hpp"

#include <sstream>

#include "stages/multimap/octree_node.hpp"

namespace cellmap::multimap::test {

std::unique_ptr<octomap::OcTree> randomTree(std::mt19937& rng, bool dense) {
  const double resolutions[] = {0.01, 0.05, 0.1, 0.25};
  const double res = resolutions[std::uniform_int_distribution<int>(0, 3)(rng)];
  auto tree = std::make_unique<octomap::OcTree>(res);
  const int n = std::uniform_int_distribution<int>(8, 40)(rng);  // region edge in voxels
  const int ox = std::uniform_int_distribution<int>(-60, 40)(rng);
  const int oy = std::uniform_int_distribution<int>(-60, 40)(rng);
  const int oz = std::uniform_int_distribution<int>(-30, 20)(rng);
  std::uniform_int_distribution<int> cell(0, n - 1);
  std::bernoulli_distribution occupied(0.35);
  auto point = [&](int x, int y, int z) {
    return octomap::point3d(static_cast<float>((ox + x + 0.5) * res),
                            static_cast<float>((oy + y + 0.5) * res),
                            static_cast<float>((oz + z + 0.5) * res));
  };
  if (dense) {
    for (int x = 0; x < n; ++x)
      for (int y = 0; y < n; ++y)
        for (int z = 0; z < n; ++z) tree->updateNode(point(x, y, z), false);
  }
  const int scattered = n * n * std::uniform_int_distribution<int>(1, 4)(rng);
  for (int i = 0; i < scattered; ++i) {
    tree->updateNode(point(cell(rng), cell(rng), cell(rng)), occupied(rng));
  }
  // Fully filled aligned blocks: OctoMap prunes them into leaves above depth 16.
  const int blocks = std::uniform_int_distribution<int>(0, 4)(rng);
  for (int b = 0; b < blocks; ++b) {
    const int edge = 1 << std::uniform_int_distribution<int>(1, 3)(rng);
    const int bx = (ox + cell(rng)) & ~(edge - 1), by = (oy + cell(rng)) & ~(edge - 1),
              bz = (oz + cell(rng)) & ~(edge - 1);
    const bool occ = occupied(rng);
    for (int x = 0; x < edge; ++x)
      for (int y = 0; y < edge; ++y)
        for (int z = 0; z < edge; ++z)
          tree->updateNode(point(bx - ox + x, by - oy + y, bz - oz + z), occ);
  }
  return tree;
}

ProcessPath randomPath(std::mt19937& rng, const octomap::OcTree& tree) {
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  const double margin = 0.2 * std::max({x1 - x0, y1 - y0, z1 - z0});
  std::uniform_real_distribution<double> ux(x0 - margin, x1 + margin), uy(y0 - margin, y1 + margin),
      uz(z0 - margin, z1 + margin);
  ProcessPath path;
  const int waypoints = std::uniform_int_distribution<int>(1, 4)(rng);
  for (int i = 0; i < waypoints; ++i) {
    Waypoint w;
    w.position = Eigen::Vector3d(ux(rng), uy(rng), uz(rng));
    path.waypoints.push_back(w);
  }
  return path;
}

std::vector<NodeRecord> nodesOf(const octomap::OcTree& tree) {
  std::vector<NodeRecord> nodes;
  for (auto it = tree.begin_tree(), end = tree.end_tree(); it != end; ++it) {
    const NodeId id = nodeIdFromCenterKey(it.getKey(), static_cast<int>(it.getDepth()));
    nodes.push_back({id.code(), it->getLogOdds()});
  }
  return nodes;
}

std::string firstDifference(const octomap::OcTree& a, const octomap::OcTree& b) {
  const auto na = nodesOf(a), nb = nodesOf(b);
  std::ostringstream s;
  if (a.size() != na.size() || b.size() != nb.size())
    s << "size() disagrees with the nodes: " << a.size() << " vs " << na.size() << ", " << b.size()
      << " vs " << nb.size() << "; ";
  for (std::size_t i = 0; i < std::min(na.size(), nb.size()); ++i) {
    if (!(na[i] == nb[i])) {
      s << "node " << i << ": depth " << (na[i].code >> 48) << " code " << na[i].code
        << " log-odds " << na[i].log_odds << " vs depth " << (nb[i].code >> 48) << " code "
        << nb[i].code << " log-odds " << nb[i].log_odds;
      return s.str();
    }
  }
  if (na.size() != nb.size()) s << "node counts " << na.size() << " vs " << nb.size();
  return s.str();
}

}  // namespace cellmap::multimap::test
