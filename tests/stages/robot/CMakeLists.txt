# The robot model: URDF chains, convex meshes, ROBOT.yaml, FK, OPW IK, self-collision; on the
# shipped cellmap_arm and, where ../shared/data/robots is present, the ROS-Industrial KUKA and ABB.
cellmap_test(test_robot
  SOURCES
    robot_fixtures.cpp
    test_convex_mesh.cpp
    test_urdf_chain.cpp
    test_robot_yaml.cpp
    test_kinematics.cpp
    test_self_collision.cpp
    test_cellmap_arm.cpp
  DEPS cellmap::robot yaml-cpp)
