#include "stages/multimap/multimap.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string_view>

#include "pipeline/core/error.hpp"
#include "pipeline/core/plausibility.hpp"
#include "stages/multimap/octree_node.hpp"
#include "stages/multimap/tree_access.hpp"

namespace cellmap::multimap {

namespace {

using octomap::OcTree;
using octomap::OcTreeNode;

bool boxesOverlap(const AlignedBox& a, const NodeBox& b) {
  return (a.min().array() <= b.max.array()).all() && (b.min.array() <= a.max().array()).all();
}

// What both builders share: the areas, their bounding boxes, and per depth the candidate areas of
// the node being visited (those asking for more depth whose box overlaps its cube; each depth has
// one reusable buffer: a child's is refilled for every sibling, its own children use the next).
class AreaDescent {
 protected:
  AreaDescent(const std::vector<Area>& areas, int d_out, AreaTest test)
      : areas_(areas), d_out_(d_out), test_(test) {
    for (const auto& a : areas) aabbs_.push_back(a.shape->aabb());
  }
  void rootCandidates(const NodeBox& box) {
    auto& cand = candidates_[0];
    cand.clear();
    for (std::size_t i = 0; i < areas_.size(); ++i) {
      if (areas_[i].depth > 0 && boxesOverlap(aabbs_[i], box)) cand.push_back(i);
    }
  }
  // Whether the node is kept with its children: above the outside depth, or an area accepts it.
  [[nodiscard]] bool expands(const NodeId& id, const NodeBox& box) const {
    const auto& cand = candidates_[static_cast<std::size_t>(id.depth)];
    bool expand = id.depth < d_out_;
    for (std::size_t k = 0; !expand && k < cand.size(); ++k) {
      expand = accepts(areas_[cand[k]], test_, box.min, box.max);
    }
    return expand;
  }
  // The child's candidates, from its parent's.
  void childCandidates(const NodeId& cid, const NodeBox& cbox) {
    const auto& cand = candidates_[static_cast<std::size_t>(cid.depth) - 1];
    auto& child_cand = candidates_[static_cast<std::size_t>(cid.depth)];
    child_cand.clear();
    for (const std::size_t a : cand) {
      if (areas_[a].depth > cid.depth && boxesOverlap(aabbs_[a], cbox)) child_cand.push_back(a);
    }
  }

  const std::vector<Area>& areas_;
  std::vector<AlignedBox> aabbs_;
  int d_out_;
  AreaTest test_;
  std::array<std::vector<std::size_t>, kTreeDepth + 1> candidates_;
};

// The recursive descent over kept nodes of a tree.
class Builder : AreaDescent {
 public:
  Builder(const OcTree& source, OcTree& out, const std::vector<Area>& areas, int d_out,
          AreaTest test, UnknownPolicy unknown, MultimapStats& stats,
          const ProgressCallback& progress, const TiledSource* tiles = nullptr)
      : AreaDescent(areas, d_out, test),
        tiles_(tiles),
        source_(source),
        out_(out),
        unknown_(unknown),
        res_(source.getResolution()),
        stats_(stats),
        ticker_(progress, 0, "Multimap nodes", 65536) {}

  void run(const OcTreeNode* src_root) {
    OcTreeNode* root = detail::RootAccess::createRoot(out_);
    NodeId id;
    const NodeBox box = nodeBox(id, res_);
    rootCandidates(box);
    visit(src_root, root, id, box);
  }

 private:
  void visit(const OcTreeNode* s, OcTreeNode* m, const NodeId& id, const NodeBox& box) {
    std::shared_ptr<const OcTreeNode> piece;  // a piece of a tiled source, held while visited
    if (tiles_ != nullptr && id.depth == tiles_->tile_depth && source_.nodeHasChildren(s)) {
      piece = tiles_->load(codeOf(id));
      s = piece.get();
    }
    auto& row = stats_.per_depth[static_cast<std::size_t>(id.depth)];
    ++row.multimap_nodes;
    ticker_.tick();
    if (!source_.nodeHasChildren(s)) {  // a source leaf stays as it is
      ++row.multimap_leaves;
      m->setLogOdds(s->getLogOdds());
      return;
    }
    if (!expands(id, box)) {
      ++row.multimap_leaves;
      m->setLogOdds(cutValue(s, id));
      return;
    }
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
      childCandidates(cid, cbox);
      visit(sc, mc, cid, cbox);
      max_child = std::max(max_child, mc->getLogOdds());
    }
    m->setLogOdds(max_child);
  }

  // The path of child indices from the root down to the node.
  static std::uint64_t codeOf(const NodeId& id) {
    std::uint64_t code = 0;
    for (int d = 0; d < id.depth; ++d) {
      const unsigned bit = static_cast<unsigned>(kTreeDepth - 1 - d);
      code = code << 3 | ((id.key[0] >> bit) & 1u) | ((id.key[1] >> bit) & 1u) << 1 |
             ((id.key[2] >> bit) & 1u) << 2;
    }
    return code;
  }

  // fullyKnown() of a node of the source, loading a tiled source's pieces below it (a tiled
  // source's upper nodes are finished from its pieces' roots: never stale).
  bool known(const OcTreeNode* s, int depth, std::uint64_t code) {
    if (tiles_ == nullptr || depth > tiles_->tile_depth) return fullyKnown(source_, s);
    if (depth == tiles_->tile_depth)
      return !source_.nodeHasChildren(s) || fullyKnown(source_, tiles_->load(code).get());
    if (!source_.nodeHasChildren(s)) return true;
    for (unsigned i = 0; i < 8; ++i)
      if (!source_.nodeChildExists(s, i)) return false;
    for (unsigned i = 0; i < 8; ++i)
      if (!known(source_.getNodeChild(s, i), depth + 1, code << 3 | i)) return false;
    return true;
  }

  float cutValue(const OcTreeNode* s, const NodeId& id) {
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
    if (unknown_ == UnknownPolicy::Occupied &&
        !(tiles_ == nullptr || id.depth >= tiles_->tile_depth ? fullyKnown(source_, s)
                                                              : known(s, id.depth, codeOf(id)))) {
      ++stats_.unknown_occupied_leaves;
      value = occupiedLogOdds(source_, value);
    }
    return value;
  }

  const TiledSource* tiles_;
  const OcTree& source_;
  OcTree& out_;
  UnknownPolicy unknown_;
  double res_;
  MultimapStats& stats_;
  ProgressTicker ticker_;  // the nodes visited (the kept inner nodes), their number unknown
};

void initStats(MultimapStats& stats, double resolution_m) {
  stats.resolution_m = resolution_m;
  stats.per_depth.resize(kTreeDepth + 1);
  for (int d = 0; d <= kTreeDepth; ++d) {
    stats.per_depth[static_cast<std::size_t>(d)].depth = d;
    stats.per_depth[static_cast<std::size_t>(d)].voxel_size_m = voxelSizeAtDepth(resolution_m, d);
  }
}

void sumStats(MultimapStats& stats) {
  for (const auto& row : stats.per_depth) {
    stats.multimap_nodes += row.multimap_nodes;
    stats.multimap_leaves += row.multimap_leaves;
  }
}

// The Builder's descent over a .bt file's node records instead of a tree: a record (2 bytes, 2
// bits per child: 0 none, 1 free leaf, 2 occupied leaf, 3 inner) is read where the Builder would
// open a node, and a cut node's records are skipped, keeping only what its value needs (any
// occupied leaf below, every child present). Leaves are the clamping thresholds, inner values the
// maximum below: what OctoMap's reader makes of the file. Also bounds the known space (every
// leaf's cube) for the path-outside check.
class StreamBuilder : AreaDescent {
 public:
  StreamBuilder(std::string_view data, OcTree& out, const std::vector<Area>& areas, int d_out,
                AreaTest test, UnknownPolicy unknown, MultimapStats& stats)
      : AreaDescent(areas, d_out, test),
        data_(data),
        out_(out),
        unknown_(unknown),
        res_(out.getResolution()),
        occupied_(out.getClampingThresMaxLog()),
        free_(out.getClampingThresMinLog()),
        stats_(stats) {}

  void run() {
    OcTreeNode* root = detail::RootAccess::createRoot(out_);
    NodeId id;
    const NodeBox box = nodeBox(id, res_);
    rootCandidates(box);
    // OctoMap's reader gives the root a record even without children; it is then a leaf at the
    // clamping maximum.
    if (peekEmpty()) {
      pos_ += 2;
      ++stats_.per_depth[0].multimap_nodes;
      ++stats_.per_depth[0].multimap_leaves;
      root->setLogOdds(occupied_);
      return;
    }
    visit(root, id, box);
  }

  /// The cubes of the file's leaves, bounded (empty when it has none).
  [[nodiscard]] AlignedBox known() const {
    if (!any_leaf_) return {};
    Eigen::Vector3d lo, hi;
    for (int j = 0; j < 3; ++j) {
      lo[j] = (static_cast<double>(key_lo_[j]) - 32768.0) * res_;
      hi[j] = (static_cast<double>(key_hi_[j]) - 32768.0) * res_;
    }
    return {lo, hi};
  }

 private:
  using Codes = std::array<unsigned, 8>;

  bool peekEmpty() const {
    return data_.size() - pos_ >= 2 && data_[pos_] == 0 && data_[pos_ + 1] == 0;
  }

  Codes record() {
    if (data_.size() - pos_ < 2) throw InputError("the .bt data ends inside a node record");
    const auto b0 = static_cast<unsigned char>(data_[pos_]);
    const auto b1 = static_cast<unsigned char>(data_[pos_ + 1]);
    pos_ += 2;
    Codes c;
    for (unsigned i = 0; i < 8; ++i) c[i] = ((i < 4 ? b0 : b1) >> (2 * (i % 4))) & 3u;
    return c;
  }

  void leafSeen(const NodeId& id) {
    const std::uint32_t size = 1u << (kTreeDepth - id.depth);
    for (int j = 0; j < 3; ++j) {
      key_lo_[j] = std::min<std::uint32_t>(key_lo_[j], id.key[j]);
      key_hi_[j] = std::max<std::uint32_t>(key_hi_[j], id.key[j] + size);
    }
    any_leaf_ = true;
  }

  // An inner node (code 3) whose record is next.
  void visit(OcTreeNode* m, const NodeId& id, const NodeBox& box) {
    auto& row = stats_.per_depth[static_cast<std::size_t>(id.depth)];
    ++row.multimap_nodes;
    if (!expands(id, box)) {
      ++row.multimap_leaves;
      ++stats_.cut_leaves;
      bool occupied = false, known = true;
      skip(id, occupied, known);
      float value = occupied ? occupied_ : free_;
      if (unknown_ == UnknownPolicy::Occupied && !known) {
        ++stats_.unknown_occupied_leaves;
        value = occupiedLogOdds(out_, value);
      }
      m->setLogOdds(value);
      return;
    }
    const Codes codes = record();
    auto& child_row = stats_.per_depth[static_cast<std::size_t>(id.depth) + 1];
    float max_child = -std::numeric_limits<float>::infinity();
    for (unsigned i = 0; i < 8; ++i) {
      if (codes[i] == 0) continue;
      OcTreeNode* mc = out_.createNodeChild(m, i);
      const NodeId cid = id.child(i);
      if (codes[i] != 3) {  // a leaf: no cube, no area test needed
        ++child_row.multimap_nodes;
        ++child_row.multimap_leaves;
        mc->setLogOdds(codes[i] == 2 ? occupied_ : free_);
        max_child = std::max(max_child, mc->getLogOdds());
        leafSeen(cid);
        continue;
      }
      const NodeBox cbox = nodeBox(cid, res_);
      childCandidates(cid, cbox);
      visit(mc, cid, cbox);
      max_child = std::max(max_child, mc->getLogOdds());
    }
    m->setLogOdds(max_child);
  }

  // Reads past an inner node's records: whether a leaf below is occupied, whether every child is
  // present all the way down.
  void skip(const NodeId& id, bool& occupied, bool& known) {
    const Codes codes = record();
    for (unsigned i = 0; i < 8; ++i) {
      if (codes[i] == 0) {
        known = false;
        continue;
      }
      const NodeId cid = id.child(i);
      if (codes[i] == 3) {
        skip(cid, occupied, known);
      } else {
        occupied = occupied || codes[i] == 2;
        leafSeen(cid);
      }
    }
  }

  std::string_view data_;
  std::size_t pos_ = 0;
  OcTree& out_;
  UnknownPolicy unknown_;
  double res_;
  float occupied_, free_;
  MultimapStats& stats_;
  std::array<std::uint32_t, 3> key_lo_{~0u, ~0u, ~0u}, key_hi_{0, 0, 0};
  bool any_leaf_ = false;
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

namespace {

// build(source, areas, ...) from the root `root` of a tree or of a tiled source's upper nodes.
Multimap buildFrom(const OcTree& source, const OcTreeNode* root, const TiledSource* tiles,
                   const std::vector<Area>& areas, int d_out, AreaTest test, UnknownPolicy unknown,
                   const ProgressCallback& progress) {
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
  initStats(stats, source.getResolution());
  result.tree = detail::emptyLike(source);
  if (root != nullptr)
    Builder(source, *result.tree, areas, d_out, test, unknown, stats, progress, tiles).run(root);
  sumStats(stats);
  stats.build_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace

Multimap build(const OcTree& source, const std::vector<Area>& areas, int d_out, AreaTest test,
               UnknownPolicy unknown, const ProgressCallback& progress) {
  return buildFrom(source, source.getRoot(), nullptr, areas, d_out, test, unknown, progress);
}

namespace {

// A request's plan and areas, after validating the config and the path (ConfigError naming
// "path"); warnings for voxel sizes finer than the map's resolution.
struct Request {
  DepthPlan plan;
  std::vector<Area> areas;
  std::vector<std::string> warnings;
};

[[noreturn]] void pathError(const std::string& message) {
  throw ConfigError(message, Location{{}, {}, "path"});
}

Request prepareRequest(double res, const ProcessPath& path, const MultimapConfig& config) {
  config.validate();
  if (path.waypoints.empty()) pathError("is empty: a Multimap needs at least one waypoint");
  for (std::size_t i = 0; i < path.waypoints.size(); ++i) {
    if (!path.waypoints[i].position.allFinite())
      pathError("waypoint " + std::to_string(i) + " has a non-finite coordinate " +
                str(path.waypoints[i].position));
  }
  Request r;
  if (config.min_voxel_m < res) {
    std::ostringstream s;
    s << "min_voxel " << config.min_voxel_m << " m is finer than the map's resolution " << res
      << " m; clamped to " << res << " m";
    r.warnings.push_back(s.str());
  }
  if (config.max_voxel_m < res) {
    std::ostringstream s;
    s << "max_voxel " << config.max_voxel_m << " m is finer than the map's resolution " << res
      << " m; clamped to " << res << " m";
    r.warnings.push_back(s.str());
  }
  // A path in m labelled mm (or the reverse) is 1000x too small: it shrinks into one voxel.
  double length = 0.0;
  for (std::size_t i = 1; i < path.waypoints.size(); ++i)
    length += (path.waypoints[i].position - path.waypoints[i - 1].position).norm();
  if (length > 0.0 && length < res)
    r.warnings.push_back("the path is " + lengthText(length) + " long, shorter than one voxel (" +
                         lengthText(res) + "): are its coordinates in the unit its file says?");
  r.plan = planDepths(res, config.min_voxel_m, config.max_voxel_m, config.radii_m.size(),
                      config.voxel_m);
  r.areas = pathAreas(path, config.radii_m, r.plan);
  return r;
}

// Whether the path's capsules of `radius` reach the box (some segment within radius of it).
bool pathReaches(const ProcessPath& path, const AlignedBox& box, double radius) {
  if (box.isEmpty()) return false;
  const auto& w = path.waypoints;
  for (std::size_t s = 0; s < w.size(); ++s) {
    const Eigen::Vector3d& a = w[s == 0 ? 0 : s - 1].position;
    if (segmentBoxDistanceSquared(a, w[s].position, box.min(), box.max()) <= radius * radius)
      return true;
  }
  return false;
}

// The radius of the path's outermost area: a path counts as inside the map when that reaches it.
double outermostRadius(const MultimapConfig& config) {
  return config.radii_m.empty() ? 0.0 : config.radii_m.back();
}

// A path outside the map's known space: an error, or (allow_path_outside_map) a warning and no
// areas.
void pathOutside(Request& r, const AlignedBox& known, const MultimapConfig& config) {
  const std::string where = known.isEmpty() ? std::string("the map is empty")
                                            : "the map's known space spans " + str(known.min()) +
                                                  " to " + str(known.max()) + " m";
  char radius[64];
  std::snprintf(radius, sizeof radius, "%.6g m", outermostRadius(config));
  const std::string& name = config.allow_path_outside_map_name;
  if (!config.allow_path_outside_map)
    pathError("lies entirely outside the map: no point of it comes within its outermost radius (" +
              std::string(radius) + ") of the map's known space (" + where + "); " +
              (name.rfind("--", 0) == 0 ? "give " : "set ") + name +
              " to build the map at the outside depth");
  r.warnings.push_back("the path lies entirely outside the map: no point of it comes within " +
                       std::string(radius) + " of the map's known space (" + where +
                       "); the Multimap is the map at depth " + std::to_string(r.plan.d_out));
  r.areas.clear();
}

// A path whose areas hold no occupied voxel is most likely in the wrong place: the wrong unit,
// the wrong frame, a part localized elsewhere. The Multimap keeps every occupied voxel, so its
// own leaves near the path tell.
void warnIfNothingNear(const OcTree& tree, const ProcessPath& path, double radius,
                       std::vector<std::string>& warnings) {
  if (!(radius > 0.0) || path.waypoints.empty()) return;
  Eigen::Vector3d lo = path.waypoints.front().position, hi = lo;
  for (const auto& w : path.waypoints) {
    lo = lo.cwiseMin(w.position);
    hi = hi.cwiseMax(w.position);
  }
  lo -= Eigen::Vector3d::Constant(radius);
  hi += Eigen::Vector3d::Constant(radius);
  const double big = 0.4999 * voxelSizeAtDepth(tree.getResolution(), 0);
  lo = lo.cwiseMax(Eigen::Vector3d::Constant(-big));
  hi = hi.cwiseMin(Eigen::Vector3d::Constant(big));
  if ((lo.array() > hi.array()).any()) return;
  const octomap::point3d a(static_cast<float>(lo.x()), static_cast<float>(lo.y()),
                           static_cast<float>(lo.z()));
  const octomap::point3d b(static_cast<float>(hi.x()), static_cast<float>(hi.y()),
                           static_cast<float>(hi.z()));
  const auto& w = path.waypoints;
  for (auto it = tree.begin_leafs_bbx(a, b), end = tree.end_leafs_bbx(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * it.getSize());
    for (std::size_t s = 0; s < w.size(); ++s)
      if (segmentBoxDistanceSquared(w[s == 0 ? 0 : s - 1].position, w[s].position, c - half,
                                    c + half) <= radius * radius)
        return;
  }
  warnings.push_back("no occupied voxel lies within " + lengthText(radius) +
                     " (the outermost radius) of the path: its areas hold nothing to collide "
                     "with; check the path's units and frame and where the part was localized");
}

// The end of every request: its plan, its warnings (one more if nothing occupied is near the
// path), its time since t0.
void finishRequest(Multimap& result, Request& request, const ProcessPath& path,
                   const MultimapConfig& config, std::chrono::steady_clock::time_point t0) {
  result.plan = request.plan;
  if (!request.areas.empty())
    warnIfNothingNear(*result.tree, path, outermostRadius(config), request.warnings);
  result.warnings = std::move(request.warnings);
  result.stats.build_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Multimap build(const OcTree& source, const ProcessPath& path, const MultimapConfig& config,
               const ProgressCallback& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const double res = source.getResolution();
  Request request = prepareRequest(res, path, config);

  // A path is outside the map when its outermost areas nowhere reach the known bounding box.
  // The exact box can cost a descent over a whole face of the tree; a box known to a tolerance
  // decides unless the areas end within the tolerance outside the map.
  const double tolerance = voxelSizeAtDepth(res, kTreeDepth - 4);
  const double radius = outermostRadius(config);
  AlignedBox known = knownBoundingBox(source, tolerance);
  bool inside = pathReaches(path, known, radius);
  if (!inside && !known.isEmpty()) {
    const Eigen::Vector3d grow = Eigen::Vector3d::Constant(tolerance);
    if (pathReaches(path, AlignedBox(known.min() - grow, known.max() + grow), radius)) {
      known = knownBoundingBox(source);
      inside = pathReaches(path, known, radius);
    }
  }
  if (!inside) pathOutside(request, known, config);

  Multimap result =
      build(source, request.areas, request.plan.d_out, config.area_test, config.unknown, progress);
  finishRequest(result, request, path, config, t0);
  return result;
}

Multimap build(const TiledSource& source, const ProcessPath& path, const MultimapConfig& config,
               const ProgressCallback& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  Request request = prepareRequest(source.model->getResolution(), path, config);
  // The source's box is exact: no descent to bound it.
  if (!pathReaches(path, source.known, outermostRadius(config)))
    pathOutside(request, source.known, config);
  Multimap result = buildFrom(*source.model, source.upper, &source, request.areas,
                              request.plan.d_out, config.area_test, config.unknown, progress);
  finishRequest(result, request, path, config, t0);
  return result;
}

Multimap buildFromBinary(std::string_view data, double resolution_m, const ProcessPath& path,
                         const MultimapConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  Request request = prepareRequest(resolution_m, path, config);
  const auto pass = [&](const std::vector<Area>& areas, AlignedBox& known) {
    Multimap result;
    result.areas = areas;
    result.plan = request.plan;
    initStats(result.stats, resolution_m);
    result.tree = std::make_unique<OcTree>(resolution_m);
    if (!data.empty()) {
      StreamBuilder builder(data, *result.tree, areas, request.plan.d_out, config.area_test,
                            config.unknown, result.stats);
      builder.run();
      known = builder.known();
    }
    sumStats(result.stats);
    return result;
  };
  AlignedBox known;
  Multimap result = pass(request.areas, known);
  if (!pathReaches(path, known, outermostRadius(config))) {  // the exact box: no second look
    pathOutside(request, known, config);
    result = pass(request.areas, known);
  }
  finishRequest(result, request, path, config, t0);
  return result;
}

}  // namespace cellmap::multimap
