#pragma once
/// Global (coarse) localization without a prior, by one of two hypothesis generators: FPFH features
/// on voxel-downsampled clouds and PCL's SampleConsensusPrerejective, run with several seeds; or
/// segments: the scene split into connected pieces, and for each piece of the part's size the 24
/// poses that put the model's principal axes on the piece's, each refined by ICP. Features need
/// a scan dense enough to tell edges from faces; segments work on sparse scans (a time-of-flight
/// camera's few hundred points on the part) of parts that stand apart once the support plane is
/// removed. Poses that fit about equally well
/// but lie far apart (a symmetric part) are reported as ambiguous; the nominal pose, when given,
/// then picks among them. The fine ICP (align() in icp.hpp) is run by the caller from the result.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "pipeline/core/progress_callback.hpp"
#include "stages/localization/model.hpp"

namespace cellmap {

enum class GlobalMethod { Features, Segments };

struct GlobalOptions {
  /// Where the hypotheses come from ("method").
  GlobalMethod method = GlobalMethod::Features;
  /// Segments: scene points (after the voxel average) nearer than this (m) are connected
  /// ("segment_tolerance").
  double segment_tolerance_m = 0.01;
  /// Segments: pieces with fewer points (after the voxel average) are not tried
  /// ("min_segment_points").
  int min_segment_points = 20;
  /// Voxel size (m) both clouds are downsampled to before features are computed ("voxel").
  double voxel_m = 0.004;
  /// Neighbourhood radius (m) of the scene normal estimate ("normal_radius").
  double normal_radius_m = 0.01;
  /// Neighbourhood radius (m) of the FPFH features ("feature_radius").
  double feature_radius_m = 0.02;
  /// The model's features are matched and its poses scored at one point per voxel of this size
  /// (m; 0: every downsampled point), over neighbourhoods of all its downsampled points: fewer,
  /// equally distinctive features make each RANSAC run cheaper ("keypoint_voxel").
  double keypoint_voxel_m = 0.008;
  /// Only the most curved this fraction of the model's downsampled points (edges, corners) are
  /// keypoints: the features of flat faces all look alike ("keypoint_fraction").
  double keypoint_fraction = 1.0;
  /// Where the sensor was (world, m): scene normals are turned towards it so that they point out
  /// of the surface, like the model's.
  Eigen::Vector3d scene_viewpoint = Eigen::Vector3d::Zero();
  /// The plane the part rests on, (a, b, c, d) with a x + b y + c z + d = 0 and (a, b, c) a unit
  /// vector (PreparedScene::plane), if known: a pose that puts a model point farther than
  /// inlier_distance_m behind it (on the side away from the sensor) is dropped, as the part
  /// cannot go through its support.
  std::optional<Eigen::Vector4d> support_plane;
  /// RANSAC iterations of one run ("max_iterations").
  int max_iterations = 10000;
  /// Each model point is matched to one of its this many nearest scene features, at random
  /// ("correspondence_randomness").
  int correspondence_randomness = 5;
  /// Edge-length similarity (0..1) a sample must have to be scored ("similarity_threshold").
  double similarity_threshold = 0.9;
  /// A model point within this distance (m) of a scene point is an inlier ("inlier_distance").
  double inlier_distance_m = 0.004;
  /// Fraction of the model points that must be inliers for a pose to be accepted
  /// ("inlier_fraction").
  double inlier_fraction = 0.15;
  /// Independent runs, each seeded with seed + run ("runs").
  int runs = 8;
  unsigned seed = 0;
  /// Each hypothesis is refined by this many point-to-point ICP iterations on the downsampled
  /// clouds (three times: within 2, 1 and 0.5 x inlier_distance_m, each scene point matched to
  /// the nearest model point whose normal agrees in sign, so the two sides of a thin wall are not
  /// confused) before it is scored ("refine_iterations").
  int refine_iterations = 30;
  /// Two hypotheses are distinct when they differ by more than this translation (m) ...
  double distinct_translation_m = 0.01;
  /// ... or rotation (rad) ("distinct_translation", "distinct_rotation").
  double distinct_rotation_rad = 0.1745;
  /// A distinct hypothesis whose score is at least (1 - this) times the best makes the result
  /// ambiguous ("ambiguity_tolerance").
  double ambiguity_tolerance = 0.1;

  /// Throws ConfigError naming the key (e.g. "global.voxel") and the rule.
  void validate() const;
};

/// One candidate pose and how well it fits.
struct Hypothesis {
  Pose T_world_part = Pose::Identity();
  /// Fraction of the downsampled scene points (with method Segments: of the segment's points)
  /// within inlier_distance_m of a model point whose normal agrees, at the refined pose.
  double fitness = 0.0;
  /// Fraction of the model's downsampled points that face the sensor at this pose and have a
  /// scene point within inlier_distance_m: how much of what should be seen was seen.
  double coverage = 0.0;
  /// What hypotheses are ranked by: fitness for method Features; fitness x coverage for
  /// Segments, where a small piece inside the model, or the model over a small piece, would
  /// otherwise fit perfectly.
  double score = 0.0;
  /// Where the caller refined the near-best hypotheses to choose among them (localizePart does
  /// when the search is ambiguous) and the fine stage ran from this pose: its fitness, and the
  /// scan points it explains (fitness x the points in its crop), which the choice compares.
  std::optional<double> fine_fitness;
  std::optional<std::size_t> fine_inliers;
};

struct GlobalResult {
  /// The chosen pose: the best fit, or among the near-best the one nearest the nominal pose.
  Pose T_world_part = Pose::Identity();
  double fitness = 0.0;
  double coverage = 0.0;
  /// Scene segments tried (method Segments).
  int segments = 0;
  /// At least one run found a pose.
  bool found = false;
  /// Distinct hypotheses fit about equally well (see GlobalOptions::ambiguity_tolerance).
  bool ambiguous = false;
  /// The distinct hypotheses found, best score first.
  std::vector<Hypothesis> hypotheses;
  /// Wall time of alignGlobal() (s).
  double seconds = 0.0;
};

/// Which of several candidate poses to take: the near-best are those whose score is at least
/// (1 - options.ambiguity_tolerance) times the highest; among them the one nearest the nominal
/// pose (translation and rotation in units of distinct_translation_m and distinct_rotation_rad),
/// or the highest without one. `ambiguous` says whether more than one is near-best. Scores and
/// poses are parallel and not empty.
[[nodiscard]] std::size_t chooseNearBest(const std::vector<double>& scores,
                                         const std::vector<Pose>& poses,
                                         const GlobalOptions& options,
                                         const std::optional<Pose>& nominal, bool& ambiguous);

/// Finds the part (model, part frame) in the scene (world frame, m) without a prior. Scene normals
/// are turned towards each point's sensor origin when `scene_origins` gives one per scene point
/// (a scan from several directions), else towards options.scene_viewpoint. Throws InputError on a
/// non-finite or empty scene or model, a non-finite nominal pose or origin, or an origin count
/// other than the point count, and ConfigError on invalid options. A part not found is reported
/// in the result (found = false). Seeds the C library's rand() (PCL's sampler draws from it): not
/// for concurrent use. `progress` counts the scene segments tried (method Segments) or the
/// sample-consensus runs (Features).
[[nodiscard]] GlobalResult alignGlobal(const std::vector<Eigen::Vector3d>& scene,
                                       const SampledModel& model, const GlobalOptions& options,
                                       std::optional<Pose> nominal = std::nullopt,
                                       const std::vector<Eigen::Vector3d>& scene_origins = {},
                                       const ProgressCallback& progress = {});

/// What an ambiguous result's report says after the pose it wrote: which pose that is (the
/// near-best nearest the nominal pose, or the best-scoring one without a nominal) and how far (mm,
/// deg) the other hypotheses lie from it, up to three, best first. The hypothesis nearest `written`
/// is the one written. Empty when the result is not ambiguous.
[[nodiscard]] std::string describeAmbiguity(const GlobalResult& result, const Pose& written,
                                            bool nominal_given);

}  // namespace cellmap
