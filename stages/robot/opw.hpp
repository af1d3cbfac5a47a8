#pragma once
/// Analytic kinematics of a 6-axis arm with an ortho-parallel base and a spherical wrist: the OPW
/// parameters of Brandstötter, Angerer and Hofbaur, "An analytical solution of the inverse
/// kinematics problem of industrial serial manipulators with an ortho-parallel basis and a
/// spherical wrist" (2014), in the convention of ROS-Industrial's opw_kinematics: the model's
/// angle is theta_i = sign_i * q_i - offset_i for the robot's joint value q_i.
///
/// Frames: the OPW base frame is the robot's base link (z up along axis 1), the end frame is the
/// flange (tool0: z along axis 6, c4 beyond the wrist centre).
#include <Eigen/Core>
#include <array>
#include <vector>

#include "pipeline/core/geometry.hpp"

namespace cellmap::robot {

using JointVector = Eigen::VectorXd;

/// The seven lengths (m) and the joint convention.
struct OpwParameters {
  double a1 = 0.0;  ///< axis 2's offset from axis 1, along the base's x
  double a2 = 0.0;  ///< the wrist's offset from the line through axes 2 and 3 (sign matters)
  double b = 0.0;   ///< lateral offset, along y
  double c1 = 0.0;  ///< axis 2's height above the base
  double c2 = 0.0;  ///< axis 2 to axis 3 (the upper arm)
  double c3 = 0.0;  ///< axis 3 to the wrist centre (the forearm)
  double c4 = 0.0;  ///< wrist centre to the flange
  std::array<double, 6> offsets{};                        ///< rad
  std::array<int, 6> sign_corrections{1, 1, 1, 1, 1, 1};  ///< +1 or -1
};

/// T_base_flange for the joint values q (6 of them).
[[nodiscard]] Pose opwForward(const OpwParameters& p, const JointVector& q);

/// Every arm configuration that puts the flange at T_base_flange: up to 8 (shoulder front/back x
/// elbow up/down x wrist flip), in joint values (sign and offset applied), each angle in
/// (-pi, pi]. Configurations the arm cannot reach are absent; none means out of reach. At a
/// wrist singularity (axis 5 at 0) axis 4 is set to 0 and axis 6 takes the whole turn.
[[nodiscard]] std::vector<JointVector> opwInverse(const OpwParameters& p,
                                                  const Pose& T_base_flange);

}  // namespace cellmap::robot
