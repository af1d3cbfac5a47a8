# The seed paper's experiment for test case 1, exactly: the shipped recording with its stray returns
# kept (the paper filters nothing) -> an OctoMap at 3.2 mm -> the box localized -> the paper's
# Multimap 1 around case 1 -> that path checked for the shipped robot. Its verdict is "fail"
# (exit code 5): of 341 tool poses, 102 collide, with 25.6 mm Multimap voxels beside the path that
# stray returns made occupied (config/README.md, "What the default run reports").
# config/default.yaml is the same pipeline with the stray returns removed; there the path passes
# with 19 mm clearance on the same Multimap parameters.
name: paper_case1
dataset: ../datasets/box_on_pallet
output: ../out/paper_case1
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

  # Free space carved along each profile's true rays.
  - stage: map.octomap
    resolution: 3.2 mm

  # The paper's test case 1 (along the box's top edge), defined on the box's CAD model ...
  - stage: profiles.path
    file: ../datasets/box_on_pallet/paths/case1_edge.yaml

  # ... carried into the world by the box's pose: ICP of the scan against the box's mesh, from
  # the cell layout's nominal pose. Writes part_pose.yaml and path_world.yaml.
  - stage: localize.icp

  # The paper's Multimap 1 around that path: full 25.6 mm voxels within 70 mm of it, 51.2 mm
  # within 140 mm, 102.4 mm within 250 mm, 204.8 mm elsewhere.
  - stage: multimap.build
    radii: [70 mm, 140 mm, 250 mm]
    min_voxel: 40 mm
    max_voxel: 300 mm

  - stage: export.cloud
    files: [cloud.pcd]

  - stage: export.octree
    files: [map.bt, map.ot]

  - stage: export.multimap

  # Is the path feasible for the shipped robot? Tool poses every 1 mm along it (torch down),
  # IK, and each state against the Multimap and itself -> path_check.json and the run's verdict.
  - stage: plan.check_path
    robot: ../datasets/robots/cellmap_arm/robot.yaml
