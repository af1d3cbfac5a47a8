// OctoMap files (.bt, .ot) as every command that reads a map reads them: stats, multimap,
// render and check all go through the one reader (stages/mapping/octree_io.hpp).
#include <string>

#include "tests/bad_input/catalogue.hpp"

namespace cellmap::test {
namespace {

/// A valid .bt of one occupied leaf at depth 16: 16 inner records, each with child 0 (two bytes,
/// two bits per child: 01 occupied, 10 free, 11 inner), the last one with a leaf.
std::string oneLeafRecords() {
  std::string data;
  for (int depth = 0; depth < 15; ++depth) data += std::string("\x03\x00", 2);
  data += std::string("\x01\x00", 2);
  return data;
}

std::string btHeader(const std::string& res, const std::string& size = "17") {
  return "# Octomap OcTree binary file\nid OcTree\nsize " + size + "\nres " + res + "\ndata\n";
}

}  // namespace

CELLMAP_BAD_INPUTS(octree) {
  const std::string valid = btHeader("0.1") + oneLeafRecords();
  return {
      {"bt_empty_file", {{"map.bt", ""}}, "stats map.bt", {"map.bt"}},
      {"bt_truncated",
       {{"map.bt", valid.substr(0, valid.size() - 3)}},
       "stats map.bt",
       {"map.bt", "truncated"}},
      {"bt_res_and_data_on_one_line",
       {{"map.bt", "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.1 data\n" +
                       std::string(4096, '\xff') + "\ndata\n" + oneLeafRecords()}},
       "stats map.bt",
       {"map.bt"}},
      {"bt_resolution_nan",
       {{"map.bt", btHeader("nan") + oneLeafRecords()}},
       "stats map.bt",
       {"map.bt", "res"}},
      {"bt_missing", {}, "stats map.bt", {"map.bt", "does not exist"}},
      {"bt_wrong_extension", {{"map.octomap", valid}}, "stats map.octomap", {"map.octomap"}},
      {"bt_multimap_truncated",
       {{"map.bt", valid.substr(0, valid.size() - 1)}},
       "multimap map.bt --path {src}/datasets/box_on_pallet/paths/case1_edge_world.yaml -o mm.bt",
       {"map.bt"}},
      {"bt_render_truncated",
       {{"map.bt", valid.substr(0, valid.size() - 1)}},
       "render map.bt -o map.png",
       {"map.bt"}},
      {"ot_holds_a_color_octree",
       {{"map.ot",
         "# Octomap OcTree file\nid ColorOcTree\nsize 1\nres 0.1\ndata\n" + std::string(8, '\0')}},
       "stats map.ot",
       {"map.ot", "ColorOcTree"}},
  };
}

}  // namespace cellmap::test
