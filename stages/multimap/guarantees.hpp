#pragma once
/// The Multimap's guarantees as checks (DESIGN.md, "Guarantees"), one simultaneous walk over a
/// source and its Multimap; shared by the tests and the benchmark. O(source nodes).
#include <octomap/OcTree.h>

#include <cstddef>
#include <string>
#include <vector>

#include "stages/multimap/area.hpp"

namespace cellmap::multimap {

struct GuaranteeReport {
  /// (a) occupied source leaves not covered by an occupied Multimap node.
  std::size_t lost_occupied = 0;
  /// (b) Multimap leaves touching an innermost area (depth = the maximum area depth) that are
  /// coarser than that depth although the source has children there. A violation with
  /// `intersects`; with `center` the count of tube leaves the point test leaves coarser than asked.
  std::size_t tube_coarser = 0;
  /// (c) Multimap nodes absent from the source.
  std::size_t invented_nodes = 0;
  /// (c) nodes deeper than d_out whose parent's cube touches no area asking for more depth than
  /// the parent's.
  std::size_t unjustified_nodes = 0;
  std::size_t tube_leaves = 0;  ///< Multimap leaves touching an innermost area (context for (b))
  std::vector<std::string> examples;  ///< the first few violations, readable

  /// Whether everything holds; the tube counts only under `intersects`.
  [[nodiscard]] bool ok(AreaTest test) const {
    return lost_occupied == 0 && invented_nodes == 0 && unjustified_nodes == 0 &&
           (test == AreaTest::Center || tube_coarser == 0);
  }
  [[nodiscard]] std::string summary() const;
};

/// `test` is the area test the Multimap was built with; the counts do not depend on it (the tube
/// is always measured with closed cubes), GuaranteeReport::ok(test) does.
[[nodiscard]] GuaranteeReport checkGuarantees(const octomap::OcTree& source,
                                              const octomap::OcTree& multimap,
                                              const std::vector<Area>& areas, int d_out,
                                              AreaTest test);

}  // namespace cellmap::multimap
