// PLY point clouds through every command that reads a scan as one — `render SCAN.ply` and
// `localize SCAN.ply MESH` — all through readPointFile's .ply branch, cellmap's own PLY reader
// (io::readPlyCloud). PCL's PLY reader aborted on some of these (issue 13, class 3) and sized
// its buffers from a declared count (class 5).
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/mesh_inputs.hpp"

namespace cellmap::test {
namespace {

using namespace mesh_inputs;

/// A scan (bytes `scan`) as `render SCAN.ply`.
BadInput renderScan(std::string name, std::string scan, std::vector<std::string> expect) {
  return {"render_" + std::move(name),
          {{"scan.ply", std::move(scan)}},
          "render scan.ply -o out.png",
          std::move(expect)};
}

/// A scan as `localize SCAN.ply MESH`, with the shipped box as the mesh.
BadInput localizeScan(std::string name, std::string scan, std::vector<std::string> expect) {
  return {"localize_" + std::move(name),
          {{"scan.ply", std::move(scan)}, {"start.yaml", kPose}},
          "localize scan.ply {src}/datasets/box_on_pallet/part/part.stl --initial start.yaml -o "
          "pose.yaml",
          std::move(expect)};
}

/// The head of a cloud with sensor origins (lines 1-9, end_header included).
std::string withOrigins(std::size_t n) {
  return plyHead(n) + "property float vp_x\nproperty float vp_y\nproperty float vp_z\nend_header\n";
}

}  // namespace

CELLMAP_BAD_INPUTS(ply_cloud) {
  const std::string head = plyHead() + "end_header\n";  // the values start on line 8
  PlyLayout big_endian;
  big_endian.format = "binary_big_endian";
  const std::string be = cubePly(big_endian);
  return {
      renderScan("list_x_aborts_pcl", listXPly(), {"scan.ply:4", "must be a scalar, not a list"}),
      renderScan("claims_4e9_vertices", claims4e9VerticesPly(),
                 {"scan.ply:3", "declares 4000000000 vertices, more than the 33554432"}),
      renderScan("a_million_vertices_in_36_bytes",
                 "ply\nformat binary_little_endian 1.0\nelement vertex 1000000\nproperty float x\n"
                 "property float y\nproperty float z\nend_header\n" +
                     std::string(36, '\0'),
                 {"scan.ply:3", "the 36 bytes after the header hold at most 3"}),
      renderScan("infinite_coordinate", head + "0 0 0\ninf 0 0\n0 1 0\n",
                 {"scan.ply", "point 1 has an infinite coordinate"}),
      renderScan("every_point_nan", head + "nan 0 0\nnan nan nan\n0 nan 0\n",
                 {"scan.ply", "holds no finite point"}),
      renderScan("truncated_binary", truncatedBinaryPly(), {"scan.ply", "hold at most"}),
      renderScan("ascii_garbage", head + "0 0 0\n1 0 0\n0 one 0\n",
                 {"scan.ply:10", "expected a number, got 'one'"}),
      renderScan("ascii_too_few_values", head + "0 0 0\n1 0 0\n0 1\n",
                 {"scan.ply:3", "declares 3 vertex records", "hold at most 2"}),
      renderScan("ascii_last_value_missing", head + "0 0 0\n1 0 0\n0 1 \n\n\n\n",
                 {"scan.ply", "vertex 2: the file ends before property z (truncated)"}),
      renderScan("empty", "", {"scan.ply", "is empty"}),
      renderScan("trailing_values", head + "0 0 0\n1 0 0\n0 1 0\n5\n",
                 {"scan.ply:11", "after the last element"}),
      renderScan("origin_not_finite", withOrigins(2) + "0 0 0 0 0 1\n1 0 0 nan 0 1\n",
                 {"scan.ply", "point 1 has a non-finite sensor origin"}),
      renderScan("unknown_format", "ply\nformat binary_middle_endian 1.0\nend_header\n",
                 {"scan.ply:2", "binary_middle_endian"}),
      renderScan("no_header_end", plyHead(), {"scan.ply", "no end_header"}),
      renderScan("not_ply", "PLY is what this file is not\n", {"scan.ply:1", "not a PLY file"}),
      renderScan("no_z",
                 "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                 "property float y\nend_header\n0 0\n",
                 {"scan.ply:3", "no property z"}),
      renderScan("big_endian_cut", be.substr(0, be.size() - 5), {"scan.ply", "truncated"}),
      localizeScan("list_x_aborts_pcl", listXPly(), {"scan.ply:4", "not a list"}),
      localizeScan("claims_4e9_vertices", claims4e9VerticesPly(), {"scan.ply:3", "4000000000"}),
      localizeScan("infinite_coordinate", head + "0 0 0\n-inf 0 0\n0 1 0\n",
                   {"scan.ply", "infinite"}),
      localizeScan("no_vertex_element", "ply\nformat ascii 1.0\nelement face 0\nend_header\n",
                   {"scan.ply", "has no element vertex"}),
      localizeScan("uchar_count_300",
                   "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                   "property float z\nproperty list uchar float extra\nend_header\n0 0 0 300 1\n",
                   {"scan.ply:9", "expected an integer of type uchar, got '300'"}),
  };
}

}  // namespace cellmap::test
