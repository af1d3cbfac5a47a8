#include "pipeline/io/stl.hpp"

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "pipeline/core/error.hpp"
#include "pipeline/io/text_scan.hpp"

namespace cellmap::io {

namespace {

constexpr std::size_t kHeader = 84;  // 80 bytes of header, a uint32 count
constexpr std::size_t kRecord = 50;  // normal, three vertices (12 floats), a uint16

float littleEndianFloat(const char* p) {
  unsigned char b[4];
  std::memcpy(b, p, 4);
  if (__BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__) {
    std::swap(b[0], b[3]);
    std::swap(b[1], b[2]);
  }
  float v;
  std::memcpy(&v, b, 4);
  return v;
}

std::uint32_t declaredCount(std::string_view bytes) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + 80);
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
         static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
}

bool binarySizeMatches(std::string_view bytes) {
  return bytes.size() >= kHeader &&
         std::uint64_t{bytes.size()} == kHeader + kRecord * std::uint64_t{declaredCount(bytes)};
}

/// Text, as an ASCII STL is: no control bytes but whitespace.
bool looksLikeText(std::string_view bytes) {
  for (const char ch : bytes) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 && c != '\n' && c != '\r' && c != '\t' && c != '\f' && c != '\v') return false;
  }
  return true;
}

bool startsWithSolid(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size() &&
         (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\r' || bytes[i] == '\n'))
    ++i;
  return equalsIgnoreCase(bytes.substr(i, 5), "solid");
}

Mesh parseBinary(std::string_view bytes, const std::string& file) {
  const std::uint32_t n = declaredCount(bytes);
  if (std::uint64_t{n} * 3 > kMaxVertices)
    throw InputError("holds " + std::to_string(n) + " triangles, more than the " +
                         std::to_string(kMaxVertices / 3) + " of an STL cellmap reads",
                     Location{file, {}, {}});
  Mesh mesh;
  mesh.vertices.reserve(std::size_t{n} * 3);  // the size matched: the file holds them
  mesh.triangles.reserve(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* record = bytes.data() + kHeader + std::size_t{t} * kRecord;
    const int base = static_cast<int>(mesh.vertices.size());
    for (int k = 0; k < 3; ++k) {
      const char* p = record + 12 + 12 * k;
      const Eigen::Vector3d v(littleEndianFloat(p), littleEndianFloat(p + 4),
                              littleEndianFloat(p + 8));
      if (!v.allFinite())
        throw InputError("triangle " + std::to_string(t) + " has a vertex that is not finite",
                         Location{file, {}, {}});
      mesh.vertices.push_back(v);
    }
    mesh.triangles.emplace_back(base, base + 1, base + 2);
  }
  return mesh;
}

Mesh parseAscii(std::string_view bytes, const std::string& file) {
  Mesh mesh;
  TextCursor in(bytes, file);
  std::vector<Eigen::Vector3d> loop;
  while (!in.atEnd()) {
    in.expect("solid");
    (void)in.restOfLine();  // the solid's name
    for (;;) {
      const std::string_view word = in.next();
      if (equalsIgnoreCase(word, "endsolid")) {
        (void)in.restOfLine();
        break;
      }
      if (!equalsIgnoreCase(word, "facet"))
        throw in.error("expected 'facet' or 'endsolid', got " +
                       (word.empty() ? std::string("the end of the file") : quoted(word)));
      in.expect("normal");
      for (int k = 0; k < 3; ++k) (void)in.number("a facet normal's coordinate");
      in.expect("outer");
      in.expect("loop");
      loop.clear();
      for (;;) {
        const std::string_view v = in.next();
        if (equalsIgnoreCase(v, "endloop")) break;
        if (!equalsIgnoreCase(v, "vertex"))
          throw in.error("expected 'vertex' or 'endloop', got " +
                         (v.empty() ? std::string("the end of the file") : quoted(v)));
        // STL's coordinates are float: ASCII ones are rounded to float, as the binary encoding
        // of the same mesh holds them.
        Eigen::Vector3d p;
        for (int k = 0; k < 3; ++k) {
          const double v = in.number("a vertex coordinate");
          if (!std::isfinite(v)) throw in.error("a vertex coordinate is not finite");
          if (std::abs(v) > FLT_MAX) throw in.error("a vertex coordinate is beyond float's range");
          p[k] = static_cast<double>(static_cast<float>(v));
        }
        if (3 * loop.size() >= kMaxVertices)
          throw in.error("a facet's loop of more than " + std::to_string(kMaxVertices / 3) +
                         " vertices");
        loop.push_back(p);
      }
      if (loop.size() < 3)
        throw in.error("a facet's loop has " + std::to_string(loop.size()) +
                       " vertices; a triangle needs 3");
      in.expect("endfacet");
      if (mesh.vertices.size() + 3 * (loop.size() - 2) > kMaxVertices)
        throw in.error("more than the " + std::to_string(kMaxVertices) + " vertices cellmap reads");
      // A loop of more than three corners, fanned from its first.
      for (std::size_t k = 2; k < loop.size(); ++k) {
        for (const Eigen::Vector3d& p : {loop[0], loop[k - 1], loop[k]}) mesh.vertices.push_back(p);
        const int last = static_cast<int>(mesh.vertices.size());
        mesh.triangles.emplace_back(last - 3, last - 2, last - 1);
      }
    }
  }
  return mesh;
}

}  // namespace

Mesh parseStl(std::string_view bytes, const std::string& file) {
  const Location at{file, {}, {}};
  if (bytes.empty()) throw InputError("is empty: expected an STL file", at);
  if (binarySizeMatches(bytes)) return parseBinary(bytes, file);
  if (startsWithSolid(bytes) && looksLikeText(bytes)) return parseAscii(bytes, file);
  if (bytes.size() < kHeader)
    throw InputError("is " + std::to_string(bytes.size()) +
                         " bytes: too short for a binary STL (an 84-byte header and count) and "
                         "not an ASCII STL (which starts with 'solid')",
                     at);
  const std::uint64_t n = declaredCount(bytes);
  throw InputError("a binary STL of " + std::to_string(n) +
                       " triangles (the count at byte 80) is 84 + 50 x " + std::to_string(n) +
                       " = " + std::to_string(kHeader + kRecord * n) + " bytes, but the file has " +
                       std::to_string(bytes.size()) + " (truncated, or not an STL)",
                   at);
}

}  // namespace cellmap::io
