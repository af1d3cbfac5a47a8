format: cellmap-dataset/1
name: tiny
sensor:
  vendor: test
  points_per_profile: 4
  units: m
  range: [50 mm, 1 m]
calibration:
  poses: flange
  T_flange_sensor: {position: [0.0, 0.0, 0.1], orientation: [0, 0, 0, 1]}
  time_offset: 0.01 s
passes:
  - name: pass_0
    profiles: pass_0/profiles.pcd
    stamps: pass_0/stamps.csv
    poses: pass_0/poses.tum
  - name: pass_1
    profiles: pass_1/profiles.pcd
    stamps: pass_1/stamps.csv
    poses: pass_1/poses.tum
part:
  mesh: part/part.stl
  units: mm
  nominal_pose: part/nominal_pose.yaml
process_path: process_path.yaml
ground_truth: ground_truth.yaml
