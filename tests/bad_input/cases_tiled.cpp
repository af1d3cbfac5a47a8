// map.octomap's tiled method (`method: tiled`, `tile_depth`): a tile depth outside [0, 16] (or -1
// for the automatic choice), not an integer, or a method name that is not one, in the config or
// by --set; refused with the key before any stage runs. The tiny dataset is good.
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/tiny_dataset_case.hpp"

namespace cellmap::test {
namespace {

const std::string kOctomap =
    "dataset: ds\nstages:\n  - stage: profiles.load\n  - stage: map.octomap\n";

/// The tiny run into map.octomap's tiled method with `keys` (four-space indented) and `args`.
BadInput tiledCase(const std::string& name, const std::string& keys,
                   std::vector<std::string> expect, const std::string& args = "") {
  BadInput c = tinyDatasetRun(name, {{"run.yaml", kOctomap + "    method: tiled\n" + keys}},
                              std::move(expect));
  c.args += args;
  return c;
}

}  // namespace

CELLMAP_BAD_INPUTS(tiled) {
  return {
      tiledCase("tile_depth_17", "    tile_depth: 17\n",
                {"run.yaml:6", "(map.octomap).tile_depth", "16"}),
      tiledCase("tile_depth_minus_2", "    tile_depth: -2\n",
                {"run.yaml:6", "(map.octomap).tile_depth", "-1"}),
      tiledCase("tile_depth_fraction", "    tile_depth: 8.5\n",
                {"run.yaml:6", "(map.octomap).tile_depth"}),
      tiledCase("tile_depth_text", "    tile_depth: deep\n",
                {"run.yaml:6", "(map.octomap).tile_depth"}),
      tiledCase("set_tile_depth_huge", "", {"tile_depth", "16"},
                " --set 'map.octomap.tile_depth=2000000000'"),
      tinyDatasetRun("method_misspelt", {{"run.yaml", kOctomap + "    method: tiles\n"}},
                     {"run.yaml:5", "(map.octomap).method", "tiled"}),
  };
}

}  // namespace cellmap::test
