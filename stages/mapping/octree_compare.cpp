#include "stages/mapping/octree_compare.hpp"

#include <cstring>
#include <sstream>

namespace cellmap {

namespace {
std::string describe(const octomap::OcTree::tree_iterator& it) {
  std::ostringstream s;
  const octomap::OcTreeKey k = it.getKey();
  s << "node (" << k[0] << ", " << k[1] << ", " << k[2] << ") at depth " << it.getDepth()
    << (it.isLeaf() ? ", a leaf" : ", inner") << ", log-odds " << it->getLogOdds();
  return s.str();
}

bool sameBits(float x, float y) { return std::memcmp(&x, &y, sizeof x) == 0; }
}  // namespace

std::string octreeDifference(const octomap::OcTree& a, const octomap::OcTree& b) {
  if (a.getResolution() != b.getResolution()) return "the resolutions differ";
  if (a.size() != b.size())
    return "the sizes differ: " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
           " nodes";
  auto ia = a.begin_tree(), ib = b.begin_tree();
  const auto ea = a.end_tree(), eb = b.end_tree();
  for (std::size_t n = 0; ia != ea && ib != eb; ++ia, ++ib, ++n) {
    if (ia.getKey() != ib.getKey() || ia.getDepth() != ib.getDepth() ||
        ia.isLeaf() != ib.isLeaf() || !sameBits(ia->getLogOdds(), ib->getLogOdds()))
      return "node " + std::to_string(n) + " differs: " + describe(ia) + " against " + describe(ib);
  }
  if ((ia == ea) != (ib == eb)) return "one tree has more nodes than the other";
  std::ostringstream bt_a, bt_b, ot_a, ot_b;
  a.writeBinaryConst(bt_a);
  b.writeBinaryConst(bt_b);
  if (bt_a.str() != bt_b.str()) return "the .bt bytes differ";
  a.write(ot_a);
  b.write(ot_b);
  if (ot_a.str() != ot_b.str()) return "the .ot bytes differ";
  return "";
}

}  // namespace cellmap
