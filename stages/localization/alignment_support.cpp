#include "stages/localization/alignment_support.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <thread>
#include <unordered_map>

#include "pipeline/core/error.hpp"

namespace cellmap::alignment {
namespace {

constexpr int kLeafSize = 8;

/// The key of the voxel (edge voxel_m) holding p; 21 bits per axis: unique within +-1e6 voxels,
/// far beyond any cell.
std::uint64_t voxelKey(const Eigen::Array3i& v) {
  return (static_cast<std::uint64_t>(v.x() & 0x1fffff) << 42) |
         (static_cast<std::uint64_t>(v.y() & 0x1fffff) << 21) |
         static_cast<std::uint64_t>(v.z() & 0x1fffff);
}

Eigen::Array3i voxelOf(const Eigen::Vector3d& p, double voxel_m) {
  return (p / voxel_m).array().floor().cast<int>();
}

/// Points bucketed by voxel (edge = the search radius), for "is any point within r" queries that
/// are cheaper than a kd-tree over many points.
class VoxelBuckets {
 public:
  VoxelBuckets(const std::vector<Eigen::Vector3d>& points, double radius)
      : points_(points), radius_(radius) {
    std::vector<int> cell_of(points.size());
    std::vector<int> counts;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto [it, inserted] =
          cells_.try_emplace(voxelKey(voxelOf(points[i], radius)), static_cast<int>(counts.size()));
      if (inserted) counts.push_back(0);
      cell_of[i] = it->second;
      ++counts[it->second];
    }
    starts_.assign(counts.size() + 1, 0);
    for (std::size_t c = 0; c < counts.size(); ++c) starts_[c + 1] = starts_[c] + counts[c];
    order_.resize(points.size());
    std::vector<int> fill(starts_.begin(), starts_.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i)
      order_[fill[cell_of[i]]++] = static_cast<int>(i);
  }

  [[nodiscard]] bool anyWithin(const Eigen::Vector3d& q) const {
    const Eigen::Array3i v = voxelOf(q, radius_);
    const double r2 = radius_ * radius_;
    // The own cell first: on the surface, a point within r is most likely there.
    for (int n = 0; n < 27; ++n) {
      const Eigen::Array3i d((n / 9 + 1) % 3 - 1, (n / 3 % 3 + 1) % 3 - 1, (n % 3 + 1) % 3 - 1);
      const auto it = cells_.find(voxelKey(v + d));
      if (it == cells_.end()) continue;
      for (int k = starts_[it->second]; k < starts_[it->second + 1]; ++k)
        if ((points_[order_[k]] - q).squaredNorm() <= r2) return true;
    }
    return false;
  }

 private:
  const std::vector<Eigen::Vector3d>& points_;
  double radius_;
  std::unordered_map<std::uint64_t, int> cells_;
  std::vector<int> starts_;
  std::vector<int> order_;
};

}  // namespace

KdTree::KdTree(const std::vector<Eigen::Vector3d>& points) {
  std::vector<Entry> entries(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    entries[i] = {{static_cast<float>(points[i].x()), static_cast<float>(points[i].y()),
                   static_cast<float>(points[i].z())},
                  static_cast<int>(i)};
  nodes_.reserve(4 * points.size() / kLeafSize + 2);
  if (!points.empty()) build(entries.data(), 0, static_cast<int>(points.size()));
  // The points in tree order, so that leaves are contiguous in memory.
  xyz_.resize(3 * points.size());
  indices_.resize(points.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    for (int a = 0; a < 3; ++a) xyz_[3 * i + a] = entries[i].p[a];
    indices_[i] = entries[i].index;
  }
}

int KdTree::build(Entry* entries, int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  nodes_[id].begin = begin;
  nodes_[id].end = end;
  if (end - begin <= kLeafSize) return id;
  float low[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                  std::numeric_limits<float>::max()};
  float high[3] = {std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                   std::numeric_limits<float>::lowest()};
  for (int i = begin; i < end; ++i)
    for (int a = 0; a < 3; ++a) {
      low[a] = std::min(low[a], entries[i].p[a]);
      high[a] = std::max(high[a], entries[i].p[a]);
    }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (high[a] - low[a] > high[axis] - low[axis]) axis = a;
  const int mid = begin + (end - begin) / 2;
  std::nth_element(entries + begin, entries + mid, entries + end,
                   [axis](const Entry& a, const Entry& b) { return a.p[axis] < b.p[axis]; });
  const float split = entries[mid].p[axis];
  const int left = build(entries, begin, mid);
  const int right = build(entries, mid, end);
  nodes_[id].axis = axis;
  nodes_[id].split = split;
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

void KdTree::searchNearest(int node, const float* q, float& best, int& best_index) const {
  const Node& n = nodes_[node];
  if (n.axis < 0) {
    for (int i = n.begin; i < n.end; ++i) {
      const float* p = &xyz_[3 * i];
      const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
      const float d = dx * dx + dy * dy + dz * dz;
      if (d <= best) {
        best = d;
        best_index = i;
      }
    }
    return;
  }
  const float diff = q[n.axis] - n.split;
  const int near = diff < 0.0f ? n.left : n.right;
  const int far = diff < 0.0f ? n.right : n.left;
  searchNearest(near, q, best, best_index);
  if (diff * diff <= best) searchNearest(far, q, best, best_index);
}

int KdTree::nearest(const Eigen::Vector3d& query, double max_squared, double* squared) const {
  if (nodes_.empty()) return -1;
  const float q[3] = {static_cast<float>(query.x()), static_cast<float>(query.y()),
                      static_cast<float>(query.z())};
  float best = static_cast<float>(max_squared);
  int best_index = -1;
  searchNearest(0, q, best, best_index);
  if (best_index < 0) return -1;
  if (squared != nullptr) *squared = best;
  return indices_[best_index];
}

void KdTree::searchK(int node, const float* q, int k,
                     std::vector<std::pair<float, int>>& heap) const {
  const Node& n = nodes_[node];
  if (n.axis < 0) {
    for (int i = n.begin; i < n.end; ++i) {
      const float* p = &xyz_[3 * i];
      const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
      const float d = dx * dx + dy * dy + dz * dz;
      if (static_cast<int>(heap.size()) < k) {
        heap.emplace_back(d, i);
        std::push_heap(heap.begin(), heap.end());
      } else if (d < heap.front().first) {
        std::pop_heap(heap.begin(), heap.end());
        heap.back() = {d, i};
        std::push_heap(heap.begin(), heap.end());
      }
    }
    return;
  }
  const float diff = q[n.axis] - n.split;
  const int near = diff < 0.0f ? n.left : n.right;
  const int far = diff < 0.0f ? n.right : n.left;
  searchK(near, q, k, heap);
  if (static_cast<int>(heap.size()) < k || diff * diff < heap.front().first)
    searchK(far, q, k, heap);
}

void KdTree::nearestK(const Eigen::Vector3d& query, int k, std::vector<int>& out) const {
  out.clear();
  if (nodes_.empty() || k < 1) return;
  const float q[3] = {static_cast<float>(query.x()), static_cast<float>(query.y()),
                      static_cast<float>(query.z())};
  thread_local std::vector<std::pair<float, int>> heap;
  heap.clear();
  searchK(0, q, k, heap);
  std::sort_heap(heap.begin(), heap.end());
  for (const auto& [d, i] : heap) out.push_back(indices_[i]);
}

int threadCount(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void parallelFor(std::size_t n, int threads,
                 const std::function<void(std::size_t, std::size_t, int)>& body) {
  const std::size_t chunks =
      std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(threads), n / 256));
  if (chunks == 1) {
    body(0, n, 0);
    return;
  }
  std::vector<std::thread> workers;
  workers.reserve(chunks - 1);
  for (std::size_t c = 1; c < chunks; ++c)
    workers.emplace_back(body, c * n / chunks, (c + 1) * n / chunks, static_cast<int>(c));
  body(0, n / chunks, 0);
  for (std::thread& worker : workers) worker.join();
}

std::vector<Eigen::Vector3d> voxelAverage(const std::vector<Eigen::Vector3d>& points,
                                          double voxel_m,
                                          const std::vector<Eigen::Vector3d>& attribute,
                                          std::vector<Eigen::Vector3d>& attribute_out) {
  const bool with_attribute = !attribute.empty();
  if (with_attribute && attribute.size() != points.size())
    throw InputError("voxelAverage: " + std::to_string(attribute.size()) + " attributes for " +
                     std::to_string(points.size()) + " points");
  attribute_out.clear();
  if (voxel_m <= 0.0) {
    attribute_out = attribute;
    return points;
  }
  std::unordered_map<std::uint64_t, std::size_t> index;
  index.reserve(points.size() / 4 + 16);
  std::vector<Eigen::Vector3d> sums;
  std::vector<int> counts;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    const auto [it, inserted] = index.try_emplace(voxelKey(voxelOf(p, voxel_m)), sums.size());
    if (inserted) {
      sums.push_back(p);
      counts.push_back(1);
      if (with_attribute) attribute_out.push_back(attribute[i]);
    } else {
      sums[it->second] += p;
      ++counts[it->second];
      if (with_attribute) attribute_out[it->second] += attribute[i];
    }
  }
  for (std::size_t i = 0; i < sums.size(); ++i) {
    sums[i] /= counts[i];
    if (with_attribute) attribute_out[i] /= counts[i];
  }
  return sums;
}

std::vector<std::size_t> firstPerVoxel(const std::vector<Eigen::Vector3d>& points, double voxel_m) {
  std::unordered_map<std::uint64_t, bool> taken;
  taken.reserve(points.size() / 4 + 16);
  std::vector<std::size_t> first;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (taken.try_emplace(voxelKey(voxelOf(points[i], voxel_m)), true).second) first.push_back(i);
  return first;
}

std::vector<Eigen::Vector3d> voxelAverage(const std::vector<Eigen::Vector3d>& points,
                                          double voxel_m) {
  std::vector<Eigen::Vector3d> unused;
  return voxelAverage(points, voxel_m, {}, unused);
}

std::vector<Eigen::Matrix3d> principalAxes(const std::vector<Eigen::Vector3d>& points, int k,
                                           int threads) {
  std::vector<Eigen::Matrix3d> axes(points.size(), Eigen::Matrix3d::Zero());
  if (points.size() < 3) return axes;
  const KdTree tree(points);
  parallelFor(points.size(), threads, [&](std::size_t begin, std::size_t end, int) {
    std::vector<int> neighbours;
    for (std::size_t i = begin; i < end; ++i) {
      tree.nearestK(points[i], k, neighbours);
      if (neighbours.size() < 3) continue;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const int j : neighbours) mean += points[j];
      mean /= static_cast<double>(neighbours.size());
      Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
      for (const int j : neighbours)
        covariance += (points[j] - mean) * (points[j] - mean).transpose();
      axes[i] = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvectors();
    }
  });
  return axes;
}

std::vector<Eigen::Vector3d> estimateNormals(const std::vector<Eigen::Vector3d>& points, int k,
                                             int threads) {
  std::vector<Eigen::Vector3d> normals;
  normals.reserve(points.size());
  for (const Eigen::Matrix3d& axes : principalAxes(points, k, threads))
    normals.push_back(axes.col(0));
  return normals;
}

Pose exponential(const Eigen::Matrix<double, 6, 1>& delta) {
  Pose T = Pose::Identity();
  const Eigen::Vector3d omega = delta.head<3>();
  const double angle = omega.norm();
  if (angle > 0.0) T.linear() = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
  T.translation() = delta.tail<3>();
  return T;
}

void checkInputs(const std::vector<Eigen::Vector3d>& scene, const SampledModel& model,
                 const Pose& T_world_part_initial) {
  if (scene.empty()) throw InputError("the scene holds no points");
  for (std::size_t i = 0; i < scene.size(); ++i)
    if (!scene[i].allFinite())
      throw InputError("scene point " + std::to_string(i) +
                       " is not finite; drop non-finite points when loading the scan");
  if (model.points.empty() || model.points.size() != model.normals.size())
    throw InputError("the model holds no samples, or not one normal per sample");
  if (!T_world_part_initial.matrix().allFinite())
    throw InputError("the initial pose is not finite");
}

void qualityMetrics(const std::vector<Eigen::Vector3d>& scene, const SampledModel& model,
                    const KdTree& model_tree, const Pose& T_part_world, double max_correspondence_m,
                    int threads, Localization& result) {
  const double max_squared = max_correspondence_m * max_correspondence_m;
  std::vector<std::size_t> inliers(static_cast<std::size_t>(threads), 0);
  std::vector<double> sums(static_cast<std::size_t>(threads), 0.0);
  parallelFor(scene.size(), threads, [&](std::size_t begin, std::size_t end, int worker) {
    std::size_t count = 0;  // local sums: no false sharing between the workers
    double sum = 0.0;
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d p = T_part_world * scene[i];
      const int j = model_tree.nearest(p, max_squared, nullptr);
      if (j < 0) continue;
      const double r = model.normals[j].dot(p - model.points[j]);
      sum += r * r;
      ++count;
    }
    sums[worker] = sum;
    inliers[worker] = count;
  });
  std::size_t inlier_count = 0;
  double sum_squared = 0.0;
  for (int w = 0; w < threads; ++w) {
    inlier_count += inliers[w];
    sum_squared += sums[w];
  }
  result.fitness = static_cast<double>(inlier_count) / static_cast<double>(scene.size());
  result.inlier_rmse_m =
      inlier_count > 0 ? std::sqrt(sum_squared / static_cast<double>(inlier_count)) : 0.0;

  // Overlap in the world frame: the scene stays where it is, the model samples move.
  const VoxelBuckets scene_buckets(scene, max_correspondence_m);
  const Pose T_world_part = T_part_world.inverse();
  std::vector<std::size_t> covered(static_cast<std::size_t>(threads), 0);
  parallelFor(model.points.size(), threads, [&](std::size_t begin, std::size_t end, int worker) {
    std::size_t count = 0;
    for (std::size_t j = begin; j < end; ++j)
      if (scene_buckets.anyWithin(T_world_part * model.points[j])) ++count;
    covered[worker] = count;
  });
  std::size_t covered_count = 0;
  for (const std::size_t c : covered) covered_count += c;
  result.overlap = static_cast<double>(covered_count) / static_cast<double>(model.points.size());
}

void validateSchedule(const std::vector<IcpLevel>& schedule, const std::string& prefix) {
  const auto error = [&](const std::string& key, const std::string& rule, double value) {
    return ConfigError(rule + ", got " + std::to_string(value),
                       Location{"", std::nullopt, prefix + "." + key});
  };
  if (schedule.empty())
    throw ConfigError("must hold at least one level", {"", std::nullopt, prefix + ".schedule"});
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    const std::string level = "schedule[" + std::to_string(i) + "].";
    if (!(std::isfinite(schedule[i].voxel_m) && schedule[i].voxel_m >= 0.0))
      throw error(level + "voxel_m", "must be >= 0", schedule[i].voxel_m);
    if (!(std::isfinite(schedule[i].max_correspondence_m) &&
          schedule[i].max_correspondence_m > 0.0))
      throw error(level + "max_correspondence_m", "must be > 0", schedule[i].max_correspondence_m);
  }
}

}  // namespace cellmap::alignment
