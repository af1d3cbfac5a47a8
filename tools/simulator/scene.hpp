#pragma once
/// The simulated cell: triangle meshes placed in the world, in one Embree BVH for ray casting.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "tools/simulator/mesh.hpp"

namespace cellmap::sim {

/// The first surface a ray meets.
struct Hit {
  double distance = 0.0;  ///< m along the (unit) ray direction
  Eigen::Vector3d normal =
      Eigen::Vector3d::UnitZ();  ///< unit geometric normal in world, facing the ray
  std::size_t mesh = 0;          ///< index of the mesh, in the order added
};

/// Meshes in the world frame and an Embree scene over them. Add meshes, commit(), then cast rays;
/// intersect() and occluded() are const and safe to call from several threads at once.
class Scene {
 public:
  Scene();
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// Adds a mesh (vertices in its own frame) placed at T_world_mesh; returns its index.
  /// Throws cellmap::Error after commit().
  std::size_t addMesh(std::string name, const TriangleMesh& mesh, const Pose& T_world_mesh);
  /// Builds the BVH; call once after the last addMesh().
  void commit();

  /// The first hit along origin + t * direction for t in (0, tmax]; direction need not be unit.
  [[nodiscard]] std::optional<Hit> intersect(const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& direction, double tmax) const;
  /// True if anything lies on origin + t * unit(direction) for t in [tmin, tmax].
  [[nodiscard]] bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                              double tmin, double tmax) const;

  [[nodiscard]] std::size_t meshCount() const { return names_.size(); }
  [[nodiscard]] const std::string& meshName(std::size_t i) const { return names_.at(i); }
  /// Index of a mesh by name, or nullopt.
  [[nodiscard]] std::optional<std::size_t> find(const std::string& name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<std::string> names_;
};

}  // namespace cellmap::sim
