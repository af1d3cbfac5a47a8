// Scene YAML (`cellmap simulate`): the work a scene asks for — rays over all passes, from their
// length, speed, the profile rate and points per profile — counted and refused beyond max_rays
// before anything is simulated; and the YAML checks before yaml-cpp. The shipped scene with one
// change, its meshes and path read from the source tree.
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/robot_inputs.hpp"

namespace cellmap::test {
namespace {

std::string shippedScene() {
  const auto scene = sourceDir() / "datasets" / "box_on_pallet" / "scene";
  std::string yaml = readFile(scene / "scene.yaml");
  for (const char* mesh : {"floor.stl", "pallet.stl", "box.stl"})
    yaml = replaced(yaml, std::string("file: ") + mesh, "file: " + (scene / mesh).string());
  return replaced(yaml, "process_path: process_path.yaml",
                  "process_path: " + (scene / "process_path.yaml").string());
}

BadInput sceneCase(const std::string& name, const std::string& from, const std::string& to,
                   std::vector<std::string> expect) {
  expect.insert(expect.begin(), "scene.yaml");
  return {name,
          {{"scene.yaml", replaced(shippedScene(), from, to)}},
          "simulate scene.yaml -o out",
          std::move(expect)};
}

}  // namespace

CELLMAP_BAD_INPUTS(scene) {
  return {
      sceneCase("speed_1e_9", "speed_mm_s: 1250", "speed_mm_s: 1e-9",
                {"passes[0]", "rays", "max_rays"}),
      sceneCase("line_10_km", "end: [0.60, -0.03, 0.75]", "end: [10000, -0.03, 0.75]",
                {"passes[0]", "max_rays"}),
      sceneCase("arc_1e9_turns", "angle: 360 deg", "angle: 1e9 deg", {"passes[3]", "max_rays"}),
      sceneCase("profile_rate_huge", "profile_rate_hz: 500", "profile_rate_hz: 1e12", {"max_rays"}),
      sceneCase("max_rays_small", "seed: 20261213", "seed: 20261213\nmax_rays: 1000",
                {"passes[0]", "more than max_rays 1000"}),
      sceneCase("max_rays_zero", "seed: 20261213", "seed: 20261213\nmax_rays: 0",
                {"max_rays", ">= 1"}),
      sceneCase("max_rays_nan", "seed: 20261213", "seed: 20261213\nmax_rays: .nan",
                {"max_rays", "finite"}),
      sceneCase("speed_zero", "speed_mm_s: 1250", "speed_mm_s: 0", {"speed_mm_s", "> 0"}),
      sceneCase("points_per_profile_huge", "points_per_profile: 400",
                "points_per_profile: 100000000", {"points_per_profile"}),
      sceneCase("complex_key", "seed: 20261213", "? [seed]\n: 20261213",
                {"a key must be a plain name"}),
      sceneCase("nul_byte", "seed: 20261213", std::string("seed: 20261213\0", 15), {"NUL"}),
      sceneCase("deep_nesting", "seed: 20261213",
                "seed: 20261213\nx: " + std::string(300, '[') + std::string(300, ']'),
                {"nest deeper than 64"}),
      sceneCase("unknown_key", "seed: 20261213", "seed: 20261213\nmax_ray: 5", {"max_ray"}),
      // A name longer than the file system allows (ENAMETOOLONG): "does not exist", not a throw
      // of std::filesystem (the scene fuzzer found it).
      sceneCase("process_path_name_too_long",
                "process_path: ", "process_path: " + std::string(300, 'f') + "/",
                {"process_path", "file does not exist"}),
      sceneCase("mesh_name_too_long", "file: ", "file: " + std::string(300, 'm') + "/",
                {"mesh file does not exist"}),
  };
}

}  // namespace cellmap::test
