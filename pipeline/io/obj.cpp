#include "pipeline/io/obj.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/io/text_scan.hpp"

namespace cellmap::io {

namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isBlank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !isBlank(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool oneOf(std::string_view word, std::initializer_list<const char*> names) {
  return std::any_of(names.begin(), names.end(), [&](const char* n) { return word == n; });
}

/// The largest positive reference into the v, vt or vn list beyond what was defined when it
/// was made (a positive index may point forward), checked at the end against the list's length.
struct Reference {
  std::int64_t index = 0;  ///< 1-based
  int line = 0;
};

}  // namespace

Mesh parseObj(std::string_view bytes, const std::string& file) {
  Mesh mesh;
  std::size_t texture_coordinates = 0, normals = 0;
  Reference forward[3];  // v, vt, vn
  std::vector<int> polygon;
  std::string joined;  // a line continued with backslashes
  std::size_t pos = 0;
  int line = 0;
  const auto fail = [&](int at, const std::string& message) {
    return InputError(message, Location{file, at, {}});
  };
  while (pos < bytes.size()) {
    // One logical line: physical lines joined where one ends in a backslash.
    const int first_line = line + 1;
    std::string_view text;
    joined.clear();
    bool continued = false;
    for (;;) {
      const std::size_t nl = std::min(bytes.find('\n', pos), bytes.size());
      std::string_view physical = bytes.substr(pos, nl - pos);
      pos = nl + 1;
      ++line;
      if (!physical.empty() && physical.back() == '\r') physical.remove_suffix(1);
      const bool more = !physical.empty() && physical.back() == '\\' && pos < bytes.size();
      if (more) physical.remove_suffix(1);
      if (!more && !continued) {
        text = physical;
        break;
      }
      joined.append(physical).push_back(' ');
      continued = true;
      if (!more) {
        text = joined;
        break;
      }
    }
    if (const std::size_t hash = text.find('#'); hash != std::string_view::npos)
      text = text.substr(0, hash);
    const std::vector<std::string_view> w = words(text);
    if (w.empty()) continue;
    const std::string_view keyword = w[0];
    const auto numbers = [&](std::size_t at_least, std::size_t at_most, const char* what) {
      if (w.size() - 1 < at_least || w.size() - 1 > at_most)
        throw fail(first_line, std::string(keyword) + " needs " + std::to_string(at_least) +
                                   (at_most > at_least ? " to " + std::to_string(at_most) : "") +
                                   " numbers (" + what + "), got " + std::to_string(w.size() - 1));
      for (std::size_t i = 1; i < w.size(); ++i)
        if (!parseNumber(w[i]))
          throw fail(first_line, std::string(keyword) + ": expected a number, got " + quoted(w[i]));
    };
    if (keyword == "v") {
      numbers(3, 7, "x y z, and a weight or a colour");
      const Eigen::Vector3d p(*parseNumber(w[1]), *parseNumber(w[2]), *parseNumber(w[3]));
      if (!p.allFinite()) throw fail(first_line, "a vertex coordinate is not finite");
      if (mesh.vertices.size() >= kMaxVertices)
        throw fail(first_line,
                   "more than the " + std::to_string(kMaxVertices) + " vertices cellmap reads");
      mesh.vertices.push_back(p);
    } else if (keyword == "vt") {
      numbers(1, 3, "u [v [w]]");
      ++texture_coordinates;
    } else if (keyword == "vn") {
      numbers(3, 3, "x y z");
      ++normals;
    } else if (keyword == "vp") {
      numbers(1, 3, "u [v [w]]");
    } else if (keyword == "f") {
      if (w.size() < 4)
        throw fail(first_line,
                   "a face needs at least 3 vertices, got " + std::to_string(w.size() - 1));
      polygon.clear();
      for (std::size_t i = 1; i < w.size(); ++i) {
        // v, v/vt, v//vn or v/vt/vn
        std::string_view part[3];
        std::size_t parts = 0;
        std::string_view rest = w[i];
        for (;;) {
          const std::size_t slash = rest.find('/');
          if (parts == 3) throw fail(first_line, "bad vertex reference " + quoted(w[i]));
          part[parts++] = rest.substr(0, slash);
          if (slash == std::string_view::npos) break;
          rest.remove_prefix(slash + 1);
        }
        const std::size_t defined[3] = {mesh.vertices.size(), texture_coordinates, normals};
        std::int64_t resolved[3] = {0, 0, 0};
        for (std::size_t k = 0; k < parts; ++k) {
          if (k > 0 && part[k].empty()) continue;  // v//vn, or a trailing slash
          const auto index = parseInteger(part[k]);
          if (!index || *index == 0)
            throw fail(first_line,
                       "bad vertex reference " + quoted(w[i]) +
                           ": expected v, v/vt, v//vn or v/vt/vn with indices from 1 (or negative, "
                           "counted back)");
          std::int64_t r = *index;
          const auto n = static_cast<std::int64_t>(defined[k]);
          if (r < 0) {
            if (-r > n)
              throw fail(first_line, "vertex reference " + quoted(w[i]) + " points back " +
                                         std::to_string(-r) + " but only " + std::to_string(n) +
                                         " are defined before it");
            r = n + 1 + r;
          } else if (r > n) {
            if (r > static_cast<std::int64_t>(kMaxVertices))
              throw fail(first_line, "vertex reference " + quoted(w[i]) + " is out of range");
            if (r > forward[k].index) forward[k] = {r, first_line};
          }
          resolved[k] = r;
        }
        polygon.push_back(static_cast<int>(resolved[0] - 1));
      }
      for (std::size_t j = 2; j < polygon.size(); ++j) {
        if (mesh.triangles.size() >= kMaxTriangles)
          throw fail(first_line,
                     "more than the " + std::to_string(kMaxTriangles) + " triangles cellmap reads");
        mesh.triangles.emplace_back(polygon[0], polygon[j - 1], polygon[j]);
      }
    } else if (oneOf(keyword, {"l", "p", "o", "g", "s", "mg", "usemtl", "mtllib", "maplib",
                               "usemap", "lod", "bevel", "c_interp", "d_interp", "shadow_obj",
                               "trace_obj", "ctech", "stech"})) {
      continue;  // lines, points, grouping and display: nothing a triangle mesh needs
    } else if (oneOf(keyword, {"cstype", "deg", "bmat", "step", "curv", "curv2", "surf", "parm",
                               "trim", "hole", "scrv", "sp", "end", "con"})) {
      throw fail(first_line, "free-form geometry (" + std::string(keyword) +
                                 ") is not read: export the part as triangles or polygons");
    } else {
      throw fail(first_line, "unknown statement " + quoted(keyword) +
                                 "; expected v, vt, vn, vp, f, l, p, o, g, s, usemtl, mtllib");
    }
  }
  const std::size_t lengths[3] = {mesh.vertices.size(), texture_coordinates, normals};
  const char* const names[3] = {"vertex", "texture coordinate", "normal"};
  for (int k = 0; k < 3; ++k)
    if (forward[k].index > static_cast<std::int64_t>(lengths[k]))
      throw fail(forward[k].line, std::string(names[k]) + " " + std::to_string(forward[k].index) +
                                      " is referenced, but the file defines " +
                                      std::to_string(lengths[k]));
  return mesh;
}

}  // namespace cellmap::io
