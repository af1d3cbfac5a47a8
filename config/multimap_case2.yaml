# Test case 2 of the seed paper: the tool moves from above the box down into it.
# The map of the default pipeline, then the paper's three Multimap parametrizations around the
# path (section 4): Multimap 1: radii 70/140/250 mm, min voxel 40 mm, max 300 mm; Multimap 2:
# one area of 140 mm, same sizes; Multimap 3: radii 100/250 mm, max 150 mm. Writes
# out/multimap_case2/. The comparison with the paper's Table 1: config/paper_experiment.md.
name: multimap_case2
dataset: ../datasets/box_on_pallet
output: ../out/multimap_case2
stages:
  - stage: profiles.load
  - stage: filter.crop_box
    min: [-0.9 m, -0.7 m, -0.05 m]
    max: [0.9 m, 0.7 m, 1.0 m]
  - stage: filter.voxel_grid
    leaf_size: 1 mm
  - stage: map.octomap
    resolution: 3.2 mm

  # The path in the world (the part-frame path at the box's true pose, until localization).
  - stage: profiles.path
    file: ../datasets/box_on_pallet/paths/case2_into_box_world.yaml

  - stage: multimap.build
    output: multimap1
    radii: [70 mm, 140 mm, 250 mm]
    min_voxel: 40 mm
    max_voxel: 300 mm
  - stage: multimap.build
    output: multimap2
    radii: [140 mm]
    min_voxel: 40 mm
    max_voxel: 300 mm
  - stage: multimap.build
    output: multimap3
    radii: [100 mm, 250 mm]
    min_voxel: 40 mm
    max_voxel: 150 mm

  - stage: export.octree
    files: [map.bt]
  - stage: export.multimap
    input: multimap1
    prefix: multimap1
  - stage: export.multimap
    input: multimap2
    prefix: multimap2
  - stage: export.multimap
    input: multimap3
    prefix: multimap3
