# case1_edge.yaml carried into the world by the box's true pose (ground_truth.yaml: 8 deg about z,
# at [0.04, -0.03, 0.144]), for Multimaps built before a localization stage places the part.
frame: world
units: m
waypoints:
  - {position: [-0.108165, -0.197248, 0.414]}
  - {position: [0.228526, -0.149929, 0.414], tolerance: 0.002}
