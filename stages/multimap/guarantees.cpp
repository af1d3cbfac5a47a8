#include "stages/multimap/guarantees.hpp"

#include <algorithm>
#include <sstream>

#include "stages/multimap/octree_node.hpp"

namespace cellmap::multimap {

namespace {

using octomap::OcTree;
using octomap::OcTreeNode;

constexpr std::size_t kMaxExamples = 5;

class Checker {
 public:
  Checker(const OcTree& source, const OcTree& multimap, const std::vector<Area>& areas, int d_out,
          GuaranteeReport& report)
      : src_(source),
        mm_(multimap),
        areas_(areas),
        d_out_(d_out),
        report_(report),
        res_(source.getResolution()) {
    inner_depth_ = 0;
    for (const auto& a : areas) inner_depth_ = std::max(inner_depth_, a.depth);
  }

  void run() {
    const OcTreeNode* s = src_.getRoot();
    const OcTreeNode* m = mm_.getRoot();
    if (!m) {
      if (s) lost(s, NodeId{}, "the Multimap is empty");
      return;
    }
    if (!s) {
      ++report_.invented_nodes;
      example("the source is empty but the Multimap is not");
      return;
    }
    walk(s, m, NodeId{});
  }

 private:
  void walk(const OcTreeNode* s, const OcTreeNode* m, const NodeId& id) {
    const NodeBox box = nodeBox(id, res_);
    if (!mm_.nodeHasChildren(m)) {
      checkTube(s, id, box);
      if (!mm_.isNodeOccupied(m)) {
        const std::size_t n = occupiedLeaves(s);
        if (n > 0) lost(s, id, "under a free Multimap leaf");
      }
      return;
    }
    for (unsigned i = 0; i < 8; ++i) {
      const bool in_src = src_.nodeChildExists(s, i);
      const bool in_mm = mm_.nodeChildExists(m, i);
      const NodeId cid = id.child(i);
      if (in_mm && !in_src) {
        ++report_.invented_nodes;
        example("invented node " + describe(cid));
        continue;
      }
      if (in_src && !in_mm) {
        if (occupiedLeaves(src_.getNodeChild(s, i)) > 0)
          lost(src_.getNodeChild(s, i), cid, "dropped from the Multimap");
        continue;
      }
      if (!in_mm) continue;
      if (cid.depth > d_out_ && !justified(id, box)) {
        ++report_.unjustified_nodes;
        example("node " + describe(cid) + " deeper than d_out " + std::to_string(d_out_) +
                " without an area asking for it");
      }
      walk(src_.getNodeChild(s, i), mm_.getNodeChild(m, i), cid);
    }
  }

  // Whether an area asking for more depth than the parent's touches the parent's cube.
  bool justified(const NodeId& parent, const NodeBox& box) const {
    return std::any_of(areas_.begin(), areas_.end(), [&](const Area& a) {
      return a.depth > parent.depth && a.shape->intersectsBox(box.min, box.max);
    });
  }

  void checkTube(const OcTreeNode* s, const NodeId& id, const NodeBox& box) {
    if (areas_.empty()) return;
    const bool touches = std::any_of(areas_.begin(), areas_.end(), [&](const Area& a) {
      return a.depth == inner_depth_ && a.shape->intersectsBox(box.min, box.max);
    });
    if (!touches) return;
    ++report_.tube_leaves;
    if (id.depth < inner_depth_ && src_.nodeHasChildren(s)) {
      ++report_.tube_coarser;
      example("tube leaf " + describe(id) + " coarser than depth " + std::to_string(inner_depth_));
    }
  }

  std::size_t occupiedLeaves(const OcTreeNode* s) const {
    if (!src_.nodeHasChildren(s)) return src_.isNodeOccupied(s) ? 1 : 0;
    std::size_t n = 0;
    for (unsigned i = 0; i < 8; ++i) {
      if (src_.nodeChildExists(s, i)) n += occupiedLeaves(src_.getNodeChild(s, i));
    }
    return n;
  }

  void lost(const OcTreeNode* s, const NodeId& id, const std::string& why) {
    report_.lost_occupied += occupiedLeaves(s);
    example("occupied source leaves in " + describe(id) + " " + why);
  }

  std::string describe(const NodeId& id) const {
    const NodeBox b = nodeBox(id, res_);
    std::ostringstream s;
    s << "depth " << id.depth << " [" << b.min.x() << ", " << b.min.y() << ", " << b.min.z() << "]+"
      << (b.max.x() - b.min.x()) << " m";
    return s.str();
  }

  void example(const std::string& text) {
    if (report_.examples.size() < kMaxExamples) report_.examples.push_back(text);
  }

  const OcTree& src_;
  const OcTree& mm_;
  const std::vector<Area>& areas_;
  int d_out_;
  GuaranteeReport& report_;
  double res_;
  int inner_depth_ = 0;
};

}  // namespace

std::string GuaranteeReport::summary() const {
  std::ostringstream s;
  s << "lost occupied " << lost_occupied << ", tube leaves " << tube_leaves << " (coarser "
    << tube_coarser << "), invented nodes " << invented_nodes << ", unjustified nodes "
    << unjustified_nodes;
  for (const auto& e : examples) s << "\n  " << e;
  return s.str();
}

GuaranteeReport checkGuarantees(const OcTree& source, const OcTree& multimap,
                                const std::vector<Area>& areas, int d_out, AreaTest /*test*/) {
  GuaranteeReport report;
  Checker(source, multimap, areas, d_out, report).run();
  return report;
}

}  // namespace cellmap::multimap
