#pragma once
/// Wavefront OBJ, read by cellmap itself: `v x y z` (a fourth to seventh number — a weight or a
/// colour — allowed and not used), `f` with vertex references `v`, `v/vt`, `v//vn` or `v/vt/vn`,
/// 1-based or negative (counted back from the last vertex defined so far), polygons fanned from
/// their first corner. `vt`, `vn`, `vp` are checked and not used; `l`, `p` (lines, points), groups,
/// objects, smoothing, materials and display attributes are skipped; free-form geometry (`curv`,
/// `surf`, ...) and unknown statements are refused with their line. A trailing backslash
/// continues a line.
#include <string>
#include <string_view>

#include "pipeline/io/mesh.hpp"

namespace cellmap::io {

/// The triangles of an OBJ file's bytes; `file` names it in messages.
[[nodiscard]] Mesh parseObj(std::string_view bytes, const std::string& file);

}  // namespace cellmap::io
