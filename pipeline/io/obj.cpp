#include "pipeline/io/obj.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/io/text_scan.hpp"

namespace cellmap::io {

namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

/// The words of a line, one at a time: a line of any length is never split into a list.
class Words {
 public:
  explicit Words(std::string_view line) : line_(line) {}
  /// The next word, empty at the end.
  std::string_view next() {
    while (i_ < line_.size() && isBlank(line_[i_])) ++i_;
    const std::size_t start = i_;
    while (i_ < line_.size() && !isBlank(line_[i_])) ++i_;
    return line_.substr(start, i_ - start);
  }

 private:
  std::string_view line_;
  std::size_t i_ = 0;
};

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
  std::string joined;    // a line continued with backslashes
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
    Words w(text);
    const std::string_view keyword = w.next();
    if (keyword.empty()) continue;
    // The numbers after the keyword, at_least to at_most of them; the first three returned.
    const auto numbers = [&](std::size_t at_least, std::size_t at_most, const char* what) {
      std::array<double, 3> first{};
      std::size_t n = 0;
      for (std::string_view word = w.next(); !word.empty(); word = w.next()) {
        if (++n > at_most) break;
        const auto value = parseNumber(word);
        if (!value)
          throw fail(first_line, std::string(keyword) + ": expected a number, got " + quoted(word));
        if (n <= 3) first[n - 1] = *value;
      }
      if (n < at_least || n > at_most)
        throw fail(first_line, std::string(keyword) + " needs " + std::to_string(at_least) +
                                   (at_most > at_least ? " to " + std::to_string(at_most) : "") +
                                   " numbers (" + what + "), got " +
                                   (n > at_most ? "more" : std::to_string(n)));
      return first;
    };
    if (keyword == "v") {
      const auto xyz = numbers(3, 7, "x y z, and a weight or a colour");
      const Eigen::Vector3d p(xyz[0], xyz[1], xyz[2]);
      if (!p.allFinite()) throw fail(first_line, "a vertex coordinate is not finite");
      if (mesh.vertices.size() >= kMaxVertices)
        throw fail(first_line,
                   "more than the " + std::to_string(kMaxVertices) + " vertices cellmap reads");
      mesh.vertices.push_back(p);
    } else if (keyword == "vt") {
      (void)numbers(1, 3, "u [v [w]]");
      ++texture_coordinates;
    } else if (keyword == "vn") {
      (void)numbers(3, 3, "x y z");
      ++normals;
    } else if (keyword == "vp") {
      (void)numbers(1, 3, "u [v [w]]");
    } else if (keyword == "f") {
      // Fanned from the first corner as the references come: nothing is held but the first and
      // the previous corner.
      std::size_t corners = 0;
      int first = 0, previous = 0;
      for (std::string_view ref = w.next(); !ref.empty(); ref = w.next()) {
        // v, v/vt, v//vn or v/vt/vn
        std::string_view part[3];
        std::size_t parts = 0;
        std::string_view rest = ref;
        for (;;) {
          const std::size_t slash = rest.find('/');
          if (parts == 3) throw fail(first_line, "bad vertex reference " + quoted(ref));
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
                       "bad vertex reference " + quoted(ref) +
                           ": expected v, v/vt, v//vn or v/vt/vn with indices from 1 (or negative, "
                           "counted back)");
          std::int64_t r = *index;
          const auto n = static_cast<std::int64_t>(defined[k]);
          if (r < 0) {
            if (-r > n)
              throw fail(first_line, "vertex reference " + quoted(ref) + " points back " +
                                         std::to_string(-r) + " but only " + std::to_string(n) +
                                         " are defined before it");
            r = n + 1 + r;
          } else if (r > n) {
            if (r > static_cast<std::int64_t>(kMaxVertices))
              throw fail(first_line, "vertex reference " + quoted(ref) + " is out of range");
            if (r > forward[k].index) forward[k] = {r, first_line};
          }
          resolved[k] = r;
        }
        const int corner = static_cast<int>(resolved[0] - 1);
        if (corners >= 2) {
          if (mesh.triangles.size() >= kMaxTriangles)
            throw fail(first_line, "more than the " + std::to_string(kMaxTriangles) +
                                       " triangles cellmap reads");
          mesh.triangles.emplace_back(first, previous, corner);
        }
        if (corners == 0) first = corner;
        previous = corner;
        ++corners;
      }
      if (corners < 3)
        throw fail(first_line, "a face needs at least 3 vertices, got " + std::to_string(corners));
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
