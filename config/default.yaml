# The default pipeline: the shipped simulated scan of a box on a EUR pallet (datasets/box_on_pallet,
# the seed paper's experiment) -> a world-frame cloud, its stray returns removed -> an OctoMap at
# the paper's 3.2 mm -> the box localized against its CAD mesh -> the Multimap around the paper's
# first test case -> that path checked for the shipped robot (cellmap_arm: reach, collisions,
# self-collision): the run's verdict. config/paper_case1.yaml is the paper's experiment exactly
# (the stray returns kept: its path check fails).
# tools/run.sh runs it; outputs go to out/default/. Keys: `cellmap stages`; format: config/README.md.
name: default
dataset: ../datasets/box_on_pallet
output: ../out/default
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

  # The recording's stray returns (the sensor's multiple reflections, 0.2 % of the points):
  # isolated points in free space. Kept, each becomes an occupied voxel that the Multimap, which
  # loses no occupied space, turns into a 25.6 mm one beside the path, and the torch collides.
  - stage: filter.statistical_outlier
    mean_k: 20
    stddev_mul: 3.0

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
  # IK, and each state against the Multimap and itself -> path_check.json and the run's verdict
  # (report.json `verdict`, the last line, exit code 5 if not).
  - stage: plan.check_path
    robot: ../datasets/robots/cellmap_arm/robot.yaml
