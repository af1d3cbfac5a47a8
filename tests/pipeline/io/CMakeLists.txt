# cellmap's own file readers (pipeline/io), checked against what PCL and Assimp read on the same
# files (PCL's writers, cellmap's export.cloud, the shipped and shared recordings and meshes).
# Assimp is used here only: no command hands it a user's file.
cellmap_test(test_io
  SOURCES test_pcd.cpp test_mesh_readers.cpp test_mesh_libraries.cpp
  DEPS cellmap::io cellmap::export assimp::assimp pcl_io pcl_common)
target_include_directories(test_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
