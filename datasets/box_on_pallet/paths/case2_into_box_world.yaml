# case2_into_box.yaml carried into the world by the box's true pose (ground_truth.yaml), for
# Multimaps built before a localization stage places the part.
frame: world
units: m
waypoints:
  - {position: [0.040, -0.030, 0.464]}
  - {position: [0.040, -0.030, 0.224], tolerance: 0.002}
