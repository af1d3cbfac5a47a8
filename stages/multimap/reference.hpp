#pragma once
/// THE TEST ORACLE, not for production: the Multimap built plainly from its definition, the
/// paper's Algorithm 1 (visit every node of the source, mark the kept ones) then Algorithm 2
/// (build the tree from the marks), with every area tested at every kept node and every cut
/// leaf's value and coverage computed by scanning its whole subtree. Same result as build() node
/// for node (keys, depths, log-odds); used by the property test and as the benchmark's baseline.
#include <octomap/OcTree.h>

#include <memory>
#include <vector>

#include "stages/multimap/area.hpp"
#include "stages/multimap/multimap_config.hpp"

namespace cellmap::multimap {

[[nodiscard]] std::unique_ptr<octomap::OcTree> buildReference(const octomap::OcTree& source,
                                                              const std::vector<Area>& areas,
                                                              int d_out, AreaTest test,
                                                              UnknownPolicy unknown);

}  // namespace cellmap::multimap
