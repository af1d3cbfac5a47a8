# `cellmap localize` settings for a sparse single-view scan of a part lying among clutter, with
# an open CAD mesh: the SICK sensor-housing scene of ../shared/data/sick_pointcloud_matching
# (where that folder exists beside the checkout; see config/README.md):
#
#   cellmap localize ../shared/data/sick_pointcloud_matching/data.ply \
#     ../shared/data/sick_pointcloud_matching/V2D63xModel.ply --units mm --initial global \
#     --viewpoint 0 0 944 --config config/localize_sick_housing.yaml -o sick_pose.yaml
#
# The scan: one time-of-flight view from about (0, 0, 944) mm, a few hundred points on the part,
# 1-2 mm noise. The mesh: the housing's lens side only, no back, while the housing lies lens-down
# and shows the sensor exactly the back the mesh lacks; fill_openings closes it.
initial: global
global_method: segments                 # pieces of the scan of the part's size (sparse scans)
global_search_box: [-130 mm, -60 mm, 300 mm, 130 mm, 300 mm, 500 mm]  # the table in front
global_voxel: 4 mm
global_normal_radius: 12 mm
global_inlier_distance: 5 mm
global_segment_tolerance: 10 mm
fill_openings: true                     # the mesh has no back
sample_spacing: 1 mm
plane_distance: 15 mm                   # the table and the points just above it
plane_max_angle: 30 deg
crop_margin: 15 mm
level_voxels: [0 mm, 0 mm]              # every scan point: there are few
level_correspondences: [10 mm, 5 mm]
inlier_distance: 5 mm
convergence_translation: 0.01 mm
convergence_rotation: 0.01 deg
min_fitness: 0.7
max_rmse: 2.5 mm
