#pragma once
/// Small mesh files for the reader tests, written byte by byte: PLY in every encoding with chosen
/// property types, binary and ASCII STL, OBJ.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

namespace cellmap::test {

/// The unit cube [0, 1]^3: 8 corners (bit 0 x, bit 1 y, bit 2 z) and its 6 faces as quads,
/// counter-clockwise seen from outside.
inline std::vector<Eigen::Vector3d> cubeCorners() {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i) v.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  return v;
}
inline std::vector<std::array<int, 4>> cubeQuads() {
  return {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
}

/// How a test PLY is laid out.
struct PlyLayout {
  std::string format = "ascii";  ///< ascii, binary_little_endian, binary_big_endian
  std::string coordinate = "float";
  std::string count = "uchar";
  std::string index = "int";
  bool colours_before_list = false;  ///< uchar red green blue alpha before the list
  bool quads = true;                 ///< faces as quads, or as two triangles each
  bool with_normals = true;          ///< nx ny nz float after x y z
};

/// One value of a PLY type, in the layout's encoding.
inline void plyValue(std::string& out, const std::string& format, const std::string& type,
                     double value) {
  if (format == "ascii") {
    std::ostringstream s;
    s.precision(17);
    s << value << ' ';
    out += s.str();
    return;
  }
  unsigned char b[8];
  std::size_t n = 0;
  const auto put = [&](auto v) {
    n = sizeof v;
    std::memcpy(b, &v, n);
  };
  if (type == "char" || type == "int8") put(static_cast<std::int8_t>(value));
  if (type == "uchar" || type == "uint8") put(static_cast<std::uint8_t>(value));
  if (type == "short" || type == "int16") put(static_cast<std::int16_t>(value));
  if (type == "ushort" || type == "uint16") put(static_cast<std::uint16_t>(value));
  if (type == "int" || type == "int32") put(static_cast<std::int32_t>(value));
  if (type == "uint" || type == "uint32") put(static_cast<std::uint32_t>(value));
  if (type == "float" || type == "float32") put(static_cast<float>(value));
  if (type == "double" || type == "float64") put(value);
  if (format == "binary_big_endian")
    for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
  out.append(reinterpret_cast<const char*>(b), n);
}

/// The unit cube (times `size`) as a PLY of the given layout.
inline std::string cubePly(const PlyLayout& l, double size = 1.0) {
  const auto corners = cubeCorners();
  std::vector<std::vector<int>> faces;
  for (const auto& q : cubeQuads()) {
    if (l.quads) {
      faces.push_back({q[0], q[1], q[2], q[3]});
    } else {
      faces.push_back({q[0], q[1], q[2]});
      faces.push_back({q[0], q[2], q[3]});
    }
  }
  std::string out = "ply\nformat " + l.format + " 1.0\ncomment a test cube\nelement vertex 8\n";
  for (const char* c : {"x", "y", "z"}) out += "property " + l.coordinate + " " + c + "\n";
  if (l.with_normals)
    for (const char* c : {"nx", "ny", "nz"}) out += std::string("property float ") + c + "\n";
  out += "element face " + std::to_string(faces.size()) + "\n";
  if (l.colours_before_list)
    for (const char* c : {"red", "green", "blue", "alpha"})
      out += std::string("property uchar ") + c + "\n";
  out += "property list " + l.count + " " + l.index + " vertex_indices\nend_header\n";
  const bool ascii = l.format == "ascii";
  for (const auto& v : corners) {
    for (int k = 0; k < 3; ++k) plyValue(out, l.format, l.coordinate, size * v[k]);
    if (l.with_normals)
      for (int k = 0; k < 3; ++k) plyValue(out, l.format, "float", 0.5);
    if (ascii) out += "\n";
  }
  for (const auto& f : faces) {
    if (l.colours_before_list)
      for (int k = 0; k < 4; ++k) plyValue(out, l.format, "uchar", 200);
    plyValue(out, l.format, l.count, static_cast<double>(f.size()));
    for (int i : f) plyValue(out, l.format, l.index, i);
    if (ascii) out += "\n";
  }
  return out;
}

/// A binary STL of the triangles (each three corners), with `header` at its start.
inline std::string binaryStl(const std::vector<std::array<Eigen::Vector3d, 3>>& triangles,
                             const std::string& header = "binary test mesh") {
  std::string out(80, '\0');
  out.replace(0, header.size(), header);
  const auto n = static_cast<std::uint32_t>(triangles.size());
  out.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const float zero = 0.0f;
      out.append(reinterpret_cast<const char*>(&zero), 4);
    }
    for (const auto& v : t)
      for (int k = 0; k < 3; ++k) {
        const auto f = static_cast<float>(v[k]);
        out.append(reinterpret_cast<const char*>(&f), 4);
      }
    out.append(2, '\0');
  }
  return out;
}

/// An ASCII STL of the triangles.
inline std::string asciiStl(const std::vector<std::array<Eigen::Vector3d, 3>>& triangles,
                            const std::string& name = "test") {
  std::ostringstream s;
  s.precision(9);
  s << "solid " << name << "\n";
  for (const auto& t : triangles) {
    s << "  facet normal 0 0 0\n    outer loop\n";
    for (const auto& v : t) s << "      vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
    s << "    endloop\n  endfacet\n";
  }
  s << "endsolid " << name << "\n";
  return s.str();
}

/// The cube's 12 triangles with their corners.
inline std::vector<std::array<Eigen::Vector3d, 3>> cubeTriangles() {
  const auto c = cubeCorners();
  std::vector<std::array<Eigen::Vector3d, 3>> out;
  for (const auto& q : cubeQuads()) {
    out.push_back({c[q[0]], c[q[1]], c[q[2]]});
    out.push_back({c[q[0]], c[q[2]], c[q[3]]});
  }
  return out;
}

}  // namespace cellmap::test
