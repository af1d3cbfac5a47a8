#pragma once
/// The part's CAD model: a triangle mesh read by cellmap's own mesh reader (pipeline/io/mesh.hpp),
/// and an area-weighted uniform sample of its surface with face normals, which is what ICP aligns
/// the scan to.
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cellmap {

/// The most surface samples one sampling makes (10 million, 480 MB of points and normals): a
/// spacing that would make more — a fine spacing on a large mesh, or a mesh in mm read as m — is
/// refused naming the spacing's key and the count it would have made.
inline constexpr std::size_t kMaxModelSamples = 10'000'000;

/// A triangle mesh in the part frame (m). Triangles index `vertices`; their winding gives the
/// outward normal (counter-clockwise seen from outside).
struct TriangleModel {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::string file;  ///< the file it was read from, for messages; empty if made in memory
};

/// Loads every triangle of an STL, PLY or OBJ file (io::readMesh: any other format is refused),
/// multiplying coordinates by `scale` (e.g. 1e-3 for a mesh in millimetres). Throws InputError
/// naming the file if it is missing, unreadable, malformed, holds no triangles, or is degenerate
/// (no triangle has an area: every one's corners coincide or lie on a line), and ConfigError if
/// scale is not a positive finite number.
[[nodiscard]] TriangleModel loadModel(const std::filesystem::path& path, double scale = 1.0);

/// Throws InputError naming model.file if a triangle indexes a vertex that does not exist or a
/// vertex is not finite: what every algorithm on a model relies on.
void checkModel(const TriangleModel& model);

/// What fillOpenings() added to a mesh.
struct OpeningFill {
  /// Edges used by one triangle only (after welding coincident vertices): the rims of openings,
  /// and also T-junctions, where a closed mesh's edge meets two shorter ones.
  std::size_t open_edges = 0;
  std::size_t added_triangles = 0;  ///< pieces of convex-hull facets added
  double added_area_m2 = 0.0;
};

/// Closes the openings of an open mesh, such as a CAD export of only the faces seen from one
/// side: the model's convex hull is cut into pieces with edges of at most `cell_m`, or 1/256 of
/// the model's diagonal where that is larger (longest-edge bisection), and a piece is added where a
/// ray from it into the model first meets a face from behind, i.e. where one looks through the hull
/// into the inside of the mesh. Where the ray meets a face from outside (the mesh's own surface, or
/// a concave pocket of a closed mesh), nothing is added, so a closed mesh comes back unchanged;
/// where it meets nothing, it went through a hole of the part (a pipe's end), which stays open. The
/// pieces lie on the hull, so an opening is closed by the plane spanned by its rim, not by whatever
/// surface the CAD part has. A flat mesh comes back unchanged. Throws ConfigError if cell_m is not
/// positive, and what checkModel() throws. The work is bounded: a mesh of more than
/// kMaxFillTriangles, or a hull cut into more than kMaxFillPieces pieces (the floor on their size
/// keeps a hull of diameter d, at most pi d^2 of surface, to about 1.6 million plus one per hull
/// facet), is a ConfigError naming `key` (the option that asked for the fill), the mesh and the
/// count.
[[nodiscard]] TriangleModel fillOpenings(const TriangleModel& model, double cell_m,
                                         OpeningFill* report = nullptr,
                                         const std::string& key = "fill_openings");

/// The most triangles fillOpenings() closes (its open-edge count and hull grow with them), and
/// the most hull pieces it casts a ray from.
inline constexpr std::size_t kMaxFillTriangles = 2'000'000;
inline constexpr std::size_t kMaxFillPieces = 4'000'000;

struct SamplingOptions {
  /// Mean distance between samples (m): a face of area A gets A / spacing_m^2 samples on average.
  double spacing_m = 0.001;
  /// Seed of the sampler; equal seeds give equal samples.
  unsigned seed = 0;
  /// Viewing rays (part frame, from the sensor towards the part). When set, only faces seen from
  /// at least one of them (outward normal . ray < 0) are sampled: a scan from above never sees the
  /// bottom, and samples there would bias ICP.
  std::optional<std::vector<Eigen::Vector3d>> view_directions;
  /// The key or option that set spacing_m, named when it is refused.
  std::string spacing_key = "sample_spacing";

  /// Throws ConfigError naming the key if a value is out of range.
  void validate() const;
};

/// Surface samples in the part frame (m), each with the unit outward normal of its face.
struct SampledModel {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;
  double area_m2 = 0.0;  ///< the area of the faces sampled (the visible ones)
};

/// Area-weighted uniform samples of the model's surface; round(area / spacing^2) of them, where
/// area counts the sampled (visible) faces only. Degenerate faces are never sampled. The count is
/// estimated before anything is allocated: more than kMaxModelSamples is a ConfigError naming
/// options.spacing_key, the count and model.file. Throws what checkModel() throws.
[[nodiscard]] SampledModel sampleSurface(const TriangleModel& model,
                                         const SamplingOptions& options);

}  // namespace cellmap
