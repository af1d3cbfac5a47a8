// The command line itself: unknown commands and options, missing and malformed arguments. Every
// command exits 2 on a usage error, as on any other bad input.
#include "tests/bad_input/catalogue.hpp"

namespace cellmap::test {

CELLMAP_BAD_INPUTS(usage) {
  return {
      {"unknown_command", {}, "frobnicate", {"frobnicate"}},
      {"no_command", {}, "", {"subcommand"}},
      {"unknown_option", {}, "stats map.bt --frobnicate", {"--frobnicate"}},
      {"stats_without_map", {}, "stats", {"MAP"}},
      {"check_without_robot", {}, "check map.bt --joints 0,0,0,0,0,0", {"--robot"}},
      {"check_unknown_option", {}, "check map.bt --robot r.yaml --jionts 0", {"--jionts"}},
      {"multimap_bad_units",
       {},
       "multimap map.bt --path p.yaml --units furlong -o out.bt",
       {"--units", "furlong"}},
      // README "Units": a bare length is refused, naming the option and both readings.
      {"multimap_radii_bare",
       {},
       "multimap map.bt --path p.yaml --radii 0.07,0.14 -o out.bt",
       {"--radii", "0.07 has no unit: write 0.07 mm or 0.07 m", "--units"}},
      {"multimap_min_voxel_bare",
       {},
       "multimap map.bt --path p.yaml --min-voxel 0.04 -o out.bt",
       {"--min-voxel", "0.04 has no unit"}},
      {"render_look_at_two_values", {}, "render map.bt --look-at 1 2 -o out.png", {"--look-at"}},
      {"localize_without_initial", {}, "localize scene.pcd part.stl -o pose.yaml", {"--initial"}},
      {"import_unknown_format", {}, "import frobnicate in.csv -o ds", {"frobnicate"}},
  };
}

}  // namespace cellmap::test
