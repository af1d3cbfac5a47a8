# Collision shapes (header-only values shared by the robot model and the collision queries).
add_library(cellmap_collision_shapes INTERFACE)
add_library(cellmap::collision_shapes ALIAS cellmap_collision_shapes)
target_include_directories(cellmap_collision_shapes INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(cellmap_collision_shapes INTERFACE Eigen3::Eigen)
target_compile_features(cellmap_collision_shapes INTERFACE cxx_std_17)

# The collision queries: our octree engine (octree_collider) and FCL as the reference
# (fcl_reference), both over a plain octomap::OcTree. No pipeline, no PCL.
cellmap_library(collision
  SOURCES octree_collider.cpp convex_overlap.cpp fcl_reference.cpp
  PUBLIC_DEPS cellmap::collision_shapes cellmap::core cellmap::multimap octomap octomath fcl
    Eigen3::Eigen)
