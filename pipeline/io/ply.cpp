#include "pipeline/io/ply.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>

#include "pipeline/core/error.hpp"
#include "pipeline/io/file_bytes.hpp"
#include "pipeline/io/text_scan.hpp"

namespace cellmap::io {

namespace {

enum class Format { Ascii, BinaryLittleEndian, BinaryBigEndian };
enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

struct TypeInfo {
  const char* name;   ///< PLY's name
  const char* alias;  ///< the sized name some writers use
  std::size_t size;   ///< bytes in binary
  bool integer;
  double min, max;
};

constexpr TypeInfo kTypes[] = {
    {"char", "int8", 1, true, -128.0, 127.0},
    {"uchar", "uint8", 1, true, 0.0, 255.0},
    {"short", "int16", 2, true, -32768.0, 32767.0},
    {"ushort", "uint16", 2, true, 0.0, 65535.0},
    {"int", "int32", 4, true, -2147483648.0, 2147483647.0},
    {"uint", "uint32", 4, true, 0.0, 4294967295.0},
    {"float", "float32", 4, false, -FLT_MAX, FLT_MAX},
    {"double", "float64", 8, false, -DBL_MAX, DBL_MAX},
};

const TypeInfo& info(Type t) { return kTypes[static_cast<int>(t)]; }

std::optional<Type> typeNamed(std::string_view name) {
  for (int i = 0; i < 8; ++i)
    if (name == kTypes[i].name || name == kTypes[i].alias) return static_cast<Type>(i);
  return std::nullopt;
}

struct Property {
  std::string name;
  Type type = Type::Float32;  ///< a scalar's type, or a list's item type
  bool list = false;
  Type count_type = Type::UInt8;  ///< a list's count
  int line = 0;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
  int line = 0;
};

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  std::size_t body = 0;  ///< offset of the first byte after end_header's line
  int body_line = 1;     ///< the line the body starts on (ascii)
};

std::vector<std::string_view> splitWords(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

std::string typeNames() {
  std::string out;
  for (const TypeInfo& t : kTypes) out += std::string(out.empty() ? "" : ", ") + t.name;
  return out;
}

Header parseHeader(std::string_view bytes, const std::string& file) {
  if (bytes.empty()) throw InputError("is empty: expected a PLY file", Location{file, {}, {}});
  Header h;
  std::size_t pos = 0;
  int line = 0;
  bool have_format = false;
  const auto fail = [&](const std::string& message) {
    return InputError(message, Location{file, line, {}});
  };
  for (;;) {
    const std::size_t nl = bytes.find('\n', pos);
    if (nl == std::string_view::npos) {
      if (line == 0) throw fail("not a PLY file: it does not start with a line 'ply'");
      throw InputError("the PLY header has no end_header line", Location{file, {}, {}});
    }
    std::string_view text = bytes.substr(pos, nl - pos);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    pos = nl + 1;
    ++line;
    if (line == 1) {
      if (text != "ply") throw fail("not a PLY file: it does not start with a line 'ply'");
      continue;
    }
    // A header is text: a control byte means a binary body without its end_header line, or no
    // PLY at all (and would garble the names messages give).
    if (std::any_of(text.begin(), text.end(), [](char c) {
          const auto u = static_cast<unsigned char>(c);
          return (u < 0x20 && c != '\t') || u == 0x7f;
        }))
      throw fail("the header holds a byte that is not text (before end_header)");
    const std::vector<std::string_view> w = splitWords(text);
    if (w.empty()) continue;
    const std::string_view keyword = w[0];
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      if (have_format) throw fail("a second format line");
      if (w.size() != 3)
        throw fail("expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      if (w[1] == "ascii")
        h.format = Format::Ascii;
      else if (w[1] == "binary_little_endian")
        h.format = Format::BinaryLittleEndian;
      else if (w[1] == "binary_big_endian")
        h.format = Format::BinaryBigEndian;
      else
        throw fail("expected the format ascii, binary_little_endian or binary_big_endian, got " +
                   quoted(w[1]));
      if (w[2] != "1.0") throw fail("expected PLY version 1.0, got " + quoted(w[2]));
      have_format = true;
    } else if (keyword == "element") {
      if (w.size() != 3) throw fail("expected 'element NAME COUNT'");
      const auto count = parseInteger(w[2]);
      if (!count || *count < 0)
        throw fail("expected a count of element " + std::string(w[1]) + ", got " + quoted(w[2]));
      for (const Element& e : h.elements)
        if (e.name == w[1]) throw fail("element " + e.name + " is declared twice");
      h.elements.push_back({std::string(w[1]), static_cast<std::uint64_t>(*count), {}, line});
    } else if (keyword == "property") {
      if (h.elements.empty()) throw fail("a property before any element");
      Element& e = h.elements.back();
      Property p;
      p.line = line;
      if (w.size() >= 2 && w[1] == "list") {
        if (w.size() != 5) throw fail("expected 'property list COUNT_TYPE ITEM_TYPE NAME'");
        const auto count_type = typeNamed(w[2]);
        const auto item_type = typeNamed(w[3]);
        if (!count_type || !item_type)
          throw fail("unknown type " + quoted(count_type ? w[3] : w[2]) + "; the types are " +
                     typeNames());
        if (!info(*count_type).integer)
          throw fail("the count of list " + std::string(w[4]) + " must be an integer type, not " +
                     std::string(w[2]));
        p.list = true;
        p.count_type = *count_type;
        p.type = *item_type;
        p.name = std::string(w[4]);
      } else {
        if (w.size() != 3) throw fail("expected 'property TYPE NAME' or 'property list ...'");
        const auto type = typeNamed(w[1]);
        if (!type) throw fail("unknown type " + quoted(w[1]) + "; the types are " + typeNames());
        p.type = *type;
        p.name = std::string(w[2]);
      }
      for (const Property& q : e.properties)
        if (q.name == p.name)
          throw fail("property " + p.name + " of element " + e.name + " is declared twice");
      e.properties.push_back(std::move(p));
    } else if (keyword == "end_header") {
      if (w.size() != 1) throw fail("expected 'end_header' alone on its line");
      break;
    } else {
      throw fail("unknown header line " + quoted(text) +
                 "; expected format, element, property, comment, obj_info or end_header");
    }
  }
  if (!have_format) throw InputError("the PLY header has no format line", Location{file, {}, {}});
  h.body = pos;
  h.body_line = line + 1;
  return h;
}

/// Every declared count against the bytes after the header, before anything is read or
/// allocated: a binary record needs its scalars' bytes and its lists' counts, an ascii one two
/// bytes a value (a digit and a separator).
void checkCounts(const Header& h, std::size_t body_bytes, const std::string& file) {
  const bool ascii = h.format == Format::Ascii;
  const std::uint64_t limit = std::uint64_t{body_bytes} + (ascii ? 1 : 0);
  std::uint64_t need = 0;
  for (const Element& e : h.elements) {
    std::uint64_t record = 0;
    for (const Property& p : e.properties)
      record += ascii ? 2 : info(p.list ? p.count_type : p.type).size;
    if (e.name == "vertex" && e.count > kMaxVertices)
      throw InputError("declares " + std::to_string(e.count) + " vertices, more than the " +
                           std::to_string(kMaxVertices) + " cellmap reads",
                       Location{file, e.line, {}});
    if (e.count == 0 || record == 0) continue;
    if (e.count > (limit - need) / record)
      throw InputError("declares " + std::to_string(e.count) + " " + e.name +
                           " records of at least " + std::to_string(record) + " bytes each (" +
                           (ascii ? "ascii" : "binary") + "), but the " +
                           std::to_string(body_bytes) + " bytes after the header hold at most " +
                           std::to_string((limit - need) / record),
                       Location{file, e.line, {}});
    need += e.count * record;
  }
}

/// The body, value by value, in either encoding.
class Body {
 public:
  Body(std::string_view bytes, const Header& h, const std::string& file)
      : ascii_(h.format == Format::Ascii),
        swap_((h.format == Format::BinaryBigEndian) == (__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__)),
        bytes_(bytes),
        pos_(h.body),
        file_(file),
        text_(bytes.substr(h.body), file, h.body_line) {}

  /// Where the values read next belong, for messages.
  void at(const Element& e, std::uint64_t index) {
    element_ = &e;
    index_ = index;
  }

  [[nodiscard]] InputError error(const std::string& message) const {
    const std::string what = element_ ? element_->name + " " + std::to_string(index_) + ": " : "";
    if (ascii_) return InputError(what + message, Location{file_, text_.line(), {}});
    return InputError(what + message, Location{file_, {}, {}});
  }

  /// One scalar of `p` (its item type for a list).
  double value(const Property& p) { return read(p.type, p); }

  /// A list's count, checked against the bytes left.
  std::uint64_t count(const Property& p) {
    const double n = read(p.count_type, p);
    if (n < 0.0)
      throw error("list " + p.name + " has a negative count " + std::to_string(std::llround(n)));
    const auto items = static_cast<std::uint64_t>(n);
    const std::uint64_t left = ascii_ ? text_.remaining() + 1 : bytes_.size() - pos_;
    const std::uint64_t per_item = ascii_ ? 2 : info(p.type).size;
    if (items > left / per_item)
      throw error("list " + p.name + " declares " + std::to_string(items) +
                  " items, more than the file holds after it (truncated?)");
    return items;
  }

  /// Skips one value of `p` (a whole list for a list), checking it as it goes.
  void skip(const Property& p) {
    if (!p.list) {
      (void)value(p);
      return;
    }
    const std::uint64_t n = count(p);
    if (!ascii_) {
      pos_ += n * info(p.type).size;  // count() checked that the file holds them
      return;
    }
    for (std::uint64_t i = 0; i < n; ++i) (void)value(p);
  }

  /// Nothing may follow the last element but whitespace (ascii).
  void finish() {
    element_ = nullptr;
    if (ascii_) {
      if (!text_.atEnd())
        throw error("unexpected " + quoted(text_.next()) +
                    " after the last element: the header declares fewer values than the file "
                    "holds");
    } else if (pos_ != bytes_.size()) {
      throw error(std::to_string(bytes_.size() - pos_) +
                  " bytes after the last element: the header declares fewer values than the "
                  "file holds");
    }
  }

 private:
  double read(Type type, const Property& p) {
    const TypeInfo& t = info(type);
    if (ascii_) {
      const std::string_view token = text_.next();
      if (token.empty()) throw error("the file ends before property " + p.name + " (truncated)");
      if (t.integer) {
        const auto v = parseInteger(token);
        if (!v || static_cast<double>(*v) < t.min || static_cast<double>(*v) > t.max)
          throw error("property " + p.name + ": expected an integer of type " + t.name + ", got " +
                      quoted(token));
        return static_cast<double>(*v);
      }
      const auto v = parseNumber(token);
      if (!v) throw error("property " + p.name + ": expected a number, got " + quoted(token));
      if (type == Type::Float32) {
        if (std::isfinite(*v) && std::abs(*v) > FLT_MAX)
          throw error("property " + p.name + ": " + quoted(token) + " is beyond float's range");
        return static_cast<double>(static_cast<float>(*v));
      }
      return *v;
    }
    if (bytes_.size() - pos_ < t.size)
      throw error("the file ends inside property " + p.name + " (truncated)");
    unsigned char b[8];
    std::memcpy(b, bytes_.data() + pos_, t.size);
    pos_ += t.size;
    if (swap_) std::reverse(b, b + t.size);
    switch (type) {
      case Type::Int8:
        return static_cast<double>(static_cast<std::int8_t>(b[0]));
      case Type::UInt8:
        return static_cast<double>(b[0]);
      case Type::Int16:
        return scalar<std::int16_t>(b);
      case Type::UInt16:
        return scalar<std::uint16_t>(b);
      case Type::Int32:
        return scalar<std::int32_t>(b);
      case Type::UInt32:
        return scalar<std::uint32_t>(b);
      case Type::Float32:
        return scalar<float>(b);
      case Type::Float64:
        return scalar<double>(b);
    }
    return 0.0;
  }

  template <typename T>
  static double scalar(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof v);
    return static_cast<double>(v);
  }

  bool ascii_;
  bool swap_;
  std::string_view bytes_;
  std::size_t pos_;
  std::string file_;
  TextCursor text_;
  const Element* element_ = nullptr;
  std::uint64_t index_ = 0;
};

/// What the body holds: vertices (as the file has them), origins, triangles.
struct Contents {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3d> origins;
  std::vector<double> extra;  ///< the asked-for extra vertex property, where asked and present
  std::vector<std::string> vertex_properties;
  std::vector<Eigen::Vector3i> triangles;
  bool has_vertex_element = false;
};

/// The roles of a vertex property.
enum Role { kX, kY, kZ, kVpX, kVpY, kVpZ, kExtra, kNone };

Contents readPly(std::string_view bytes, const std::string& file, bool faces,
                 const std::string& extra = {}) {
  const Header h = parseHeader(bytes, file);
  checkCounts(h, bytes.size() - h.body, file);
  std::uint64_t vertex_count = 0;
  for (const Element& e : h.elements)
    if (e.name == "vertex") vertex_count = e.count;

  Contents out;
  Body body(bytes, h, file);
  for (const Element& e : h.elements) {
    if (e.name == "vertex") {
      out.has_vertex_element = true;
      std::vector<Role> roles(e.properties.size(), kNone);
      bool found[kNone] = {};
      const std::string kNames[] = {"x", "y", "z", "vp_x", "vp_y", "vp_z", extra};
      for (std::size_t i = 0; i < e.properties.size(); ++i)
        out.vertex_properties.push_back(e.properties[i].name);
      for (std::size_t i = 0; i < e.properties.size(); ++i)
        for (int r = 0; r < kNone; ++r)
          if (!kNames[r].empty() && e.properties[i].name == kNames[r]) {
            if (e.properties[i].list)
              throw InputError("property " + e.properties[i].name +
                                   " of element vertex must be a scalar, not a list",
                               Location{file, e.properties[i].line, {}});
            roles[i] = static_cast<Role>(r);
            found[r] = true;
          }
      for (int r = kX; r <= kZ; ++r)
        if (!found[r])
          throw InputError(std::string("element vertex has no property ") + kNames[r],
                           Location{file, e.line, {}});
      const bool origins = found[kVpX] && found[kVpY] && found[kVpZ];
      out.vertices.reserve(e.count);  // checkCounts: the file holds them
      if (origins) out.origins.reserve(e.count);
      if (found[kExtra]) out.extra.reserve(e.count);
      for (std::uint64_t k = 0; k < e.count; ++k) {
        body.at(e, k);
        double v[kNone] = {};
        for (std::size_t i = 0; i < e.properties.size(); ++i) {
          if (roles[i] == kNone)
            body.skip(e.properties[i]);
          else
            v[roles[i]] = body.value(e.properties[i]);
        }
        out.vertices.emplace_back(v[kX], v[kY], v[kZ]);
        if (origins) out.origins.emplace_back(v[kVpX], v[kVpY], v[kVpZ]);
        if (found[kExtra]) out.extra.push_back(v[kExtra]);
      }
      continue;
    }
    if (e.properties.empty()) continue;  // nothing to read, however many it declares
    // The face's index list, where faces are wanted.
    std::optional<std::size_t> indices;
    if (faces && e.name == "face") {
      for (std::size_t i = 0; i < e.properties.size() && !indices; ++i)
        if (e.properties[i].name == "vertex_indices" || e.properties[i].name == "vertex_index")
          indices = i;
      if (!indices && e.count > 0)
        throw InputError("element face has no list vertex_indices (or vertex_index)",
                         Location{file, e.line, {}});
      if (indices) {
        const Property& p = e.properties[*indices];
        if (!p.list)
          throw InputError("property " + p.name + " of element face must be a list",
                           Location{file, p.line, {}});
        if (!info(p.type).integer)
          throw InputError("the vertex indices of list " + p.name +
                               " must be of an integer type, not " + info(p.type).name,
                           Location{file, p.line, {}});
      }
    }
    for (std::uint64_t k = 0; k < e.count; ++k) {
      body.at(e, k);
      for (std::size_t i = 0; i < e.properties.size(); ++i) {
        const Property& p = e.properties[i];
        if (!indices || i != *indices) {
          body.skip(p);
          continue;
        }
        // A polygon fanned from its first corner as its indices come (fewer than 3 corners make
        // no triangle): nothing is held but the first and the previous corner.
        const std::uint64_t n = body.count(p);
        int first = 0, previous = 0;
        for (std::uint64_t j = 0; j < n; ++j) {
          const double index = body.value(p);
          if (index < 0.0 || index >= static_cast<double>(vertex_count))
            throw body.error("vertex index " + std::to_string(std::llround(index)) +
                             " is out of range: the file declares " + std::to_string(vertex_count) +
                             " vertices");
          const int corner = static_cast<int>(index);
          if (j >= 2) {
            if (out.triangles.size() >= kMaxTriangles)
              throw body.error("more than the " + std::to_string(kMaxTriangles) +
                               " triangles cellmap reads");
            out.triangles.emplace_back(first, previous, corner);
          }
          if (j == 0) first = corner;
          previous = corner;
        }
      }
    }
  }
  body.finish();
  return out;
}

}  // namespace

Mesh parsePlyMesh(std::string_view bytes, const std::string& file) {
  Contents c = readPly(bytes, file, true);
  if (!c.has_vertex_element) throw InputError("has no element vertex", Location{file, {}, {}});
  for (std::size_t i = 0; i < c.vertices.size(); ++i)
    if (!c.vertices[i].allFinite())
      throw InputError("vertex " + std::to_string(i) + " has a coordinate that is not finite",
                       Location{file, {}, {}});
  Mesh mesh;
  mesh.vertices = std::move(c.vertices);
  mesh.triangles = std::move(c.triangles);
  return mesh;
}

PlyCloud parsePlyCloud(std::string_view bytes, const std::string& file,
                       const std::string& extra_property) {
  Contents c = readPly(bytes, file, false, extra_property);
  if (!c.has_vertex_element) throw InputError("has no element vertex", Location{file, {}, {}});
  return {std::move(c.vertices), std::move(c.origins), std::move(c.extra),
          std::move(c.vertex_properties)};
}

PlyCloud readPlyCloud(const std::filesystem::path& file, const std::string& extra_property) {
  return parsePlyCloud(readFileBytes(file, "PLY file", kMaxFileBytes), file.string(),
                       extra_property);
}

}  // namespace cellmap::io
