# The large welding cell of datasets/welding_cell (6 m x 4 m, 35 M points) mapped at 3.2 mm: the
# scale test of "Bigger than one machine" in README.md. Its points are made at run time, never
# committed:
#   cellmap simulate datasets/welding_cell/scene.yaml -o /tmp/welding_cell
#   cellmap run config/welding_cell.yaml -o /tmp/welding_cell_map
# The poses are exact (a simulation): no registration; the cloud goes into the map as recorded,
# cropped to the fenced cell, so that the tree is what the scale table measures.
name: welding_cell
dataset: /tmp/welding_cell
output: ../out/welding_cell
stages:
  - stage: profiles.load

  - stage: filter.crop_box
    min: [-3.1 m, -2.1 m, -0.05 m]
    max: [3.1 m, 2.1 m, 2.5 m]

  - stage: map.octomap
    resolution: 3.2 mm
    method: tiled
    tile_depth: 10

  - stage: profiles.path
    file: ../datasets/welding_cell/paths/tee_seams.yaml

  - stage: multimap.build
    radii: [70 mm, 140 mm, 250 mm]
    min_voxel: 40 mm
    max_voxel: 300 mm

  - stage: export.octree
    files: [map.bt, map.ot]

  - stage: export.multimap
