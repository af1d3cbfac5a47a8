# The robot model of issue 6: URDF chain (liburdfdom) with convex collision meshes (cellmap::io),
# forward kinematics, OPW inverse kinematics, ROBOT.yaml, and self-collision (FCL).
cellmap_library(robot
  SOURCES
    opw.cpp
    robot_model.cpp
    convex_mesh.cpp
    urdf_chain.cpp
    robot_yaml.cpp
    self_collision.cpp
  PUBLIC_DEPS cellmap::core cellmap::collision_shapes
  PRIVATE_DEPS cellmap::pipeline urdfdom::urdfdom_model console_bridge::console_bridge cellmap::io
    fcl)
