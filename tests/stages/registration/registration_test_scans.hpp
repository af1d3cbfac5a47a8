#pragma once
/// Scans with a known robot pose error per pass, for the registration tests: the shipped
/// box_on_pallet recording (whose poses are the truth) with every pass moved by its own rigid
/// error (a simulated box on a pallet), and a small synthetic scene of two passes.
#include <cstdint>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "pipeline/core/sensor_cloud.hpp"

namespace cellmap::test {

/// A recording and the same recording with a pose error per pass.
struct PerturbedScan {
  SensorCloud truth;
  SensorCloud recorded;      ///< pass p moved by errors[p] (points and sensor poses)
  std::vector<Pose> errors;  ///< T_world_recorded_true of each pass
};

/// A rigid error of `translation_m` along and `rotation_rad` about seeded random directions.
[[nodiscard]] Pose randomPassError(double translation_m, double rotation_rad, unsigned seed);

/// The box on the pallet (the meshes of datasets/box_on_pallet) simulated in four passes that
/// each see walls of both horizontal directions, every pass then off by its own rigid error of
/// 1 mm and 0.1 deg (seeded directions); made once per test program in a temporary folder. (The
/// simulator's own pose_error acts in the flange frame, which a moving robot turns into a
/// non-rigid error in the world; a per-pass rigid error is what registration can undo exactly.)
[[nodiscard]] const PerturbedScan& boxOnPalletWithPoseErrors();

/// A floor with a box and a wedge on it (every degree of freedom constrained), sampled twice with
/// 0.05 mm noise as two passes of `profiles` profiles each; the second pass off by `error`.
[[nodiscard]] PerturbedScan twoPassScene(const Pose& error, int profiles = 60);

/// How far pass `pass` of `registered` ends from where it belongs: `frame` applied to its true
/// points and sensor poses (frame = the reference pass's own error, which registration keeps).
struct PassResidual {
  double max_point_m = 0.0;       ///< largest distance of a point from its true place
  double max_origin_m = 0.0;      ///< largest distance of a profile's sensor origin from its truth
  double max_rotation_rad = 0.0;  ///< largest angle of a sensor pose from its truth
  /// Largest change of a point in its own sensor frame (0 when points and poses moved together).
  double max_ray_change_m = 0.0;
};
[[nodiscard]] PassResidual passResidual(const SensorCloud& truth, const SensorCloud& registered,
                                        std::uint32_t pass, const Pose& frame);

}  // namespace cellmap::test
