// Pipeline configs (`cellmap run CONFIG`, `--set`): the YAML checks every YAML file gets before
// yaml-cpp parses it (size, control characters, nesting, complex keys), and the keys whose values
// size work or memory (map.octomap resolution and threads), refused before any stage runs. The
// tiny dataset is good.
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/tiny_dataset_case.hpp"

namespace cellmap::test {
namespace {

const std::string kHead = "dataset: ds\nstages:\n  - stage: profiles.load\n";

/// run.yaml as given.
BadInput configCase(const std::string& name, const std::string& run_yaml,
                    std::vector<std::string> expect) {
  return tinyDatasetRun(name, {{"run.yaml", run_yaml}}, std::move(expect));
}

/// run.yaml loading the tiny dataset into map.octomap with `keys` (four-space indented).
BadInput octomapCase(const std::string& name, const std::string& keys,
                     std::vector<std::string> expect) {
  return configCase(name, kHead + "  - stage: map.octomap\n" + keys, std::move(expect));
}

/// The tiny run with one --set.
BadInput setCase(const std::string& name, const std::string& set, std::vector<std::string> expect) {
  BadInput c =
      tinyDatasetRun(name, {{"run.yaml", kHead + "  - stage: map.octomap\n"}}, std::move(expect));
  c.args += " --set '" + set + "'";
  return c;
}

}  // namespace

CELLMAP_BAD_INPUTS(config) {
  return {
      // The YAML itself, before yaml-cpp.
      configCase("complex_key_top", "? [dataset, x]\n: ds\n" + kHead,
                 {"run.yaml:1", "a key must be a plain name"}),
      configCase("complex_key_in_stage", kHead + "    ? [leaf, size]\n    : 1\n",
                 {"run.yaml:4", "a key must be a plain name"}),
      configCase("flow_complex_key", kHead + "    {[a]: 1}: 2\n",
                 {"run.yaml:4", "a key must be a plain name"}),
      configCase("nul_byte", std::string("dataset: ds\0\n", 13) + "stages: []\n",
                 {"run.yaml:1", "NUL"}),
      configCase("bell_character", kHead + "  - stage: map.octomap\a\n",
                 {"run.yaml:4", "control character"}),
      configCase("delete_character", "dataset: ds\x7f\n" + kHead.substr(12),
                 {"run.yaml:1", "control character"}),
      configCase("flow_nesting_deep",
                 kHead + "    x: " + std::string(5000, '{') + std::string(5000, '}') + "\n",
                 {"run.yaml:4", "nest deeper than 64"}),
      configCase("too_large", kHead + "#" + std::string(9u << 20, ' ') + "\n",
                 {"run.yaml", "at most 8388608 bytes"}),
      configCase("not_a_map", "- stage: profiles.load\n", {"run.yaml", "must be a map"}),
      // Preflight: the files stages read exist before the first stage runs.
      configCase("path_file_missing", kHead + "  - stage: profiles.path\n    file: gone.yaml\n",
                 {"run.yaml:5", "(profiles.path).file: file does not exist", "gone.yaml"}),
      configCase("path_file_is_a_folder", kHead + "  - stage: profiles.path\n    file: ds\n",
                 {"run.yaml:5", "(profiles.path).file: is a folder, expected a file"}),
      configCase("dataset_name_too_long",
                 "dataset: " + std::string(300, 'd') + "\n" + kHead.substr(12),
                 {"run.yaml", "dataset"}),
      configCase("syntax_error", "dataset: ds\nstages: [\n", {"run.yaml", "not valid YAML"}),
      // map.octomap: keys that size the work.
      octomapCase("threads_two_billion", "    threads: 2000000000\n",
                  {"map.octomap", "threads", "1024"}),
      octomapCase("threads_negative", "    threads: -1\n", {"map.octomap", "threads"}),
      octomapCase("threads_text", "    threads: many\n", {"map.octomap", "threads"}),
      octomapCase("resolution_1_km", "    resolution: 1 km\n", {"map.octomap", "resolution"}),
      // README "Units": a bare length or angle is refused with the key and both readings.
      octomapCase(
          "resolution_bare", "    resolution: 0.5\n",
          {"run.yaml:5", "(map.octomap).resolution", "0.5 has no unit: write 0.5 mm or 0.5 m"}),
      setCase("set_resolution_bare", "map.octomap.resolution=0.5",
              {"resolution", "0.5 has no unit", "--set map.octomap.resolution=0.5"}),
      configCase(
          "crop_box_element_bare",
          kHead +
              "  - stage: filter.crop_box\n    min: [-1 m, -1, -1 m]\n    max: [1 m, 1 m, 1 m]\n",
          {"(filter.crop_box).min", "element 1: -1 has no unit"}),
      octomapCase("resolution_1e9_m", "    resolution: 1e9\n", {"map.octomap", "resolution"}),
      octomapCase("resolution_1_nm", "    resolution: 1e-9\n", {"map.octomap", "resolution"}),
      octomapCase("resolution_nan", "    resolution: .nan\n", {"map.octomap", "resolution"}),
      octomapCase("resolution_zero", "    resolution: 0 mm\n", {"map.octomap", "resolution"}),
      octomapCase("unknown_key", "    resolutoin: 5 mm\n", {"map.octomap", "resolutoin"}),
      configCase("endpoints_resolution_1_km",
                 kHead + "  - stage: map.endpoints\n    resolution: 1 km\n",
                 {"map.endpoints", "resolution"}),
      // --set: its value is YAML, checked the same way.
      setCase("set_threads_huge", "map.octomap.threads=2000000000", {"threads"}),
      setCase("set_resolution_huge", "map.octomap.resolution=1 km", {"resolution"}),
      setCase("set_complex_key_value", "map.octomap.resolution={[a]: 1}",
              {"--set", "a key must be a plain name"}),
      setCase("set_deep_value", "map.octomap.resolution=" + std::string(100, '['),
              {"--set", "nest deeper than 64"}),
      setCase("set_control_character", "map.octomap.resolution=5\x01mm",
              {"--set", "control character"}),
  };
}

}  // namespace cellmap::test
