#pragma once
/// Internals shared by the ICP variants (not part of the stage's interface): a compact 3-D kd-tree
/// searched single-threaded in tight loops, a once-per-call parallel loop, voxel averaging, the
/// SE(3) exponential and the quality metrics at the final pose.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "pipeline/core/progress_callback.hpp"
#include "stages/localization/icp.hpp"
#include "stages/localization/model.hpp"

namespace cellmap::alignment {

/// A static kd-tree over 3-D points (float storage, leaves of a few points). Queries are const
/// and may run concurrently.
class KdTree {
 public:
  explicit KdTree(const std::vector<Eigen::Vector3d>& points);

  /// Index of the nearest point with squared distance <= max_squared (its squared distance in
  /// *squared), or -1 if there is none.
  [[nodiscard]] int nearest(const Eigen::Vector3d& query, double max_squared,
                            double* squared) const;

  /// The indices of the (at most) k nearest points, nearest first, into `out`.
  void nearestK(const Eigen::Vector3d& query, int k, std::vector<int>& out) const;

  [[nodiscard]] std::size_t size() const { return indices_.size(); }

 private:
  struct Node {
    float split = 0.0f;
    int axis = -1;  // -1: leaf over [begin, end) of the reordered points
    int begin = 0;
    int end = 0;
    int left = -1;
    int right = -1;
  };
  /// A point as the builder moves it around: contiguous, so partitioning stays in cache.
  struct Entry {
    float p[3];
    int index;
  };
  int build(Entry* entries, int begin, int end);
  void searchNearest(int node, const float* q, float& best, int& best_index) const;
  void searchK(int node, const float* q, int k, std::vector<std::pair<float, int>>& heap) const;

  std::vector<float> xyz_;  // reordered points, 3 floats each
  std::vector<int> indices_;
  std::vector<Node> nodes_;
};

/// Threads to use for `requested` (0: all hardware threads), at least 1.
[[nodiscard]] int threadCount(int requested);

/// Runs body(begin, end, worker) over [0, n) split into `threads` contiguous chunks, one thread
/// each (the calling thread takes the first); worker is the chunk's index.
void parallelFor(std::size_t n, int threads,
                 const std::function<void(std::size_t, std::size_t, int)>& body);

/// Centroid of the points in each voxel, in order of first appearance (deterministic).
[[nodiscard]] std::vector<Eigen::Vector3d> voxelAverage(const std::vector<Eigen::Vector3d>& points,
                                                        double voxel_m);

/// The index of the first point in each voxel, in order (deterministic).
[[nodiscard]] std::vector<std::size_t> firstPerVoxel(const std::vector<Eigen::Vector3d>& points,
                                                     double voxel_m);

/// The same, and the mean of a per-point attribute (one per point) over each voxel's points into
/// `attribute_out`, in the same order.
[[nodiscard]] std::vector<Eigen::Vector3d> voxelAverage(
    const std::vector<Eigen::Vector3d>& points, double voxel_m,
    const std::vector<Eigen::Vector3d>& attribute, std::vector<Eigen::Vector3d>& attribute_out);

/// The principal axes of each point's k nearest neighbours, as the columns of a rotation, the
/// least spread first; zero where the neighbourhood is too small to tell.
[[nodiscard]] std::vector<Eigen::Matrix3d> principalAxes(const std::vector<Eigen::Vector3d>& points,
                                                         int k, int threads);

/// Unit normals from the principal components of each point's k nearest neighbours (sign
/// unknown: no viewpoint); zero where the neighbourhood is too small to tell.
[[nodiscard]] std::vector<Eigen::Vector3d> estimateNormals(
    const std::vector<Eigen::Vector3d>& points, int k, int threads);

/// The rigid motion exp(delta) for delta = (rotation vector, translation).
[[nodiscard]] Pose exponential(const Eigen::Matrix<double, 6, 1>& delta);

/// Throws InputError on an empty or non-finite scene, an empty model or a non-finite pose.
void checkInputs(const std::vector<Eigen::Vector3d>& scene, const SampledModel& model,
                 const Pose& T_world_part_initial);

/// Fills fitness, inlier RMSE (point-to-plane) and overlap of `result` at T_part_world.
void qualityMetrics(const std::vector<Eigen::Vector3d>& scene, const SampledModel& model,
                    const KdTree& model_tree, const Pose& T_part_world, double max_correspondence_m,
                    int threads, Localization& result);

/// Throws ConfigError ("<prefix>.schedule[i].voxel_m", ...) unless the schedule has at least one
/// level, each with a voxel >= 0 and a matching distance > 0.
void validateSchedule(const std::vector<IcpLevel>& schedule, const std::string& prefix);

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// When a coarse-to-fine Gauss-Newton run stops on a level.
struct Convergence {
  int max_iterations = 50;
  double translation_m = 1e-6;  ///< a step smaller than this ...
  double rotation_rad = 1e-6;   ///< ... and this has converged
};

/// The coarse-to-fine Gauss-Newton driver of point-to-plane ICP and GICP, moving the scene into
/// the part frame (T_part_world <- exp(delta) T_part_world). Per level the scene is averaged to
/// the level's voxel and `prepare(points)` is called once (normals, covariances); per iteration
/// `term(i, T_part_world, max_squared, H, g)` adds scene point i's weighted terms to the upper
/// triangle (at least) of H and to g and says whether it was matched, over `threads` workers.
/// A step needs 6 matches; a little Levenberg-Marquardt damping keeps directions the surface
/// leaves free bounded, and more of it stops a step that turns back on the last one. Adds to
/// result.iterations and sets result.converged; returns the pose.
/// `progress` counts iterations of levels x max_iterations (a converged level skips the rest).
template <typename Prepare, typename Term>
Pose coarseToFine(const std::vector<Eigen::Vector3d>& scene, const std::vector<IcpLevel>& schedule,
                  const Convergence& stop, int threads, Pose T_part_world, Prepare&& prepare,
                  Term&& term, Localization& result, const ProgressCallback& progress = {}) {
  const auto per_level = static_cast<std::uint64_t>(stop.max_iterations);
  const std::uint64_t total = per_level * schedule.size();
  std::uint64_t level_start = 0;
  if (progress) progress(0, total, "iterations");
  std::vector<Matrix6> H_parts(static_cast<std::size_t>(threads));
  std::vector<Vector6> g_parts(static_cast<std::size_t>(threads));
  std::vector<int> match_parts(static_cast<std::size_t>(threads));
  for (const IcpLevel& level : schedule) {
    const std::vector<Eigen::Vector3d> points = voxelAverage(scene, level.voxel_m);
    prepare(points);
    const double max_squared = level.max_correspondence_m * level.max_correspondence_m;
    result.converged = false;
    double damping = 0.0;
    Vector6 previous = Vector6::Zero();
    for (int iteration = 0; iteration < stop.max_iterations; ++iteration) {
      ++result.iterations;
      if (progress)
        progress(level_start + static_cast<std::uint64_t>(iteration), total, "iterations");
      // parallelFor may run fewer workers than threads (few points): unused parts stay zero.
      std::fill(H_parts.begin(), H_parts.end(), Matrix6::Zero());
      std::fill(g_parts.begin(), g_parts.end(), Vector6::Zero());
      std::fill(match_parts.begin(), match_parts.end(), 0);
      parallelFor(points.size(), threads, [&](std::size_t begin, std::size_t end, int worker) {
        Matrix6 H = Matrix6::Zero();
        Vector6 g = Vector6::Zero();
        int matches = 0;
        for (std::size_t i = begin; i < end; ++i)
          if (term(i, points[i], T_part_world, max_squared, H, g)) ++matches;
        H_parts[static_cast<std::size_t>(worker)] = H;
        g_parts[static_cast<std::size_t>(worker)] = g;
        match_parts[static_cast<std::size_t>(worker)] = matches;
      });
      Matrix6 H = Matrix6::Zero();
      Vector6 g = Vector6::Zero();
      int matches = 0;
      for (std::size_t w = 0; w < H_parts.size(); ++w) {
        H += H_parts[w];
        g += g_parts[w];
        matches += match_parts[w];
      }
      H.triangularView<Eigen::StrictlyLower>() = H.transpose();
      if (matches < 6) break;  // too few to fix six degrees of freedom: not converged
      H.diagonal().array() += 1e-9 * H.trace();
      // A step that turns back on the last one (Gauss-Newton overshooting where matches switch
      // between faces, e.g. on a sparse scan) raises the Marquardt damping, which halves the
      // step along that direction (damping 1 with H's diagonal dominant); steps that go on lower
      // it again. The iterates then close in on the minimum they bracket instead of swinging
      // about it. (The test compares whole 6-vectors, radians and metres alike: for parts of
      // about a metre or less, the rotation weighs most.)
      const auto solve = [&] {
        Matrix6 damped = H;
        damped.diagonal() += damping * H.diagonal();
        return Vector6(damped.ldlt().solve(-g));
      };
      Vector6 delta = solve();
      if (!delta.allFinite()) break;
      const bool reversed = previous.dot(delta) < -0.5 * previous.norm() * delta.norm();
      if (reversed) {
        damping = std::min(std::max(2.0 * damping, 1.0), 1e3);
        delta = solve();
        if (!delta.allFinite()) break;
      } else {
        damping = damping < 1e-3 ? 0.0 : 0.5 * damping;
      }
      previous = delta;
      T_part_world = exponential(delta) * T_part_world;
      // A small step has converged when it is undamped, or when it turned back on the last one:
      // then the minimum along it lies within the step. A small damped step that goes on in
      // the same direction may only be small because of the damping.
      if ((damping == 0.0 || reversed) && delta.head<3>().norm() < stop.rotation_rad &&
          delta.tail<3>().norm() < stop.translation_m) {
        result.converged = true;
        break;
      }
    }
    level_start += per_level;
    if (progress) progress(level_start, total, "iterations");
  }
  return T_part_world;
}

}  // namespace cellmap::alignment
