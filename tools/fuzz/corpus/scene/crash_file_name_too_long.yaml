format: cellmap-scene/1
name: small
seed: 1
meshes:
  box:
    file: box.stl
    units: m
    T_world_box: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}
part:
  mesh: box
  process_path: process_path.yaÿÿÿÿÿÿÿfffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿml
sensor:
  point2]
max_rays: 1000000
