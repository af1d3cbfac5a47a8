# config/welding_cell.yaml's map of the large welding cell, never held whole: map.octomap writes
# its tiles as a tile folder (OUT/tiles/, README "Tile folders"), so that under
# `mpirun -np N` each rank holds only its own tiles (README "Bigger than one machine"). The map
# and the Multimap come from the folder, one tile at a time:
#   cellmap simulate datasets/welding_cell/scene.yaml -o /tmp/welding_cell
#   mpirun -np 4 cellmap run config/welding_cell_tiles.yaml -o /tmp/cell_tiles
#   cellmap merge /tmp/cell_tiles/tiles -o /tmp/cell_tiles/map.bt
#   cellmap multimap /tmp/cell_tiles/tiles --path datasets/welding_cell/paths/tee_seams.yaml \
#     -o /tmp/cell_tiles/multimap.bt
# tools/bench/scale/scale.sh runs these for 1, 2 and 4 ranks beside one process holding the map.
name: welding_cell_tiles
dataset: /tmp/welding_cell
output: ../out/welding_cell_tiles
stages:
  - stage: profiles.load

  - stage: filter.crop_box
    min: [-3.1 m, -2.1 m, -0.05 m]
    max: [3.1 m, 2.1 m, 2.5 m]

  - stage: map.octomap
    resolution: 3.2 mm
    method: tiled
    tile_depth: 10
    output: tiles
