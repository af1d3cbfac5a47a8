// OctoMap files (.bt, .ot) as every command that reads a map reads them: stats, multimap,
// render and check all go through the one reader (stages/mapping/octree_io.hpp). Classes: the
// header read differently by a line parse and OctoMap's token parse, resolutions and counts out
// of range, node records truncated, corrupt, too deep or followed by other bytes.
#include <cmath>
#include <cstring>
#include <string>

#include "tests/bad_input/catalogue.hpp"

namespace cellmap::test {
namespace {

/// A valid .bt of one occupied leaf at depth 16: 16 inner records of two bytes (two bits per
/// child: 01 free, 10 occupied, 11 inner; child 0 in the lowest bits), each with child 0, the
/// last one with an occupied leaf there. 17 nodes.
std::string btRecords(int inner_levels = 15) {
  std::string data;
  for (int depth = 0; depth < inner_levels; ++depth) data += std::string("\x03\x00", 2);
  data += std::string("\x02\x00", 2);
  return data;
}

/// The .ot of the same tree: per node a float log-odds and a byte of child flags, depth first.
std::string otRecords(float leaf_value = 2.0f, int inner_levels = 16) {
  std::string data;
  const auto record = [&data](float value, char children) {
    char bytes[4];
    std::memcpy(bytes, &value, 4);
    data.append(bytes, 4);
    data += children;
  };
  for (int depth = 0; depth < inner_levels; ++depth) record(2.0f, '\x01');
  record(leaf_value, '\0');
  return data;
}

std::string btHeader(const std::string& res, const std::string& size = "17") {
  return "# Octomap OcTree binary file\nid OcTree\nsize " + size + "\nres " + res + "\ndata\n";
}

std::string otHeader(const std::string& res, const std::string& size = "17") {
  return "# Octomap OcTree file\nid OcTree\nsize " + size + "\nres " + res + "\ndata\n";
}

const std::string kPath = "{src}/datasets/box_on_pallet/paths/case1_edge_world.yaml";
const std::string kRobot = "{src}/datasets/robots/cellmap_arm/robot.yaml";

}  // namespace

CELLMAP_BAD_INPUTS(octree) {
  const std::string valid = btHeader("0.1") + btRecords();
  const std::string valid_ot = otHeader("0.1") + otRecords();
  const std::string ff_after_res_data =
      "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.1 data\n" +
      std::string(4096, '\xff') + "\ndata\n" + btRecords();
  return {
      // --- the header: what a line parse and OctoMap's token parse would read differently
      {"bt_empty_file", {{"map.bt", ""}}, "stats map.bt", {"map.bt"}},
      {"bt_res_and_data_on_one_line",
       {{"map.bt", ff_after_res_data}},
       "stats map.bt",
       {"map.bt:4", "res VALUE", "'data' after the value"}},
      {"ot_res_and_data_on_one_line",
       {{"map.ot",
         "# Octomap OcTree file\nid OcTree\nsize 17\nres 0.1 data\n" + std::string(4096, '\xff')}},
       "stats map.ot",
       {"map.ot:4", "res VALUE"}},
      {"bt_id_value_on_the_next_line",
       {{"map.bt",
         "# Octomap OcTree binary file\nid\nOcTree\nsize 17\nres 0.1\ndata\n" + btRecords()}},
       "stats map.bt",
       {"map.bt:2", "'id VALUE'", "no value"}},
      {"bt_two_entries_on_one_line",
       {{"map.bt",
         "# Octomap OcTree binary file\nid OcTree size 17\nres 0.1\ndata\n" + btRecords()}},
       "stats map.bt",
       {"map.bt:2", "'size' after the value"}},
      {"bt_data_with_more_on_its_line",
       {{"map.bt",
         "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.1\ndata 17\n" + btRecords()}},
       "stats map.bt",
       {"map.bt:5", "'data' alone"}},
      {"bt_res_twice",
       {{"map.bt", "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.1\nres 1e-300\ndata\n" +
                       btRecords()}},
       "stats map.bt",
       {"map.bt:5", "'res' appears twice"}},
      {"bt_unknown_header_entry",
       {{"map.bt",
         "# Octomap OcTree binary file\nid OcTree\nsize 17\nresolution 0.1\ndata\n" + btRecords()}},
       "stats map.bt",
       {"map.bt:4", "unknown header entry 'resolution'"}},
      {"bt_no_res",
       {{"map.bt", "# Octomap OcTree binary file\nid OcTree\nsize 17\ndata\n" + btRecords()}},
       "stats map.bt",
       {"map.bt:4", "no 'res'"}},
      {"bt_no_data_line",
       {{"map.bt", "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.1\n"}},
       "stats map.bt",
       {"map.bt", "no 'data' line"}},
      {"bt_first_line_of_an_ot",
       {{"map.bt", "# Octomap OcTree file\nid OcTree\nsize 17\nres 0.1\ndata\n" + btRecords()}},
       "stats map.bt",
       {"map.bt:1", "# Octomap OcTree binary file"}},
      {"bt_id_of_a_counting_tree",
       {{"map.bt", "# Octomap OcTree binary file\nid CountingOcTree\nsize 17\nres 0.1\ndata\n" +
                       btRecords()}},
       "stats map.bt",
       {"map.bt", "CountingOcTree, not an OcTree"}},
      {"ot_holds_a_color_octree",
       {{"map.ot",
         "# Octomap OcTree file\nid ColorOcTree\nsize 1\nres 0.1\ndata\n" + std::string(8, '\0')}},
       "stats map.ot",
       {"map.ot", "ColorOcTree"}},

      // --- the resolution: finite, plain decimal, 1 µm to 100 m
      {"bt_resolution_denormal",
       {{"map.bt", btHeader("1e-300") + btRecords()}},
       "stats map.bt",
       {"map.bt:4", "res", "1e-06 m to 100 m", "1e-300"}},
      {"bt_resolution_nan",
       {{"map.bt", btHeader("nan") + btRecords()}},
       "stats map.bt",
       {"map.bt:4", "res", "decimal number"}},
      {"bt_resolution_infinite",
       {{"map.bt", btHeader("inf") + btRecords()}},
       "stats map.bt",
       {"map.bt:4", "res"}},
      {"bt_resolution_zero",
       {{"map.bt", btHeader("0") + btRecords()}},
       "stats map.bt",
       {"map.bt:4", "1e-06 m to 100 m"}},
      {"bt_resolution_negative",
       {{"map.bt", btHeader("-0.1") + btRecords()}},
       "stats map.bt",
       {"map.bt:4", "1e-06 m to 100 m"}},
      {"bt_resolution_huge",
       {{"map.bt", btHeader("1e9") + btRecords()}},
       "stats map.bt",
       {"map.bt:4", "1e-06 m to 100 m"}},
      {"bt_resolution_overflows_a_double",
       {{"map.bt", btHeader("1e999") + btRecords()}},
       "stats map.bt",
       {"map.bt:4", "res"}},
      {"bt_resolution_hex_float",
       {{"map.bt", btHeader("0x1p-3") + btRecords()}},
       "stats map.bt",
       {"map.bt:4", "decimal number", "0x1p-3"}},
      {"bt_resolution_with_trailing_characters",
       {{"map.bt", btHeader("0.1m") + btRecords()}},
       "stats map.bt",
       {"map.bt:4", "decimal number"}},
      {"ot_resolution_denormal",
       {{"map.ot", otHeader("4.9e-324") + otRecords()}},
       "stats map.ot",
       {"map.ot:4", "1e-06 m to 100 m"}},

      // --- the node count: a decimal below 2^32, equal to the records
      {"bt_size_negative",
       {{"map.bt", btHeader("0.1", "-1") + btRecords()}},
       "stats map.bt",
       {"map.bt:3", "node count"}},
      {"bt_size_beyond_32_bits",
       {{"map.bt", btHeader("0.1", "4294967313") + btRecords()}},
       "stats map.bt",
       {"map.bt:3", "0 to 4294967295"}},
      {"bt_size_larger_than_the_records",
       {{"map.bt", btHeader("0.1", "4294967295") + btRecords()}},
       "stats map.bt",
       {"map.bt", "truncated"}},
      {"bt_size_smaller_than_the_records",
       {{"map.bt", btHeader("0.1", "5") + btRecords()}},
       "stats map.bt",
       {"map.bt", "more nodes than the 5 of the header"}},
      {"bt_size_zero_then_records",
       {{"map.bt", btHeader("0.1", "0") + btRecords()}},
       "stats map.bt",
       {"map.bt", "the header says 0 nodes", "32 bytes follow"}},

      // --- the node records
      {"bt_truncated",
       {{"map.bt", valid.substr(0, valid.size() - 3)}},
       "stats map.bt",
       {"map.bt", "truncated"}},
      {"bt_bytes_after_the_last_node",
       {{"map.bt", valid + "junk"}},
       "stats map.bt",
       {"map.bt", "4 bytes follow the last of its 17 nodes"}},
      {"bt_deeper_than_16_levels",
       {{"map.bt", btHeader("0.1", "18") + btRecords(16)}},
       "stats map.bt",
       {"map.bt", "below the leaf depth"}},
      {"bt_all_inner_nodes",
       {{"map.bt", btHeader("0.1") + std::string(4096, '\xff')}},
       "stats map.bt",
       {"map.bt", "corrupt"}},
      {"ot_truncated",
       {{"map.ot", valid_ot.substr(0, valid_ot.size() - 2)}},
       "stats map.ot",
       {"map.ot", "truncated"}},
      {"ot_deeper_than_16_levels",
       {{"map.ot", otHeader("0.1", "18") + otRecords(2.0f, 17)}},
       "stats map.ot",
       {"map.ot", "below the leaf depth"}},
      {"ot_log_odds_nan",
       {{"map.ot", otHeader("0.1") + otRecords(std::nanf(""))}},
       "stats map.ot",
       {"map.ot", "node 17", "not a finite number"}},
      {"ot_log_odds_infinite",
       {{"map.ot", otHeader("0.1") + otRecords(HUGE_VALF)}},
       "stats map.ot",
       {"map.ot", "not a finite number"}},
      {"ot_bytes_after_the_last_node",
       {{"map.ot", valid_ot + std::string(5, '\0')}},
       "stats map.ot",
       {"map.ot", "5 bytes follow"}},

      // --- the file itself
      {"bt_missing", {}, "stats map.bt", {"map.bt", "does not exist"}},
      {"bt_is_a_folder", {{"map.bt/inside", ""}}, "stats map.bt", {"map.bt", "not a regular file"}},
      {"bt_wrong_extension", {{"map.octomap", valid}}, "stats map.octomap", {"map.octomap"}},

      // --- every command that reads a map
      {"bt_stats_json_resolution_denormal",
       {{"map.bt", btHeader("1e-300") + btRecords()}},
       "stats map.bt --json",
       {"map.bt:4", "res"}},
      {"bt_multimap_truncated",
       {{"map.bt", valid.substr(0, valid.size() - 1)}},
       "multimap map.bt --path " + kPath + " -o mm.bt",
       {"map.bt"}},
      {"bt_multimap_res_and_data_on_one_line",
       {{"map.bt", ff_after_res_data}},
       "multimap map.bt --path " + kPath + " -o mm.bt",
       {"map.bt:4"}},
      {"ot_multimap_log_odds_nan",
       {{"map.ot", otHeader("0.1") + otRecords(std::nanf(""))}},
       "multimap map.ot --path " + kPath + " -o mm.ot",
       {"map.ot", "not a finite number"}},
      {"bt_render_truncated",
       {{"map.bt", valid.substr(0, valid.size() - 1)}},
       "render map.bt -o map.png",
       {"map.bt"}},
      {"bt_render_res_and_data_on_one_line",
       {{"map.bt", ff_after_res_data}},
       "render map.bt -o map.png",
       {"map.bt:4"}},
      {"ot_render_resolution_denormal",
       {{"map.ot", otHeader("1e-300") + otRecords()}},
       "render map.ot -o map.png",
       {"map.ot:4", "res"}},
      {"bt_check_res_and_data_on_one_line",
       {{"map.bt", ff_after_res_data}},
       "check map.bt --robot " + kRobot + " --joints 0,0,0,0,0,0",
       {"map.bt:4"}},
      {"ot_check_deeper_than_16_levels",
       {{"map.ot", otHeader("0.1", "18") + otRecords(2.0f, 17)}},
       "check map.ot --robot " + kRobot + " --joints 0,0,0,0,0,0",
       {"map.ot", "below the leaf depth"}},
      {"bt_check_path_resolution_denormal",
       {{"map.bt", btHeader("1e-300") + btRecords()}},
       "check map.bt --robot " + kRobot + " --path " + kPath,
       {"map.bt:4", "res"}},
  };
}

}  // namespace cellmap::test
