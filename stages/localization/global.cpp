// GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads when PCL's SVD transformation
// estimation instantiates Eigen::umeyama for float (a known GCC/Eigen issue); the state must be set
// before Eigen is first included, as the warning is located in the inlined header code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif

#include "stages/localization/global.hpp"

#include "stages/localization/alignment_support.hpp"

#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <unordered_map>

#include "pipeline/core/error.hpp"
#include "stages/localization/scene_prep.hpp"

namespace cellmap {
namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;

template <typename T>
ConfigError optionError(const std::string& key, const std::string& rule, T value) {
  return ConfigError(rule + ", got " + std::to_string(value),
                     Location{"", std::nullopt, "global." + key});
}

void requirePositive(const std::string& key, double value) {
  if (!(std::isfinite(value) && value > 0.0))
    throw optionError(key, "must be a finite value > 0", value);
}

pcl::PointNormal toPcl(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  pcl::PointNormal q;
  q.x = static_cast<float>(p.x());
  q.y = static_cast<float>(p.y());
  q.z = static_cast<float>(p.z());
  q.normal_x = static_cast<float>(n.x());
  q.normal_y = static_cast<float>(n.y());
  q.normal_z = static_cast<float>(n.z());
  return q;
}

/// PCA normals of the points (radius neighbourhood), NaN where there are too few neighbours.
pcl::PointCloud<pcl::Normal> pcaNormals(const std::vector<Eigen::Vector3d>& points, double radius_m,
                                        const Eigen::Vector3d& viewpoint) {
  auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  xyz->reserve(points.size());
  for (const Eigen::Vector3d& p : points)
    xyz->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                 static_cast<float>(p.z())));
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud(xyz);
  estimation.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  estimation.setRadiusSearch(radius_m);
  estimation.setViewPoint(static_cast<float>(viewpoint.x()), static_cast<float>(viewpoint.y()),
                          static_cast<float>(viewpoint.z()));
  pcl::PointCloud<pcl::Normal> normals;
  estimation.compute(normals);
  return normals;
}

bool finite(const pcl::Normal& n) {
  return std::isfinite(n.normal_x) && std::isfinite(n.normal_y) && std::isfinite(n.normal_z);
}

/// One model sample per voxel (the first), with a PCA normal estimated like the scene's (so that
/// features compare alike at edges), turned outwards like the sample's face normal.
Cloud::Ptr downsampleModel(const SampledModel& model, const GlobalOptions& options) {
  std::vector<Eigen::Vector3d> points, face_normals;
  for (const std::size_t i : alignment::firstPerVoxel(model.points, options.voxel_m)) {
    points.push_back(model.points[i]);
    face_normals.push_back(model.normals[i]);
  }
  const pcl::PointCloud<pcl::Normal> normals =
      pcaNormals(points, options.normal_radius_m, Eigen::Vector3d::Zero());
  auto cloud = pcl::make_shared<Cloud>();
  for (std::size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector3d n = face_normals[i];
    if (finite(normals[i])) {
      const Eigen::Vector3d pca(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
      n = pca.dot(n) < 0.0 ? -pca : pca;
    }
    pcl::PointNormal q = toPcl(points[i], n);
    q.curvature = finite(normals[i]) ? normals[i].curvature : 0.0f;
    cloud->push_back(q);
  }
  return cloud;
}

/// Points with unit normals: the scene's turned towards the sensor, the model's outwards; for the
/// scene also the unit direction towards the sensor from each point.
struct Oriented {
  std::vector<Eigen::Vector3d> points, normals, to_sensor;
};

Oriented oriented(const Cloud& cloud) {
  Oriented out;
  for (const pcl::PointNormal& p : cloud) {
    out.points.emplace_back(p.x, p.y, p.z);
    out.normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
  }
  return out;
}

/// Voxel centroids of the scene with PCA normals turned towards the sensor: towards each point's
/// own sensor origin where those are given (averaged over the voxel), else towards the viewpoint.
/// The directions towards the sensor go into `to_sensor`, one per point of the cloud.
Cloud::Ptr prepareSceneCloud(const std::vector<Eigen::Vector3d>& scene,
                             const std::vector<Eigen::Vector3d>& origins,
                             const GlobalOptions& options,
                             std::vector<Eigen::Vector3d>& to_sensor) {
  std::vector<Eigen::Vector3d> towards;
  if (!origins.empty()) {
    towards.reserve(scene.size());
    for (std::size_t i = 0; i < scene.size(); ++i)
      towards.push_back((origins[i] - scene[i]).normalized());
  }
  std::vector<Eigen::Vector3d> view;
  const std::vector<Eigen::Vector3d> points =
      alignment::voxelAverage(scene, options.voxel_m, towards, view);
  const pcl::PointCloud<pcl::Normal> normals =
      pcaNormals(points, options.normal_radius_m, options.scene_viewpoint);
  auto cloud = pcl::make_shared<Cloud>();
  to_sensor.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const pcl::Normal& n = normals[i];
    if (!finite(n)) continue;  // too few neighbours for a normal
    Eigen::Vector3d normal(n.normal_x, n.normal_y, n.normal_z);
    const Eigen::Vector3d sensor_direction =
        view.empty() ? Eigen::Vector3d(options.scene_viewpoint - points[i]) : view[i];
    if (!view.empty() && normal.dot(view[i]) < 0.0) normal = -normal;
    cloud->push_back(toPcl(points[i], normal));
    to_sensor.push_back(sensor_direction.normalized());
  }
  return cloud;
}

/// The most curved `fraction` of the cloud's points (edges and corners: flat faces all look alike
/// to FPFH), thinned to one per voxel of voxel_m (the first) if that is > 0.
Cloud::Ptr keypoints(const Cloud::Ptr& cloud, double voxel_m, double fraction) {
  std::vector<float> curvature;
  for (const pcl::PointNormal& p : *cloud) curvature.push_back(p.curvature);
  float bar = -1.0f;
  if (fraction < 1.0 && !curvature.empty()) {
    const auto nth =
        curvature.begin() +
        static_cast<std::ptrdiff_t>((1.0 - fraction) * static_cast<double>(curvature.size()));
    std::nth_element(curvature.begin(), nth, curvature.end());
    bar = *nth;
  }
  std::vector<Eigen::Vector3d> points;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if ((*cloud)[i].curvature >= bar) {
      points.emplace_back((*cloud)[i].x, (*cloud)[i].y, (*cloud)[i].z);
      index.push_back(i);
    }
  auto out = pcl::make_shared<Cloud>();
  if (voxel_m <= 0.0) {
    for (const std::size_t i : index) out->push_back((*cloud)[i]);
  } else {
    for (const std::size_t k : alignment::firstPerVoxel(points, voxel_m))
      out->push_back((*cloud)[index[k]]);
  }
  return out;
}

/// FPFH features at the keypoints, over the neighbourhoods of the whole cloud.
Features::Ptr fpfh(const Cloud::Ptr& points, const Cloud::Ptr& surface, double radius_m) {
  pcl::FPFHEstimationOMP<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> estimation;
  estimation.setInputCloud(points);
  estimation.setSearchSurface(surface);
  estimation.setInputNormals(surface);
  estimation.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointNormal>>());
  estimation.setRadiusSearch(radius_m);
  auto features = pcl::make_shared<Features>();
  estimation.compute(*features);
  return features;
}

/// The nearest model point (part frame) to q within max_squared whose normal is within 60 degrees
/// of n, or -1. The sign matters: the inside and outside of a thin wall do not match each other.
int compatibleNearest(const alignment::KdTree& model_tree, const Oriented& model,
                      const Eigen::Vector3d& q, const Eigen::Vector3d& n, double max_squared,
                      std::vector<int>& neighbours) {
  constexpr int kCandidates = 8;
  model_tree.nearestK(q, kCandidates, neighbours);
  for (const int j : neighbours) {
    const auto index = static_cast<std::size_t>(j);
    if ((model.points[index] - q).squaredNorm() > max_squared) break;
    if (model.normals[index].dot(n) >= 0.5) return j;
  }
  return -1;
}

/// Point-to-point ICP of the scene onto the model from T_world_part: each scene point is matched
/// to its nearest compatible model point within max_m, the pose is re-estimated in closed form
/// (Umeyama), for a fixed number of iterations or until it settles.
Pose refine(const Oriented& scene, const alignment::KdTree& model_tree, const Oriented& model,
            Pose T_world_part, double max_m, int iterations) {
  std::vector<int> match(scene.points.size());
  for (int it = 0; it < iterations; ++it) {
    const Pose T_part_world = T_world_part.inverse();
    alignment::parallelFor(scene.points.size(), alignment::threadCount(0),
                           [&](std::size_t begin, std::size_t end, int) {
                             std::vector<int> neighbours;
                             for (std::size_t i = begin; i < end; ++i)
                               match[i] = compatibleNearest(
                                   model_tree, model, T_part_world * scene.points[i],
                                   T_part_world.linear() * scene.normals[i], max_m * max_m,
                                   neighbours);
                           });
    const auto matched = static_cast<Eigen::Index>(
        std::count_if(match.begin(), match.end(), [](int m) { return m >= 0; }));
    if (matched < 3) break;
    Eigen::Matrix3Xd a(3, matched), b(3, matched);
    Eigen::Index column = 0;
    for (std::size_t i = 0; i < scene.points.size(); ++i)
      if (match[i] >= 0) {
        a.col(column) = model.points[static_cast<std::size_t>(match[i])];
        b.col(column++) = scene.points[i];
      }
    Pose next;
    next.matrix() = Eigen::umeyama(a, b, false);
    const bool settled =
        translationDistance(next, T_world_part) < 1e-5 && rotationAngle(next, T_world_part) < 1e-5;
    T_world_part = next;
    if (settled) break;
  }
  return T_world_part;
}

/// Fraction of the scene points within max_m of a compatible point of the model placed by
/// T_world_part.
double fitness(const Oriented& scene, const alignment::KdTree& model_tree, const Oriented& model,
               const Pose& T_world_part, double max_m) {
  const Pose T_part_world = T_world_part.inverse();
  std::size_t inliers = 0;
  std::vector<int> neighbours;
  for (std::size_t i = 0; i < scene.points.size(); ++i)
    if (compatibleNearest(model_tree, model, T_part_world * scene.points[i],
                          T_part_world.linear() * scene.normals[i], max_m * max_m, neighbours) >= 0)
      ++inliers;
  return scene.points.empty()
             ? 0.0
             : static_cast<double>(inliers) / static_cast<double>(scene.points.size());
}

/// A model point facing the sensor at least this much (cos 75 degrees) is one it should see.
constexpr double kFacing = 0.26;

/// Fraction of the model's points that face the sensor (unit direction `to_sensor`, world) at
/// T_world_part and have a scene point within max_m.
double coverage(const Oriented& model, const alignment::KdTree& scene_tree,
                const Pose& T_world_part, const Eigen::Vector3d& to_sensor, double max_m) {
  std::size_t facing = 0, seen = 0;
  double squared = 0.0;
  for (std::size_t i = 0; i < model.points.size(); ++i) {
    if ((T_world_part.linear() * model.normals[i]).dot(to_sensor) < kFacing) continue;
    ++facing;
    if (scene_tree.nearest(T_world_part * model.points[i], max_m * max_m, &squared) >= 0) ++seen;
  }
  return facing == 0 ? 0.0 : static_cast<double>(seen) / static_cast<double>(facing);
}

/// The unit mean of the directions.
Eigen::Vector3d meanDirection(const std::vector<Eigen::Vector3d>& directions) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& d : directions) sum += d;
  return sum.norm() > 0.0 ? Eigen::Vector3d(sum.normalized()) : Eigen::Vector3d::UnitZ();
}

/// Connected pieces of the points: two points nearer than `tolerance` are connected. Pieces in
/// order of their first point, each in point order (deterministic).
std::vector<std::vector<std::size_t>> segmentsOf(const std::vector<Eigen::Vector3d>& points,
                                                 double tolerance) {
  const auto cell = [tolerance](const Eigen::Vector3d& p) {
    return Eigen::Vector3i((p / tolerance).array().floor().cast<int>());
  };
  const auto key = [](const Eigen::Vector3i& c) {
    constexpr std::int64_t kBits = 21, kMask = (std::int64_t{1} << kBits) - 1;
    return ((std::int64_t{c.x()} & kMask) << (2 * kBits)) |
           ((std::int64_t{c.y()} & kMask) << kBits) | (std::int64_t{c.z()} & kMask);
  };
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < points.size(); ++i) cells[key(cell(points[i]))].push_back(i);
  const double squared = tolerance * tolerance;
  std::vector<int> label(points.size(), -1);
  std::vector<std::vector<std::size_t>> out;
  for (std::size_t seed = 0; seed < points.size(); ++seed) {
    if (label[seed] >= 0) continue;
    const int id = static_cast<int>(out.size());
    std::vector<std::size_t> piece{seed}, stack{seed};
    label[seed] = id;
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      const Eigen::Vector3i c = cell(points[i]);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto found = cells.find(key(c + Eigen::Vector3i(dx, dy, dz)));
            if (found == cells.end()) continue;
            for (const std::size_t j : found->second)
              if (label[j] < 0 && (points[j] - points[i]).squaredNorm() < squared) {
                label[j] = id;
                piece.push_back(j);
                stack.push_back(j);
              }
          }
    }
    std::sort(piece.begin(), piece.end());
    out.push_back(std::move(piece));
  }
  return out;
}

/// Principal axes of points (columns, the largest spread first, right-handed), their centroid
/// and their extent along each axis.
struct Frame {
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();
};

Frame principalFrame(const std::vector<Eigen::Vector3d>& points) {
  Frame f;
  for (const Eigen::Vector3d& p : points) f.centroid += p;
  f.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points)
    covariance += (p - f.centroid) * (p - f.centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  for (int k = 0; k < 3; ++k) f.axes.col(k) = solver.eigenvectors().col(2 - k);
  f.axes.col(2) = f.axes.col(0).cross(f.axes.col(1));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = f.axes.transpose() * (p - f.centroid);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  f.extent = hi - lo;
  return f;
}

/// The 24 rotations that put the model frame's axes on the segment frame's, each axis on one of
/// the other's, either way round.
std::vector<Eigen::Matrix3d> axisRotations(const Eigen::Matrix3d& model_axes,
                                           const Eigen::Matrix3d& segment_axes) {
  std::vector<Eigen::Matrix3d> out;
  std::array<int, 3> order{0, 1, 2};
  do {
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
      for (int k = 0; k < 3; ++k) P(order[k], k) = (signs >> k & 1) ? -1.0 : 1.0;
      const Eigen::Matrix3d R = segment_axes * P * model_axes.transpose();
      if (R.determinant() > 0.0) out.push_back(R);
    }
  } while (std::next_permutation(order.begin(), order.end()));
  return out;
}

/// Method Segments: for each scene piece of the part's size, the model's principal axes put on
/// the piece's in each of the 24 ways, the model's sensor-facing points centred on the piece, and
/// refined by ICP on the piece from a fifth of its size down to the inlier distance.
std::vector<Hypothesis> segmentHypotheses(const Oriented& scene, const Oriented& model,
                                          const alignment::KdTree& model_tree,
                                          const GlobalOptions& options, int& segments_tried,
                                          const ProgressCallback& progress) {
  const alignment::KdTree scene_tree(scene.points);
  const Frame model_frame = principalFrame(model.points);
  const double largest = 1.5 * model_frame.extent.maxCoeff();
  std::vector<Hypothesis> out;
  segments_tried = 0;
  const std::vector<std::vector<std::size_t>> pieces =
      segmentsOf(scene.points, options.segment_tolerance_m);
  ProgressTicker ticker(progress, pieces.size(), "segments", 1);
  for (const std::vector<std::size_t>& piece : pieces) {
    ticker.tick();
    if (piece.size() < static_cast<std::size_t>(options.min_segment_points)) continue;
    Oriented segment;
    for (const std::size_t i : piece) {
      segment.points.push_back(scene.points[i]);
      segment.normals.push_back(scene.normals[i]);
      segment.to_sensor.push_back(scene.to_sensor[i]);
    }
    const Frame frame = principalFrame(segment.points);
    if (frame.extent.maxCoeff() > largest) continue;
    ++segments_tried;
    const Eigen::Vector3d to_sensor = meanDirection(segment.to_sensor);
    for (const Eigen::Matrix3d& R : axisRotations(model_frame.axes, frame.axes)) {
      Eigen::Vector3d facing_sum = Eigen::Vector3d::Zero();
      int facing = 0;
      for (std::size_t i = 0; i < model.points.size(); ++i)
        if ((R * model.normals[i]).dot(to_sensor) >= kFacing) {
          facing_sum += model.points[i];
          ++facing;
        }
      if (facing == 0) continue;
      Hypothesis h;
      h.T_world_part.linear() = R;
      h.T_world_part.translation() = frame.centroid - R * (facing_sum / facing);
      for (double d = 0.2 * frame.extent.maxCoeff(); d > 2.0 * options.inlier_distance_m; d *= 0.5)
        h.T_world_part =
            refine(segment, model_tree, model, h.T_world_part, d, options.refine_iterations);
      for (const double distance : {2.0, 1.0, 0.5})
        h.T_world_part = refine(segment, model_tree, model, h.T_world_part,
                                distance * options.inlier_distance_m, options.refine_iterations);
      h.fitness = fitness(segment, model_tree, model, h.T_world_part, options.inlier_distance_m);
      h.coverage =
          coverage(model, scene_tree, h.T_world_part, to_sensor, options.inlier_distance_m);
      h.score = h.fitness * h.coverage;
      out.push_back(h);
    }
  }
  return out;
}

/// Method Features: FPFH at the model's most curved points matched to the scene's by PCL's
/// SampleConsensusPrerejective, one pose per run that converged, each refined by ICP.
std::vector<Hypothesis> featureHypotheses(const Cloud::Ptr& scene_cloud,
                                          const Cloud::Ptr& model_cloud, const Oriented& scene,
                                          const Oriented& model,
                                          const alignment::KdTree& model_tree,
                                          const GlobalOptions& options,
                                          const ProgressCallback& progress) {
  const Features::Ptr scene_features = fpfh(scene_cloud, scene_cloud, options.feature_radius_m);
  const Cloud::Ptr model_keys =
      keypoints(model_cloud, options.keypoint_voxel_m, options.keypoint_fraction);
  const Features::Ptr model_features = fpfh(model_keys, model_cloud, options.feature_radius_m);

  pcl::SampleConsensusPrerejective<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33>
      prerejective;
  prerejective.setInputSource(model_keys);
  prerejective.setSourceFeatures(model_features);
  prerejective.setInputTarget(scene_cloud);
  prerejective.setTargetFeatures(scene_features);
  prerejective.setMaximumIterations(options.max_iterations);
  prerejective.setNumberOfSamples(3);
  prerejective.setCorrespondenceRandomness(options.correspondence_randomness);
  prerejective.setSimilarityThreshold(static_cast<float>(options.similarity_threshold));
  prerejective.setMaxCorrespondenceDistance(options.inlier_distance_m);
  prerejective.setInlierFraction(static_cast<float>(options.inlier_fraction));

  const alignment::KdTree scene_tree(scene.points);
  const Eigen::Vector3d to_sensor = meanDirection(scene.to_sensor);
  std::vector<Hypothesis> out;
  Cloud aligned;
  ProgressTicker ticker(progress, static_cast<std::uint64_t>(options.runs), "runs", 1);
  for (int run = 0; run < options.runs; ++run, ticker.tick()) {
    std::srand(options.seed + static_cast<unsigned>(run));
    prerejective.align(aligned);
    if (!prerejective.hasConverged()) continue;
    Hypothesis h;
    h.T_world_part.matrix() = prerejective.getFinalTransformation().cast<double>();
    // Re-orthonormalize the rotation after the float round trip.
    h.T_world_part.linear() = Eigen::Quaterniond(h.T_world_part.linear()).normalized().matrix();
    for (const double distance : {2.0, 1.0, 0.5})
      h.T_world_part = refine(scene, model_tree, model, h.T_world_part,
                              distance * options.inlier_distance_m, options.refine_iterations);
    h.fitness = fitness(scene, model_tree, model, h.T_world_part, options.inlier_distance_m);
    h.coverage = coverage(model, scene_tree, h.T_world_part, to_sensor, options.inlier_distance_m);
    h.score = h.fitness;
    out.push_back(h);
  }
  return out;
}

/// How far (m) the model placed by T_world_part reaches behind the plane (a, b, c, d), whose
/// normal points towards the sensor; 0 if it stays in front.
double depthBehind(const Oriented& model, const Pose& T_world_part, const Eigen::Vector4d& plane) {
  double deepest = 0.0;
  for (const Eigen::Vector3d& p : model.points)
    deepest = std::max(deepest, -(plane.head<3>().dot(T_world_part * p) + plane[3]));
  return deepest;
}

bool distinct(const Pose& a, const Pose& b, const GlobalOptions& options) {
  return translationDistance(a, b) > options.distinct_translation_m ||
         rotationAngle(a, b) > options.distinct_rotation_rad;
}

/// Distance of two poses in units of the distinctness thresholds.
double poseDistance(const Pose& a, const Pose& b, const GlobalOptions& options) {
  return translationDistance(a, b) / options.distinct_translation_m +
         rotationAngle(a, b) / options.distinct_rotation_rad;
}

}  // namespace

void GlobalOptions::validate() const {
  requirePositive("segment_tolerance", segment_tolerance_m);
  if (min_segment_points < 3)
    throw optionError("min_segment_points", "must be >= 3", min_segment_points);
  requirePositive("voxel", voxel_m);
  requirePositive("normal_radius", normal_radius_m);
  requirePositive("feature_radius", feature_radius_m);
  if (!(keypoint_fraction > 0.0 && keypoint_fraction <= 1.0))
    throw optionError("keypoint_fraction", "must be in (0, 1]", keypoint_fraction);
  if (!(std::isfinite(keypoint_voxel_m) && keypoint_voxel_m >= 0.0))
    throw optionError("keypoint_voxel", "must be a finite value >= 0", keypoint_voxel_m);
  if (!scene_viewpoint.allFinite())
    throw ConfigError("must be a finite point", Location{"", std::nullopt, "global.viewpoint"});
  if (max_iterations < 1) throw optionError("max_iterations", "must be >= 1", max_iterations);
  if (correspondence_randomness < 1)
    throw optionError("correspondence_randomness", "must be >= 1", correspondence_randomness);
  if (!(similarity_threshold >= 0.0 && similarity_threshold < 1.0))
    throw optionError("similarity_threshold", "must be in [0, 1)", similarity_threshold);
  requirePositive("inlier_distance", inlier_distance_m);
  if (!(inlier_fraction > 0.0 && inlier_fraction <= 1.0))
    throw optionError("inlier_fraction", "must be in (0, 1]", inlier_fraction);
  if (runs < 1) throw optionError("runs", "must be >= 1", runs);
  if (refine_iterations < 0)
    throw optionError("refine_iterations", "must be >= 0", refine_iterations);
  requirePositive("distinct_translation", distinct_translation_m);
  requirePositive("distinct_rotation", distinct_rotation_rad);
  if (!(ambiguity_tolerance >= 0.0 && ambiguity_tolerance < 1.0))
    throw optionError("ambiguity_tolerance", "must be in [0, 1)", ambiguity_tolerance);
}

std::size_t chooseNearBest(const std::vector<double>& scores, const std::vector<Pose>& poses,
                           const GlobalOptions& options, const std::optional<Pose>& nominal,
                           bool& ambiguous) {
  if (scores.empty() || scores.size() != poses.size())
    throw Error("chooseNearBest needs one pose per score, and at least one");
  const std::size_t best =
      static_cast<std::size_t>(std::max_element(scores.begin(), scores.end()) - scores.begin());
  const double bar = (1.0 - options.ambiguity_tolerance) * scores[best];
  std::size_t chosen = best;
  ambiguous = false;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    if (i == best || scores[i] < bar) continue;
    ambiguous = true;
    if (nominal &&
        poseDistance(poses[i], *nominal, options) < poseDistance(poses[chosen], *nominal, options))
      chosen = i;
  }
  return chosen;
}

GlobalResult alignGlobal(const std::vector<Eigen::Vector3d>& scene, const SampledModel& model,
                         const GlobalOptions& options, std::optional<Pose> nominal,
                         const std::vector<Eigen::Vector3d>& scene_origins,
                         const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  options.validate();
  if (scene.empty()) throw InputError("the scene is empty");
  if (model.points.empty() || model.points.size() != model.normals.size())
    throw InputError("the model has no samples or not one normal per sample");
  for (std::size_t i = 0; i < scene.size(); ++i)
    if (!scene[i].allFinite())
      throw InputError("scene point " + std::to_string(i) + " is not finite");
  for (std::size_t i = 0; i < model.points.size(); ++i)
    if (!model.points[i].allFinite() || !model.normals[i].allFinite())
      throw InputError("model sample " + std::to_string(i) + " is not finite");
  if (nominal && !nominal->matrix().allFinite()) throw InputError("the nominal pose is not finite");
  if (options.support_plane && !(options.support_plane->allFinite() &&
                                 std::abs(options.support_plane->head<3>().norm() - 1.0) < 1e-6))
    throw InputError("the support plane is not finite or its normal not a unit vector");
  if (!scene_origins.empty() && scene_origins.size() != scene.size())
    throw InputError(std::to_string(scene_origins.size()) + " sensor origins for " +
                     std::to_string(scene.size()) + " scene points");
  for (std::size_t i = 0; i < scene_origins.size(); ++i)
    if (!scene_origins[i].allFinite())
      throw InputError("sensor origin " + std::to_string(i) + " is not finite");

  GlobalResult result;
  std::vector<Eigen::Vector3d> to_sensor;
  const Cloud::Ptr scene_cloud = prepareSceneCloud(scene, scene_origins, options, to_sensor);
  const Cloud::Ptr model_cloud = downsampleModel(model, options);
  // Hypotheses are refined and scored on the downsampled clouds, the model in the part frame.
  const Oriented model_points = oriented(*model_cloud);
  std::vector<Hypothesis> found;
  if (scene_cloud->size() >= 3 && model_cloud->size() >= 3) {
    const alignment::KdTree model_tree(model_points.points);
    Oriented scene_points = oriented(*scene_cloud);
    scene_points.to_sensor = to_sensor;
    if (options.method == GlobalMethod::Segments)
      found = segmentHypotheses(scene_points, model_points, model_tree, options, result.segments,
                                progress);
    else
      found = featureHypotheses(scene_cloud, model_cloud, scene_points, model_points, model_tree,
                                options, progress);
  }
  std::optional<Eigen::Vector4d> plane = options.support_plane;
  if (plane && plane->head<3>().dot(meanDirection(to_sensor)) < 0.0) *plane = -*plane;
  for (const Hypothesis& h : found) {
    if (options.method == GlobalMethod::Segments && h.fitness < options.inlier_fraction) continue;
    if (plane && depthBehind(model_points, h.T_world_part, *plane) > options.inlier_distance_m)
      continue;
    // Keep the better of two hypotheses that are not distinct.
    bool merged = false;
    for (Hypothesis& other : result.hypotheses)
      if (!distinct(other.T_world_part, h.T_world_part, options)) {
        if (h.score > other.score) other = h;
        merged = true;
        break;
      }
    if (!merged) result.hypotheses.push_back(h);
  }

  std::sort(result.hypotheses.begin(), result.hypotheses.end(),
            [](const Hypothesis& a, const Hypothesis& b) { return a.score > b.score; });
  if (!result.hypotheses.empty()) {
    result.found = true;
    std::vector<double> scores;
    std::vector<Pose> poses;
    for (const Hypothesis& h : result.hypotheses) {
      scores.push_back(h.score);
      poses.push_back(h.T_world_part);
    }
    const Hypothesis& chosen =
        result.hypotheses[chooseNearBest(scores, poses, options, nominal, result.ambiguous)];
    result.T_world_part = chosen.T_world_part;
    result.fitness = chosen.fitness;
    result.coverage = chosen.coverage;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

std::string describeAmbiguity(const GlobalResult& result, const Pose& written, bool nominal_given) {
  if (!result.ambiguous) return {};
  const auto& hs = result.hypotheses;
  std::size_t chosen = 0;
  for (std::size_t i = 1; i < hs.size(); ++i)
    if (translationDistance(hs[i].T_world_part, written) <
        translationDistance(hs[chosen].T_world_part, written))
      chosen = i;
  std::string others;
  int listed = 0;
  for (std::size_t i = 0; i < hs.size() && listed < 3; ++i) {
    if (i == chosen) continue;
    char other[128];
    std::snprintf(other, sizeof other, "%s%.1f mm and %.1f deg from it (fitness %.3f)",
                  listed++ ? ", " : "", translationDistance(hs[i].T_world_part, written) * 1e3,
                  rotationAngle(hs[i].T_world_part, written) * 180.0 / M_PI, hs[i].fitness);
    others += other;
  }
  return std::string("AMBIGUOUS: wrote ") +
         (nominal_given ? "the near-best pose nearest the nominal pose (--nominal)"
                        : "the best-scoring pose (give --nominal to choose by the cell layout)") +
         (others.empty() ? "" : "; the other poses found lie " + others);
}

}  // namespace cellmap
