# Registration between passes and the line-laser filters, on the shipped box on the pallet: the
# passes aligned to each other by point-to-plane ICP (the circle first: it sees every outer wall,
# so each later pass has surfaces of all three directions in common with what is aligned), the
# profiles cleaned of spikes and mixed pixels, outliers removed, then the OctoMap at 3.2 mm.
# `cellmap run config/registration.yaml`; outputs go to out/registration/. The per-pass
# corrections (mm, deg), fitness and RMSE are in report.json under the registration stage.
name: registration
dataset: ../datasets/box_on_pallet
output: ../out/registration
stages:
  # The circle first: the reference the others are aligned to.
  - stage: profiles.load
    passes: [pass_3, pass_0, pass_1, pass_2]

  # Each pass to the union of those before it; a pass that fails the gate stops the run.
  - stage: registration.icp
    reference: sequential
    voxel: 2 mm
    max_correspondence: 10 mm
    final_correspondence: 2 mm
    max_iterations: 30
    inlier_distance: 3 mm
    # The straight-down pass covers far more floor than the circle: only ~25 % of its points
    # have a circle point within 3 mm, so the gate sits below that.
    min_fitness: 0.15
    max_rmse: 0.5 mm
    on_failure: stop

  # Along each profile, before any voxel grid mixes profiles: spikes and mixed pixels.
  - stage: filter.profile_spikes
    threshold: 1 mm
    max_run: 2

  # What is left far from its neighbours (the sensor's stray returns in free space).
  - stage: filter.statistical_outlier
    mean_k: 20
    stddev_mul: 3

  - stage: filter.crop_box
    min: [-0.9 m, -0.7 m, -0.05 m]
    max: [0.9 m, 0.7 m, 1.0 m]

  - stage: filter.voxel_grid
    leaf_size: 1 mm

  - stage: map.octomap
    resolution: 3.2 mm

  - stage: export.cloud
    files: [cloud.pcd]

  - stage: export.octree
    files: [map.bt]
