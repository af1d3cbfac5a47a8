#pragma once
/// STL, read by cellmap itself. Binary: an 80-byte header, a triangle count n, and n records of
/// 50 bytes, so the file must be exactly 84 + 50·n bytes — a count that disagrees with the size
/// is refused, whatever the header's first bytes say ("solid" included: many exporters write it
/// into binary headers). ASCII: `solid NAME`, then facets of `facet normal nx ny nz`, `outer loop`,
/// three (or more: fanned) `vertex x y z`, `endloop`, `endfacet`, then `endsolid` (several solids
/// in one file are read one after another); its coordinates are rounded to float, as binary STL
/// holds them. Normals are not used (a facet's winding is its orientation); vertices must be
/// finite. Every triangle has its own three vertices.
#include <string>
#include <string_view>

#include "pipeline/io/mesh.hpp"

namespace cellmap::io {

/// The triangles of an STL file's bytes; `file` names it in messages.
[[nodiscard]] Mesh parseStl(std::string_view bytes, const std::string& file);

}  // namespace cellmap::io
