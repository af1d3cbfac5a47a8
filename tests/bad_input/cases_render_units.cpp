// `cellmap render`'s lengths and angles carry their units (--look-at, --cloud-voxel,
// --model-spacing; --azimuth and --elevation are degrees when bare): a bare length is refused,
// naming the option and how to write it, before anything is read or drawn.
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/mesh_inputs.hpp"

namespace cellmap::test {
namespace {

using mesh_inputs::kPose;
using mesh_inputs::scanPly;

BadInput renderUnits(const std::string& name, const std::string& options,
                     std::vector<std::string> expect) {
  return {name,
          {{"scan.ply", scanPly()}, {"part.stl", binaryStl(cubeTriangles())}, {"pose.yaml", kPose}},
          "render scan.ply -o out.png " + options,
          std::move(expect)};
}

}  // namespace

CELLMAP_BAD_INPUTS(render_units) {
  return {
      renderUnits("look_at_bare", "--look-at 0.1 0.2 0.3",
                  {"--look-at", "has no unit", "0.1 mm", "--look-at 0 0 0.5 m"}),
      renderUnits("look_at_one_bare", "--look-at 0m 0m 0.3", {"--look-at", "has no unit"}),
      renderUnits("look_at_not_a_unit", "--look-at 0 0 0.5 deg",
                  {"--look-at", "expected a length unit", "'deg'"}),
      renderUnits("cloud_voxel_bare", "--cloud-voxel 0.002",
                  {"--cloud-voxel", "has no unit", "0.002 mm", "--cloud-voxel 2 mm"}),
      renderUnits("cloud_voxel_angle", "--cloud-voxel 2 deg", {"--cloud-voxel", "'deg'"}),
      renderUnits("model_spacing_bare", "--model part.stl --pose pose.yaml --model-spacing 0.005",
                  {"--model-spacing", "has no unit"}),
      renderUnits("azimuth_text", "--azimuth thirty", {"--azimuth", "expected a finite angle"}),
      renderUnits("azimuth_length", "--azimuth 30 mm", {"--azimuth", "expected a finite angle"}),
      renderUnits("elevation_nan", "--elevation nan deg", {"--elevation", "angle"}),
      renderUnits("elevation_beyond_90", "--elevation 100 deg", {"--elevation", "[-90, 90] deg"}),
      renderUnits("frame_part_without_model", "--frame part", {"--frame", "--model"}),
      // A scan in mm read as metres: 500 "m" from the origin.
      {"scan_in_mm_read_as_metres",
       {{"scan.ply",
         "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
         "property float z\nend_header\n0 0 500\n10 0 500\n"}},
       "render scan.ply -o out.png",
       {"--cloud-voxel", "too small", "--cloud-units mm"}},
  };
}

}  // namespace cellmap::test
