# The default pipeline prepared for planning: the same scan, map and localization as
# config/default.yaml, but the recording's stray returns removed by filter.radius_outlier
# (default.yaml uses filter.statistical_outlier) and the Multimap at the map's own 3.2 mm within
# 70 mm of the path (the paper's 25.6 mm innermost voxels swallow a seam 20 mm above the box's
# edge). Its path check (path_check.json) finds the path feasible for cellmap_arm with more room
# than default.yaml's; paper_case1.yaml's, with the stray returns kept, finds the stray voxels.
# Outputs go to out/planning/.
name: planning
dataset: ../datasets/box_on_pallet
output: ../out/planning
stages:
  # Every pass's profiles at their interpolated sensor poses, in the world frame.
  - stage: profiles.load

  # The cell around the pallet: the floor beyond it carries nothing the planner needs here.
  - stage: filter.crop_box
    min: [-0.9 m, -0.7 m, -0.05 m]
    max: [0.9 m, 0.7 m, 1.0 m]

  # One point per millimetre voxel: the map is 3.2 mm, finer points add rays but no detail.
  - stage: filter.voxel_grid
    leaf_size: 1 mm

  # The recording's stray returns (multiple reflections) are single points far from any surface:
  # removed, so that they do not become obstacles on the path.
  - stage: filter.radius_outlier
    radius: 5 mm
    min_neighbours: 3

  # Free space carved along each profile's true rays.
  - stage: map.octomap
    resolution: 3.2 mm

  # The paper's test case 1 (along the box's top edge), defined on the box's CAD model ...
  - stage: profiles.path
    file: ../datasets/box_on_pallet/paths/case1_edge.yaml

  # ... carried into the world by the box's pose: ICP of the scan against the box's mesh, from
  # the cell layout's nominal pose. Writes part_pose.yaml and path_world.yaml.
  - stage: localize.icp

  # The paper's Multimap 1 radii around that path, its innermost voxel the map's own: 3.2 mm
  # voxels within 70 mm of it, 12.8 mm within 140 mm, 51.2 mm within 250 mm (the depths
  # interpolated evenly), 204.8 mm elsewhere.
  - stage: multimap.build
    radii: [70 mm, 140 mm, 250 mm]
    min_voxel: 3.2 mm
    max_voxel: 300 mm

  - stage: export.cloud
    files: [cloud.pcd]

  - stage: export.octree
    files: [map.bt, map.ot]

  - stage: export.multimap

  # Is the path feasible for the shipped robot? Tool poses every 1 mm along it (torch down),
  # IK, and each state against the Multimap and itself -> path_check.json (warnings if not).
  - stage: plan.check_path
    robot: ../datasets/robots/cellmap_arm/robot.yaml
