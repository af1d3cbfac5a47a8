#pragma once
/// A profile-wise filter for line-laser artefacts. Within one profile the points are put in ray
/// order (by the angle of their ray in the laser plane, seen from the emitter at the sensor
/// origin; DESIGN.md's sensor frame: z the range direction) and each short run of points is
/// compared with the surface on either side of it, extrapolated along the profile in angle:
///
/// (A run that lies within threshold of a side's line, or of that side's nearest point, stays.)
///   - a **spike**: the run jumps away in range from both sides while the two sides continue each
///     other (an isolated wrong return: a reflection, a speckle);
///   - a **mixed pixel**: the two sides lie on different surfaces (a range discontinuity, e.g.
///     an edge over the floor) and the run lies between them, on neither (the spot fell half on
///     each and the sensor averaged);
///   - an **isolated** point: no other point of its profile within max_gap along the line
///     (removed only when asked: a thin real object looks the same).
///
/// A slanted surface, however steep, continues its neighbours' line and stays. Every surviving
/// point keeps its profile (and so its sensor origin).
///
/// What it cannot tell apart: a steep face that shows max_run points or fewer between two other
/// surfaces (the side of a board or a rim, seen almost edge-on) looks exactly like a mixed pixel
/// and is removed. Measured on a clean simulation of datasets/box_on_pallet (no outliers, 0.15 mm
/// range noise), every removal of which is such a point at a convex edge: 0.42 % of the points
/// with threshold 1 mm and max_run 2, 0.19 % with max_run 1, 0.12 % with max_run 1 and 2 mm.
#include <cstddef>

#include "pipeline/core/sensor_cloud.hpp"

namespace cellmap {

/// Options of profileSpikes().
struct ProfileSpikeOptions {
  /// A run whose range (sensor z) differs from both sides' extrapolation by more than this (m)
  /// is an artefact; the sides "continue each other" when they differ by at most this.
  double threshold_m = 0.001;
  /// Longest run of consecutive points judged as one artefact (>= 1).
  int max_run = 2;
  /// Consecutive points farther apart than this across the laser line (m: their angle apart
  /// times the nearer range) are not neighbours: the profile is split there, and a piece of at
  /// most max_run points is isolated. (Across the rays only: at a depth jump neighbours are far
  /// apart in range, not in angle.)
  double max_gap_m = 0.005;
  /// Remove isolated points (pieces of at most max_run points between gaps) too.
  bool remove_isolated = false;

  /// Throws ConfigError naming the key if a value is out of range.
  void validate() const;
};

/// The kept points and what was removed.
struct ProfileSpikeResult {
  SensorCloud cloud;             ///< the kept points in input order; profiles and passes as input
  std::size_t spikes = 0;        ///< points removed as spikes
  std::size_t mixed_pixels = 0;  ///< points removed as mixed pixels at a range discontinuity
  std::size_t isolated = 0;      ///< points removed as isolated (remove_isolated only)
  std::size_t profiles = 0;      ///< profiles that had points
};

/// Runs the filter on every profile (the points of a profile need not be contiguous or in
/// order). Throws ConfigError for bad options and Error for an inconsistent cloud.
[[nodiscard]] ProfileSpikeResult profileSpikes(const SensorCloud& cloud,
                                               const ProfileSpikeOptions& options);

}  // namespace cellmap
