format: cellmap-dataset/1
name: world_clouds
sensor:
  points_per_profile: 4
  units: m
  range: [10 mm, 2 m]
passes:
  - name: per_point
    cloud: cloud/world.pcd
    origins: per_point
  - name: trajectory
    cloud: cloud/world.pcd
    origins: trajectory
    trajectory: cloud/trajectory.tum
    time_field: time
  - name: fixed
    cloud: cloud/world.pcd
    origins: fixed
    origin: [0 m, 0 m, 500 mm]
  - name: none
    cloud: cloud/world.pcd
    origins: none
  - name: pass_0
    profiles: pass_0/profiles.pcd
    stamps: pass_0/stamps.csv
    poses: pass_0/poses.tum
calibration:
  poses: sensor
