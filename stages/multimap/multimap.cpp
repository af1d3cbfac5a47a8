#include "stages/multimap/multimap.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/multimap/octree_node.hpp"
#include "stages/multimap/tree_access.hpp"

namespace cellmap::multimap {

namespace {

using octomap::OcTree;
using octomap::OcTreeNode;

bool boxesOverlap(const AlignedBox& a, const NodeBox& b) {
  return (a.min().array() <= b.max.array()).all() && (b.min.array() <= a.max().array()).all();
}

// The recursive descent over kept nodes. Candidates of a node: the areas that ask for more depth
// than the node's and whose bounding box overlaps the node's cube; each depth has one reusable
// buffer (a child's buffer is refilled for every sibling, its own children use the next depth).
class Builder {
 public:
  Builder(const OcTree& source, OcTree& out, const std::vector<Area>& areas, int d_out,
          AreaTest test, UnknownPolicy unknown, MultimapStats& stats)
      : source_(source),
        out_(out),
        areas_(areas),
        d_out_(d_out),
        test_(test),
        unknown_(unknown),
        res_(source.getResolution()),
        stats_(stats) {
    for (const auto& a : areas) aabbs_.push_back(a.shape->aabb());
  }

  void run(const OcTreeNode* src_root) {
    OcTreeNode* root = detail::RootAccess::createRoot(out_);
    NodeId id;
    const NodeBox box = nodeBox(id, res_);
    auto& cand = candidates_[0];
    cand.clear();
    for (std::size_t i = 0; i < areas_.size(); ++i) {
      if (areas_[i].depth > 0 && boxesOverlap(aabbs_[i], box)) cand.push_back(i);
    }
    visit(src_root, root, id, box);
  }

 private:
  void visit(const OcTreeNode* s, OcTreeNode* m, const NodeId& id, const NodeBox& box) {
    auto& row = stats_.per_depth[static_cast<std::size_t>(id.depth)];
    ++row.multimap_nodes;
    if (!source_.nodeHasChildren(s)) {  // a source leaf stays as it is
      ++row.multimap_leaves;
      m->setLogOdds(s->getLogOdds());
      return;
    }
    const auto& cand = candidates_[static_cast<std::size_t>(id.depth)];
    bool expand = id.depth < d_out_;
    for (std::size_t k = 0; !expand && k < cand.size(); ++k) {
      expand = accepts(areas_[cand[k]], test_, box.min, box.max);
    }
    if (!expand) {
      ++row.multimap_leaves;
      m->setLogOdds(cutValue(s));
      return;
    }
    auto& child_cand = candidates_[static_cast<std::size_t>(id.depth) + 1];
    auto& child_row = stats_.per_depth[static_cast<std::size_t>(id.depth) + 1];
    float max_child = -std::numeric_limits<float>::infinity();
    for (unsigned i = 0; i < 8; ++i) {
      if (!source_.nodeChildExists(s, i)) continue;
      const OcTreeNode* sc = source_.getNodeChild(s, i);
      OcTreeNode* mc = out_.createNodeChild(m, i);
      if (!source_.nodeHasChildren(sc)) {  // a source leaf: no cube, no area test needed
        ++child_row.multimap_nodes;
        ++child_row.multimap_leaves;
        mc->setLogOdds(sc->getLogOdds());
        max_child = std::max(max_child, sc->getLogOdds());
        continue;
      }
      const NodeId cid = id.child(i);
      const NodeBox cbox = nodeBox(cid, res_);
      child_cand.clear();
      for (const std::size_t a : cand) {
        if (areas_[a].depth > cid.depth && boxesOverlap(aabbs_[a], cbox)) child_cand.push_back(a);
      }
      visit(sc, mc, cid, cbox);
      max_child = std::max(max_child, mc->getLogOdds());
    }
    m->setLogOdds(max_child);
  }

  float cutValue(const OcTreeNode* s) {
    ++stats_.cut_leaves;
    float value = s->getLogOdds();
    float max_child = -std::numeric_limits<float>::infinity();
    for (unsigned i = 0; i < 8; ++i) {
      if (source_.nodeChildExists(s, i))
        max_child = std::max(max_child, source_.getNodeChild(s, i)->getLogOdds());
    }
    if (max_child != value) {  // stale inner node: the definition is the subtree's maximum
      ++stats_.stale_subtrees;
      value = subtreeMaxLogOdds(source_, s);
    }
    if (unknown_ == UnknownPolicy::Occupied && !fullyKnown(source_, s)) {
      ++stats_.unknown_occupied_leaves;
      value = occupiedLogOdds(source_, value);
    }
    return value;
  }

  const OcTree& source_;
  OcTree& out_;
  const std::vector<Area>& areas_;
  std::vector<AlignedBox> aabbs_;
  int d_out_;
  AreaTest test_;
  UnknownPolicy unknown_;
  double res_;
  MultimapStats& stats_;
  std::array<std::vector<std::size_t>, kTreeDepth + 1> candidates_;
};

std::string str(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

// Extreme coordinate of known space along one axis: branch and bound over the tree, nearest
// children first, skipping subtrees that cannot beat the best leaf found so far.
void extreme(const OcTree& tree, const OcTreeNode* node, const NodeId& id, int axis, bool low,
             double tolerance, double& best) {
  const NodeBox box = nodeBox(id, tree.getResolution());
  const double bound = low ? box.min[axis] : box.max[axis];
  if (low ? bound >= best - tolerance : bound <= best + tolerance) return;
  if (!tree.nodeHasChildren(node)) {
    best = bound;
    return;
  }
  const unsigned bit = 1u << axis;
  for (const unsigned side : {low ? 0u : bit, low ? bit : 0u}) {
    for (unsigned i = 0; i < 8; ++i) {
      if ((i & bit) != side || !tree.nodeChildExists(node, i)) continue;
      extreme(tree, tree.getNodeChild(node, i), id.child(i), axis, low, tolerance, best);
    }
  }
}

}  // namespace

float occupiedLogOdds(const OcTree& tree, float value) {
  float v = std::max(value, tree.getClampingThresMaxLog());
  if (v < tree.getOccupancyThresLog()) v = tree.getOccupancyThresLog();
  return v;
}

bool fullyKnown(const OcTree& tree, const OcTreeNode* node) {
  if (!tree.nodeHasChildren(node)) return true;
  for (unsigned i = 0; i < 8; ++i) {  // all eight children first: most holes show up here
    if (!tree.nodeChildExists(node, i)) return false;
  }
  for (unsigned i = 0; i < 8; ++i) {
    if (!fullyKnown(tree, tree.getNodeChild(node, i))) return false;
  }
  return true;
}

float subtreeMaxLogOdds(const OcTree& tree, const OcTreeNode* node) {
  if (!tree.nodeHasChildren(node)) return node->getLogOdds();
  float m = -std::numeric_limits<float>::infinity();
  for (unsigned i = 0; i < 8; ++i) {
    if (tree.nodeChildExists(node, i))
      m = std::max(m, subtreeMaxLogOdds(tree, tree.getNodeChild(node, i)));
  }
  return m;
}

AlignedBox knownBoundingBox(const OcTree& tree, double tolerance_m) {
  AlignedBox box;  // empty
  const OcTreeNode* root = tree.getRoot();
  if (!root) return box;
  Eigen::Vector3d lo, hi;
  for (int axis = 0; axis < 3; ++axis) {
    lo[axis] = std::numeric_limits<double>::infinity();
    hi[axis] = -std::numeric_limits<double>::infinity();
    extreme(tree, root, NodeId{}, axis, true, tolerance_m, lo[axis]);
    extreme(tree, root, NodeId{}, axis, false, tolerance_m, hi[axis]);
  }
  return {lo, hi};
}

std::vector<Area> pathAreas(const ProcessPath& path, const std::vector<double>& radii_m,
                            const DepthPlan& plan) {
  std::vector<Area> areas;
  const auto& w = path.waypoints;
  for (std::size_t i = 0; i < radii_m.size(); ++i) {
    const int depth = plan.area_depths.at(i);
    if (w.size() == 1) {
      areas.push_back({std::make_shared<Sphere>(w[0].position, radii_m[i]), depth});
    }
    for (std::size_t s = 1; s < w.size(); ++s) {
      areas.push_back(
          {std::make_shared<Capsule>(w[s - 1].position, w[s].position, radii_m[i]), depth});
    }
  }
  return areas;
}

Multimap build(const OcTree& source, const std::vector<Area>& areas, int d_out, AreaTest test,
               UnknownPolicy unknown) {
  const auto t0 = std::chrono::steady_clock::now();
  Multimap result;
  result.areas = areas;
  result.plan.resolution_m = source.getResolution();
  result.plan.d_out = d_out;
  result.plan.d_min = d_out;
  for (const auto& a : areas) {
    result.plan.area_depths.push_back(a.depth);
    result.plan.d_min = std::max(result.plan.d_min, a.depth);
  }
  auto& stats = result.stats;
  stats.resolution_m = source.getResolution();
  stats.per_depth.resize(kTreeDepth + 1);
  for (int d = 0; d <= kTreeDepth; ++d) {
    stats.per_depth[static_cast<std::size_t>(d)].depth = d;
    stats.per_depth[static_cast<std::size_t>(d)].voxel_size_m =
        voxelSizeAtDepth(source.getResolution(), d);
  }
  result.tree = detail::emptyLike(source);
  if (source.getRoot()) {
    Builder(source, *result.tree, areas, d_out, test, unknown, stats).run(source.getRoot());
  }
  for (const auto& row : stats.per_depth) {
    stats.multimap_nodes += row.multimap_nodes;
    stats.multimap_leaves += row.multimap_leaves;
  }
  stats.build_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

Multimap build(const OcTree& source, const ProcessPath& path, const MultimapConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  config.validate();
  auto path_error = [](const std::string& message) {
    throw ConfigError(message, Location{{}, {}, "path"});
  };
  if (path.waypoints.empty()) path_error("is empty: a Multimap needs at least one waypoint");
  for (std::size_t i = 0; i < path.waypoints.size(); ++i) {
    if (!path.waypoints[i].position.allFinite())
      path_error("waypoint " + std::to_string(i) + " has a non-finite coordinate " +
                 str(path.waypoints[i].position));
  }

  std::vector<std::string> warnings;
  const double res = source.getResolution();
  if (config.min_voxel_m < res) {
    std::ostringstream s;
    s << "min_voxel " << config.min_voxel_m << " m is finer than the map's resolution " << res
      << " m; clamped to " << res << " m";
    warnings.push_back(s.str());
  }
  if (config.max_voxel_m < res) {
    std::ostringstream s;
    s << "max_voxel " << config.max_voxel_m << " m is finer than the map's resolution " << res
      << " m; clamped to " << res << " m";
    warnings.push_back(s.str());
  }
  const DepthPlan plan = planDepths(res, config.min_voxel_m, config.max_voxel_m,
                                    config.radii_m.size(), config.voxel_m);
  std::vector<Area> areas = pathAreas(path, config.radii_m, plan);

  // A path is outside the map when none of it (radius 0) touches the known bounding box. The
  // exact box can cost a descent over a whole face of the tree; a box known to a tolerance decides
  // unless the path passes within the tolerance outside the map.
  auto touches = [&](const AlignedBox& box) {
    if (box.isEmpty()) return false;
    const auto& w = path.waypoints;
    for (std::size_t s = 0; s < w.size(); ++s) {
      const Eigen::Vector3d& a = w[s == 0 ? 0 : s - 1].position;
      if (segmentBoxDistanceSquared(a, w[s].position, box.min(), box.max()) == 0.0) return true;
    }
    return false;
  };
  const double tolerance = voxelSizeAtDepth(res, kTreeDepth - 4);
  AlignedBox known = knownBoundingBox(source, tolerance);
  bool inside = touches(known);
  if (!inside && !known.isEmpty()) {
    const Eigen::Vector3d grow = Eigen::Vector3d::Constant(tolerance);
    if (touches(AlignedBox(known.min() - grow, known.max() + grow))) {
      known = knownBoundingBox(source);
      inside = touches(known);
    }
  }
  if (!inside) {
    const std::string where = known.isEmpty() ? std::string("the map is empty")
                                              : "the map's known space spans " + str(known.min()) +
                                                    " to " + str(known.max()) + " m";
    if (!config.allow_path_outside_map)
      path_error("lies entirely outside the map (" + where +
                 "); set allow_path_outside_map to build the map at the outside depth");
    warnings.push_back("the path lies entirely outside the map (" + where +
                       "); the Multimap is the map at depth " + std::to_string(plan.d_out));
    areas.clear();
  }

  Multimap result = build(source, areas, plan.d_out, config.area_test, config.unknown);
  result.plan = plan;
  result.warnings = std::move(warnings);
  result.stats.build_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace cellmap::multimap
