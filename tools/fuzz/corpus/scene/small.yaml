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
  process_path: process_path.yaml
sensor:
  points_per_profile: 16
  profile_rate_hz: 100
robot:
  pose_rate_hz: 50
passes:
  - sweep: line
    start: [-0.5, 0, 1]
    end: [0.5, 0, 1]
    speed_mm_s: 500
    sensor_z: [0, 0, -1]
    sensor_x: [0, 1, 0]
  - sweep: arc
    start: [-0.5, 0, 1]
    center: [0, 0, 1]
    angle: 1e9 deg
    speed_mm_s: 1e-9
    orientation: [0, 1, 0, 0]
max_rays: 1000000
