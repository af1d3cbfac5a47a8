// Meshes (STL, PLY, OBJ) through every command that reads one — `localize SCENE MESH`, `render
// --model`, `check --robot` and `render --robot` with a URDF whose collision mesh (or a ROBOT.yaml
// whose tool mesh) is broken, `simulate` with a broken scene mesh — all through the one reader,
// io::readMesh. Every class of issue 13 for meshes: hostile headers and lists (3), counts beyond
// the file and work beyond the limits (5), degenerate meshes named (6), and formats not read.
#include <optional>
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/mesh_inputs.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::test {
namespace {

using namespace mesh_inputs;

/// A mesh (file `file`, bytes `mesh`; no file if absent) as `localize`'s MESH, against a good
/// scan and start pose; config.yaml for --config asks for 100 nm between samples.
BadInput localizeMesh(std::string name, const std::string& file, std::optional<std::string> mesh,
                      std::vector<std::string> expect, const std::string& options = "") {
  std::map<std::string, std::string> files{{"scan.ply", scanPly()},
                                           {"start.yaml", kPose},
                                           {"config.yaml", "sample_spacing: 0.0001 mm\n"}};
  if (mesh) files[file] = std::move(*mesh);
  return {"localize_" + std::move(name), files,
          "localize scan.ply " + file + " --initial start.yaml -o pose.yaml" + options,
          std::move(expect)};
}

/// A mesh as `render --model` over a good scan.
BadInput renderModel(std::string name, const std::string& file, std::string mesh,
                     std::vector<std::string> expect, const std::string& options = "") {
  return {"render_model_" + std::move(name),
          {{"scan.ply", scanPly()}, {"pose.yaml", kPose}, {file, std::move(mesh)}},
          "render scan.ply --model " + file + " --pose pose.yaml -o out.png" + options,
          std::move(expect)};
}

/// The shipped cellmap_arm with its wrist's collision sphere replaced by the mesh `file` (and,
/// if `tool` is set, the torch given as that mesh instead).
std::map<std::string, std::string> robotWithMesh(const std::string& file, std::string mesh,
                                                 bool tool = false) {
  const auto arm = sourceDir() / "datasets" / "robots" / "cellmap_arm";
  std::string urdf = readFile(arm / "arm.urdf");
  std::string yaml = readFile(arm / "robot.yaml");
  if (tool) {
    const std::size_t at = yaml.find("tool:\n") + 6;
    yaml.insert(at, "  mesh: " + file + "\n");
  } else {
    const std::string sphere = "<sphere radius=\"0.075\"/>";
    urdf.replace(urdf.find(sphere), sphere.size(), "<mesh filename=\"" + file + "\"/>");
  }
  // One occupied leaf at depth 16 (15 inner records with child 0, then the leaf): the map is
  // read after the robot, and is good.
  std::string map = "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.1\ndata\n";
  for (int i = 0; i < 15; ++i) map += std::string("\x03\x00", 2);
  map += std::string("\x01\x00", 2);
  return {{"arm.urdf", urdf}, {"robot.yaml", yaml}, {file, std::move(mesh)}, {"map.bt", map}};
}

BadInput checkRobot(std::string name, const std::string& file, std::string mesh,
                    std::vector<std::string> expect, bool tool = false) {
  return {"check_" + std::move(name), robotWithMesh(file, std::move(mesh), tool),
          "check map.bt --robot robot.yaml --joints 0,0,0,0,90,0", std::move(expect)};
}

/// The shipped scene with its box replaced by the mesh `file`; the other meshes and the path
/// read from the source tree.
BadInput simulateScene(std::string name, const std::string& file, std::string mesh,
                       std::vector<std::string> expect) {
  const auto scene = sourceDir() / "datasets" / "box_on_pallet" / "scene";
  std::string yaml = readFile(scene / "scene.yaml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    yaml.replace(yaml.find(from), from.size(), to);
  };
  replace("file: floor.stl", "file: " + (scene / "floor.stl").string());
  replace("file: pallet.stl", "file: " + (scene / "pallet.stl").string());
  replace("file: box.stl", "file: " + file);
  replace("process_path: process_path.yaml",
          "process_path: " + (scene / "process_path.yaml").string());
  return {"simulate_" + std::move(name),
          {{"scene.yaml", yaml}, {file, std::move(mesh)}},
          "simulate scene.yaml -o out",
          std::move(expect)};
}

/// `cellmap run` of the shipped dataset's profiles into localize.icp against the mesh `file`,
/// with the stage's further `keys`.
BadInput runLocalize(std::string name, const std::string& file, std::string mesh,
                     std::vector<std::string> expect, const std::string& keys = "") {
  return {"run_" + std::move(name),
          {{"run.yaml", "stages:\n  - stage: profiles.load\n  - stage: localize.icp\n    mesh: " +
                            file + "\n    transform_path: false\n" + keys},
           {file, std::move(mesh)}},
          "run run.yaml --set dataset={src}/datasets/box_on_pallet --output {dir}/out",
          std::move(expect),
          2,
          {"out", "out/report.failed.json"}};
}

/// A tetrahedron flattened into a plane (its fourth corner inside the other three): closed, with
/// an area, and no volume.
std::string flatStl() {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0), d(0.25, 0.25, 0);
  return binaryStl({{a, b, c}, {a, d, b}, {b, d, c}, {c, d, a}});
}

}  // namespace

CELLMAP_BAD_INPUTS(mesh) {
  const std::string v3 = plyHead() + "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string stl_garbage =
      "solid part\nfacet normal 0 0 1\nouter loop\nvertex 0 0 oops\nendloop\nendfacet\n";
  const std::string obj_out_of_range = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
  PlyLayout binary;
  binary.format = "binary_little_endian";
  return {
      // PLY as a mesh.
      localizeMesh("ply_list_x_aborts_pcl", "part.ply", listXPly(),
                   {"part.ply:4", "property x of element vertex must be a scalar, not a list"}),
      localizeMesh("ply_face_index_out_of_range", "part.ply",
                   v3 + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
                   {"part.ply:13", "vertex index 7 is out of range"}),
      localizeMesh("ply_claims_4e9_vertices", "part.ply", claims4e9VerticesPly(),
                   {"part.ply:3", "declares 4000000000 vertices"}),
      localizeMesh("ply_truncated_binary", "part.ply", truncatedBinaryPly(),
                   {"part.ply", "bytes after the header hold at most"}),
      localizeMesh("ply_degenerate", "part.ply", v3 + "end_header\n0 0 0\n1 1 1\n2 2 2\n3 0 1 2\n",
                   {"part.ply", "degenerate"}),
      localizeMesh("ply_nan_vertex", "part.ply",
                   v3 + "end_header\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n",
                   {"part.ply", "vertex 1 has a coordinate that is not finite"}),
      localizeMesh("ply_empty", "part.ply", "", {"part.ply", "is empty"}),
      localizeMesh("ply_points_only", "part.ply", plyHead() + "end_header\n0 0 0\n1 0 0\n0 1 0\n",
                   {"part.ply", "holds no triangles"}),
      localizeMesh("ply_float_indices", "part.ply",
                   plyHead() + "element face 1\nproperty list uchar float vertex_indices\n"
                               "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                   {"part.ply:8", "integer type"}),
      localizeMesh("ply_list_count_beyond_file", "part.ply",
                   v3 + "end_header\n0 0 0\n1 0 0\n0 1 0\n250 0 1 2\n",
                   {"part.ply:13", "declares 250 items"}),
      localizeMesh("ply_garbage_value", "part.ply",
                   v3 + "end_header\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n",
                   {"part.ply:11", "expected a number, got 'zero'"}),
      // STL.
      localizeMesh("stl_count_larger_than_file", "part.stl", stlCountTooLarge(),
                   {"part.stl", "84 + 50 x 13 = 734 bytes, but the file has 684"}),
      localizeMesh("stl_ascii_garbage", "part.stl", stl_garbage,
                   {"part.stl:4", "expected a vertex coordinate, got 'oops'"}),
      localizeMesh("stl_short", "part.stl", "solid",
                   {"part.stl", "expected 'facet' or 'endsolid'"}),
      localizeMesh("stl_degenerate", "part.stl",
                   binaryStl({{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
                               Eigen::Vector3d(3, 0, 0)}}),
                   {"part.stl", "degenerate"}),
      localizeMesh("stl_no_triangles", "part.stl", binaryStl({}),
                   {"part.stl", "holds no triangles"}),
      // OBJ.
      localizeMesh("obj_index_out_of_range", "part.obj", obj_out_of_range,
                   {"part.obj:4", "vertex 4 is referenced, but the file defines 3"}),
      localizeMesh("obj_free_form", "part.obj", "v 0 0 0\ncstype bezier\n",
                   {"part.obj:2", "free-form geometry"}),
      localizeMesh("obj_unknown_statement", "part.obj", "v 0 0 0\nvv 1 2 3\n",
                   {"part.obj:2", "unknown statement 'vv'"}),
      localizeMesh("obj_index_zero", "part.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
                   {"part.obj:4", "indices from 1"}),
      // What is not read at all.
      localizeMesh("mesh_collada_refused", "part.dae", "<COLLADA/>",
                   {"part.dae", "STL (.stl), PLY (.ply) or OBJ (.obj), not '.dae'"}),
      localizeMesh("mesh_missing", "part.stl", std::nullopt, {"part.stl", "does not exist"}),
      localizeMesh("mesh_far_away", "part.obj", "v 0 0 0\nv 1 0 0\nv 0 5e12 0\nf 1 2 3\n",
                   {"part.obj", "beyond the 1e12"}),
      // Work bounded by the spacing: a 10 km part sampled every millimetre, a fine spacing.
      localizeMesh(
          "mesh_10km_at_sample_spacing", "part.stl", binaryStl(cubeTimes(1e4)),
          {"sample_spacing", "part.stl", "6e+14 surface samples", "more than the 10000000"}),
      localizeMesh("sample_spacing_nanometre", "part.stl", binaryStl(cubeTimes(0.1)),
                   {"sample_spacing", "part.stl", "more than the 10000000"},
                   " --config config.yaml"),
      localizeMesh("mesh_smaller_than_one_sample", "part.stl", binaryStl(cubeTimes(1e-5)),
                   {"part.stl", "the mesh (6e-10 m^2) hold no sample at sample_spacing 1 mm"}),
      // cellmap run: localize.icp's mesh.
      runLocalize("localize_mesh_ply_list_x", "part.ply", listXPly(),
                  {"stages[1] (localize.icp)", "part.ply:4", "not a list"}),
      runLocalize("localize_mesh_10km_at_sample_spacing", "part.stl", binaryStl(cubeTimes(1e4)),
                  {"stages[1] (localize.icp)", "sample_spacing", "part.stl", "surface samples"}),
      runLocalize("localize_fill_openings_out_of_range", "part.ply",
                  v3 + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n",
                  {"stages[1] (localize.icp)", "part.ply:13", "out of range"},
                  "    fill_openings: true\n"),
      // render --model (and --fill-openings, which crashed on out-of-range indices).
      renderModel("ply_out_of_range_fill_openings", "part.ply",
                  v3 + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
                  {"part.ply:13", "vertex index 3 is out of range"}, " --fill-openings"),
      renderModel("stl_truncated", "part.stl", binaryStl(cubeTriangles()).substr(0, 600),
                  {"part.stl", "but the file has 600"}),
      renderModel("obj_negative_too_far", "part.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n",
                  {"part.obj:4", "points back 4 but only 3"}),
      renderModel("degenerate", "part.ply", v3 + "end_header\n0 0 0\n0 0 0\n0 0 0\n3 0 1 2\n",
                  {"part.ply", "degenerate"}),
      renderModel("10km_at_model_spacing", "part.stl", binaryStl(cubeTimes(1e4)),
                  {"--model-spacing", "part.stl", "surface samples"}),
      renderModel("claims_4e9_vertices_fill_openings", "part.ply", claims4e9VerticesPly(),
                  {"part.ply:3", "4000000000"}, " --fill-openings"),
      // A robot's collision meshes: the URDF's, and ROBOT.yaml's tool mesh.
      checkRobot("urdf_mesh_ply_list_x", "wrist.ply", listXPly(), {"wrist.ply", "not a list"}),
      checkRobot("urdf_mesh_stl_truncated", "wrist.stl", binaryStl(cubeTriangles()).substr(0, 100),
                 {"wrist.stl", "84 + 50 x 12"}),
      checkRobot("urdf_mesh_collada", "wrist.dae", "<COLLADA/>", {"wrist.dae", "OBJ (.obj)"}),
      checkRobot("urdf_mesh_flat", "wrist.stl", flatStl(), {"wrist.stl", "encloses no volume"}),
      checkRobot("urdf_mesh_obj_out_of_range", "wrist.obj", obj_out_of_range, {"wrist.obj:4"}),
      checkRobot("tool_mesh_ply_4e9_vertices", "torch.ply", claims4e9VerticesPly(),
                 {"torch.ply", "4000000000"}, true),
      {"render_robot_urdf_mesh_degenerate",
       [&] {
         auto files = robotWithMesh("wrist.stl",
                                    binaryStl({{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0),
                                                Eigen::Vector3d(0, 0, 1)}}));
         files["scan.ply"] = scanPly();
         return files;
       }(),
       "render scan.ply --robot robot.yaml --joints 0,0,0,0,90,0 -o out.png",
       {"wrist.stl", "degenerate"}},
      // The simulator's scene meshes.
      simulateScene("mesh_stl_ascii_garbage", "box.stl", stl_garbage, {"box.stl:4"}),
      simulateScene("mesh_ply_4e9_vertices", "box.ply", claims4e9VerticesPly(),
                    {"box.ply", "4000000000"}),
      simulateScene("mesh_collada", "box.dae", "<COLLADA/>", {"box.dae", "not '.dae'"}),
      simulateScene("mesh_binary_ply_big_endian_truncated", "box.ply",
                    [&] {
                      PlyLayout l;
                      l.format = "binary_big_endian";
                      const std::string whole = cubePly(l);
                      return whole.substr(0, whole.size() - 3);
                    }(),
                    {"box.ply", "truncated"}),
  };
}

}  // namespace cellmap::test
