// Tile folders (stages/mapping/tile_folder.hpp) as `merge`, `stats` and `multimap` read them: not
// a folder, a folder without a manifest part, parts missing, foreign or disagreeing, hostile
// manifest values, tiles listed twice, missing, unlisted, truncated or corrupt. The valid folder
// is one tile at depth 1 whose root is a leaf.
#include <cmath>
#include <cstring>
#include <string>

#include "tests/bad_input/catalogue.hpp"

namespace cellmap::test {
namespace {

std::string record(float value, unsigned char children) {
  char bytes[5];
  std::memcpy(bytes, &value, 4);
  bytes[4] = static_cast<char>(children);
  return std::string(bytes, 5);
}

/// Tile 0 at depth 1, one leaf: its ancestor (the root, child 0) and its own record.
std::string tileBytes(const std::string& res = "0.01", float chain_value = 0.85f,
                      unsigned char chain_child = 1, float leaf = 0.85f) {
  return "# Octomap OcTree file\n# cellmap tile\nid OcTree\nsize 2\nres " + res + "\ndata\n" +
         record(chain_value, chain_child) + record(leaf, 0);
}

const std::size_t kTileBytes = tileBytes().size();

const std::string kTree = "resolution: 0.01 m\ntile_depth: 1\n";

/// A manifest part; `tile` is its one tile entry's keys after `file:` (empty: the valid one).
std::string part(const std::string& tree = kTree, const std::string& tile = "",
                 const std::string& head = "writer: 0\nwriters: 1\n",
                 const std::string& version = "1") {
  const std::string entry =
      tile.empty() ? "tile-1-0.ot, code: 0, nodes: 1, bytes: " + std::to_string(kTileBytes) +
                         ", root_log_odds: 0.85, root_leaf: true, known_keys: [0, 0, 0, 32768, "
                         "32768, 32768]"
                   : tile;
  return "format: cellmap tile folder\nversion: " + version + "\n" + head + tree +
         "pruned: true\nsensor_model: {prob_hit: 0.7, prob_miss: 0.4, clamping_min: 0.1192, "
         "clamping_max: 0.971, occupancy_threshold: 0.5}\ntiles:\n  - {file: " +
         entry + "}\n";
}

/// A folder `t` of one part and its tile, with `extra` files (or replacements).
std::map<std::string, std::string> folder(std::map<std::string, std::string> extra = {}) {
  std::map<std::string, std::string> files{{"t/tiles-0.yaml", part()},
                                           {"t/tile-1-0.ot", tileBytes()}};
  for (auto& [name, bytes] : extra) files[name] = bytes;
  return files;
}

const std::string kPath = "{src}/datasets/box_on_pallet/paths/case1_edge_world.yaml";

}  // namespace

CELLMAP_BAD_INPUTS(tile_folder) {
  const std::string tile_entry =
      "tile-1-0.ot, code: 0, nodes: 1, bytes: " + std::to_string(kTileBytes) +
      ", root_log_odds: 0.85, ";
  return {
      // --- the folder itself
      {"not_a_folder", {{"t.txt", "x"}}, "merge t.txt -o m.bt", {"t.txt", "not a tile folder"}},
      {"missing_folder", {}, "merge nowhere -o m.bt", {"nowhere", "does not exist"}},
      {"no_manifest_part", {{"t/notes.txt", "x"}}, "merge t -o m.bt", {"t", "tiles-0.yaml"}},
      {"output_not_bt_or_ot", folder(), "merge t -o m.txt", {"m.txt", ".bt or .ot"}},
      // --- manifest parts
      {"part_name_not_a_number",
       folder({{"t/tiles-01.yaml", part()}}),
       "merge t -o m.bt",
       {"tiles-01.yaml", "tiles-N.yaml"}},
      {"missing_part_of_two",
       folder({{"t/tiles-0.yaml", part(kTree, {}, "writer: 0\nwriters: 2\n")}}),
       "merge t -o m.bt",
       {"t", "tiles-1.yaml", "did not finish"}},
      {"part_beyond_writers",
       folder({{"t/tiles-1.yaml", part(kTree, {}, "writer: 1\nwriters: 1\n")}}),
       "merge t -o m.bt",
       {"tiles-1.yaml"}},
      {"writer_other_than_name",
       folder({{"t/tiles-0.yaml", part(kTree, {}, "writer: 3\nwriters: 1\n")}}),
       "merge t -o m.bt",
       {"tiles-0.yaml:3", "writer"}},
      {"version_2",
       folder({{"t/tiles-0.yaml", part(kTree, {}, "writer: 0\nwriters: 1\n", "2")}}),
       "merge t -o m.bt",
       {"tiles-0.yaml:2", "version"}},
      {"unknown_key",
       folder({{"t/tiles-0.yaml", part() + "colour: red\n"}}),
       "merge t -o m.bt",
       {"tiles-0.yaml", "colour"}},
      {"resolution_without_unit",
       folder({{"t/tiles-0.yaml", part("resolution: 0.01\ntile_depth: 1\n")}}),
       "merge t -o m.bt",
       {"tiles-0.yaml:5", "resolution"}},
      {"tile_depth_17",
       folder({{"t/tiles-0.yaml", part("resolution: 0.01 m\ntile_depth: 17\n")}}),
       "merge t -o m.bt",
       {"tiles-0.yaml:6", "tile_depth"}},
      {"tiles_not_a_list",
       folder({{"t/tiles-0.yaml", part().substr(0, part().find("tiles:\n")) + "tiles: many\n"}}),
       "merge t -o m.bt",
       {"tiles-0.yaml", "tiles", "list"}},
      {"code_out_of_range",
       folder(
           {{"t/tiles-0.yaml", part(kTree,
                                    "tile-1-0.ot, code: 8, nodes: 1, bytes: 1, root_log_odds: 0, "
                                    "root_leaf: true, known_keys: [0, 0, 0, 1, 1, 1]")}}),
       "merge t -o m.bt",
       {"tiles-0.yaml:10", "code", "8^1"}},
      {"file_name_escapes",
       folder({{"t/tiles-0.yaml", part(kTree,
                                       "../m.ot, code: 0, nodes: 1, bytes: 1, root_log_odds: 0, "
                                       "root_leaf: true, known_keys: [0, 0, 0, 1, 1, 1]")}}),
       "merge t -o m.bt",
       {"tiles-0.yaml:10", "file", "tile-1-0.ot"}},
      {"nodes_huge",
       folder({{"t/tiles-0.yaml",
                part(kTree,
                     "tile-1-0.ot, code: 0, nodes: 99999999999999999, bytes: 1, "
                     "root_log_odds: 0, root_leaf: false, known_keys: [0, 0, 0, 1, 1, 1]")}}),
       "merge t -o m.bt",
       {"tiles-0.yaml:10", "nodes"}},
      {"root_value_infinite",
       folder({{"t/tiles-0.yaml",
                part(kTree, tile_entry + "root_log_odds: .inf" +
                                ", root_leaf: true, known_keys: [0, 0, 0, 1, 1, 1]")}}),
       "merge t -o m.bt",
       {"tiles-0.yaml:10", "root_log_odds"}},
      {"known_keys_outside_the_tile",
       folder({{"t/tiles-0.yaml",
                part(kTree, tile_entry + "root_leaf: true, known_keys: [0, 0, 0, 40000, 1, 1]")}}),
       "merge t -o m.bt",
       {"tiles-0.yaml:10", "known_keys"}},
      {"parts_of_other_resolutions",
       folder(
           {{"t/tiles-0.yaml", part(kTree, {}, "writer: 0\nwriters: 2\n")},
            {"t/tiles-1.yaml", part("resolution: 0.02 m\ntile_depth: 1\n",
                                    tile_entry + "root_leaf: true, known_keys: [0, 0, 0, 1, 1, 1]",
                                    "writer: 1\nwriters: 2\n")}}),
       "merge t -o m.bt",
       {"tiles-1.yaml:5", "resolution", "tiles-0.yaml"}},
      {"tile_listed_twice",
       folder({{"t/tiles-0.yaml", part(kTree, {}, "writer: 0\nwriters: 2\n")},
               {"t/tiles-1.yaml", part(kTree, {}, "writer: 1\nwriters: 2\n")}}),
       "merge t -o m.bt",
       {"tiles-1.yaml:10", "listed twice", "tiles-0.yaml"}},
      // --- tile files
      {"tile_missing",
       {{"t/tiles-0.yaml", part()}},
       "merge t -o m.bt",
       {"tile-1-0.ot", "cannot be read"}},
      {"tile_of_another_depth",
       folder({{"t/tile-2-00.ot", tileBytes()}}),
       "merge t -o m.bt",
       {"tile-2-00.ot", "listed by no manifest part"}},
      {"tile_truncated",
       folder({{"t/tile-1-0.ot", tileBytes().substr(0, kTileBytes - 1)}}),
       "merge t -o m.bt",
       {"tile-1-0.ot", "truncated"}},
      {"tile_of_another_resolution",
       folder({{"t/tile-1-0.ot", tileBytes("0.02")}}),
       "merge t -o m.ot",
       {"tile-1-0.ot", "resolution"}},
      {"tile_chain_elsewhere",
       folder({{"t/tile-1-0.ot", tileBytes("0.01", 0.85f, 2)}}),
       "merge t -o m.bt",
       {"tile-1-0.ot", "chain"}},
      {"tile_root_not_listed",
       folder({{"t/tile-1-0.ot", tileBytes("0.01", 0.85f, 1, 0.5f)}}),
       "stats t",
       {"tile-1-0.ot", "root"}},
      {"tile_value_nan",
       folder({{"t/tile-1-0.ot", tileBytes("0.01", 0.85f, 1, NAN)}}),
       "merge t -o m.bt",
       {"tile-1-0.ot", "non-finite"}},
      {"tile_not_octomap",
       folder({{"t/tile-1-0.ot",
                [] {
                  std::string bytes = "# Octomap OcTree binary file\n";
                  bytes.resize(kTileBytes, '\n');
                  return bytes;
                }()}}),
       "merge t -o m.bt",
       {"tile-1-0.ot", "not an OctoMap"}},
      {"multimap_of_a_truncated_tile",
       folder({{"t/tile-1-0.ot", tileBytes().substr(0, kTileBytes - 1)}}),
       "multimap t --path " + kPath + " --allow-outside -o mm.bt",
       {"tile-1-0.ot", "truncated"}},
  };
}

}  // namespace cellmap::test
