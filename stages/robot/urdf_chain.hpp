#pragma once
/// A URDF (read by Debian's liburdfdom) as a serial chain with collision shapes.
#include <filesystem>
#include <string>

#include "stages/robot/robot_model.hpp"

namespace cellmap::robot {

/// The chain from `base_link` (empty: the URDF's root) to `tip_link` (empty: the end of the
/// longest chain of movable joints below the base, e.g. tool0) as a RobotDescription with the
/// name, joints, links and tip filled in. Joints: revolute, continuous (limited to -pi..pi),
/// prismatic, fixed. Links off the chain that hang from it move with the chain link they hang
/// from (a movable joint there is held at 0, or at its limit nearest 0). Links outside the base
/// link's subtree are not part of the robot.
///
/// Collision geometry of each link, placed by its collision origin: <mesh> as a convex hull
/// (readConvexMesh; the path relative to the URDF, or absolute, or file://), <box>, <sphere>,
/// <cylinder> (as the prism cylinderPrism() that contains it).
///
/// Throws InputError naming the URDF (and the link and mesh) when it cannot be parsed, a mesh
/// file is missing, uses package:// or is not convex, or a joint is planar or floating; and with
/// the key `base_link` or `tip_link` when that link is unknown or the tip not below the base.
[[nodiscard]] RobotDescription readUrdfChain(const std::filesystem::path& urdf,
                                             const std::string& base_link = {},
                                             const std::string& tip_link = {});

}  // namespace cellmap::robot
