# Written by the cellmap scan simulator from scene.yaml (seed 20261213). Format: datasets/README.md.
format: cellmap-dataset/1
name: box_on_pallet
sensor:
  vendor: "cellmap-sim"
  model: "line-laser 400"
  points_per_profile: 400
  units: m
calibration:
  poses: flange
  T_flange_sensor: {position: [0, 0.05, 0.15], orientation: [0, 0, 0.707106781187, 0.707106781187]}
  time_offset: 0.013700
passes:
  - name: pass_0
    profiles: pass_0/profiles.pcd
    stamps: pass_0/stamps.csv
    poses: pass_0/poses.tum
  - name: pass_1
    profiles: pass_1/profiles.pcd
    stamps: pass_1/stamps.csv
    poses: pass_1/poses.tum
  - name: pass_2
    profiles: pass_2/profiles.pcd
    stamps: pass_2/stamps.csv
    poses: pass_2/poses.tum
  - name: pass_3
    profiles: pass_3/profiles.pcd
    stamps: pass_3/stamps.csv
    poses: pass_3/poses.tum
part:
  mesh: part/part.stl
  units: m
  nominal_pose: part/nominal_pose.yaml
process_path: process_path.yaml
ground_truth: ground_truth.yaml
