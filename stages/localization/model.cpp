#include "stages/localization/model.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <random>
#include <string>

#include "pipeline/core/error.hpp"

namespace cellmap {

TriangleModel loadModel(const std::filesystem::path& path, double scale) {
  if (!(std::isfinite(scale) && scale > 0.0))
    throw ConfigError("must be a positive finite number, got " + std::to_string(scale),
                      Location{path.string(), std::nullopt, "scale"});
  const Location where{path.string(), std::nullopt, ""};
  if (!std::filesystem::is_regular_file(path)) throw InputError("mesh file not found", where);

  Assimp::Importer importer;
  // PreTransformVertices bakes the node transforms in, so every mesh is in the file's frame.
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_PreTransformVertices);
  if (scene == nullptr)
    throw InputError(std::string("cannot read mesh: ") + importer.GetErrorString(), where);

  TriangleModel model;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh& mesh = *scene->mMeshes[m];
    const int base = static_cast<int>(model.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      model.vertices.emplace_back(scale * p.x, scale * p.y, scale * p.z);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left by the triangulation
      model.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]),
                                   base + static_cast<int>(face.mIndices[1]),
                                   base + static_cast<int>(face.mIndices[2]));
    }
  }
  if (model.triangles.empty()) throw InputError("mesh holds no triangles", where);
  return model;
}

void SamplingOptions::validate() const {
  if (!(std::isfinite(spacing_m) && spacing_m > 0.0))
    throw ConfigError("must be > 0, got " + std::to_string(spacing_m),
                      Location{"", std::nullopt, "sampling.spacing_m"});
  if (view_directions) {
    if (view_directions->empty())
      throw ConfigError("must hold at least one direction when set",
                        Location{"", std::nullopt, "sampling.view_directions"});
    for (const Eigen::Vector3d& d : *view_directions)
      if (!d.allFinite() || d.norm() == 0.0)
        throw ConfigError("every direction must be finite and non-zero",
                          Location{"", std::nullopt, "sampling.view_directions"});
  }
}

SampledModel sampleSurface(const TriangleModel& model, const SamplingOptions& options) {
  options.validate();
  const auto n_vertices = static_cast<int>(model.vertices.size());

  // The faces to sample, with their cumulative area for area-weighted selection.
  std::vector<int> faces;
  std::vector<Eigen::Vector3d> face_normals;
  std::vector<double> cumulative_area;
  double area = 0.0;
  for (std::size_t f = 0; f < model.triangles.size(); ++f) {
    const Eigen::Vector3i& t = model.triangles[f];
    if ((t.array() < 0).any() || (t.array() >= n_vertices).any())
      throw InputError("triangle " + std::to_string(f) + " indexes a vertex that does not exist");
    const Eigen::Vector3d cross = (model.vertices[t[1]] - model.vertices[t[0]])
                                      .cross(model.vertices[t[2]] - model.vertices[t[0]]);
    const double twice_area = cross.norm();
    if (!(twice_area > 0.0)) continue;
    const Eigen::Vector3d normal = cross / twice_area;
    if (options.view_directions) {
      const auto& rays = *options.view_directions;
      const bool seen = std::any_of(rays.begin(), rays.end(), [&](const Eigen::Vector3d& ray) {
        return normal.dot(ray) < 0.0;
      });
      if (!seen) continue;
    }
    area += 0.5 * twice_area;
    faces.push_back(static_cast<int>(f));
    face_normals.push_back(normal);
    cumulative_area.push_back(area);
  }

  SampledModel samples;
  const auto count =
      static_cast<std::size_t>(std::llround(area / (options.spacing_m * options.spacing_m)));
  samples.points.reserve(count);
  samples.normals.reserve(count);
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (std::size_t i = 0; i < count; ++i) {
    const double a = uniform(rng) * area;
    const auto k = static_cast<std::size_t>(std::min<std::ptrdiff_t>(
        std::upper_bound(cumulative_area.begin(), cumulative_area.end(), a) -
            cumulative_area.begin(),
        static_cast<std::ptrdiff_t>(faces.size()) - 1));
    const Eigen::Vector3i& t = model.triangles[faces[k]];
    // Uniform on the triangle: the square-root warp of two uniforms.
    const double r1 = std::sqrt(uniform(rng));
    const double r2 = uniform(rng);
    samples.points.push_back((1.0 - r1) * model.vertices[t[0]] +
                             r1 * (1.0 - r2) * model.vertices[t[1]] +
                             r1 * r2 * model.vertices[t[2]]);
    samples.normals.push_back(face_normals[k]);
  }
  return samples;
}

}  // namespace cellmap
