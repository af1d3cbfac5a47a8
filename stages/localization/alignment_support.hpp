#pragma once
/// Internals shared by the ICP variants (not part of the stage's interface): a compact 3-D kd-tree
/// searched single-threaded in tight loops, a once-per-call parallel loop, voxel averaging, the
/// SE(3) exponential and the quality metrics at the final pose.
#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <vector>

#include "pipeline/core/geometry.hpp"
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

}  // namespace cellmap::alignment
