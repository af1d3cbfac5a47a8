# Test case 1 of the seed paper: the tool moves along one top edge of the box — here the rim of
# its -y wall, 20 mm above it — in the box's own frame (origin at the centre of its bottom face).
frame: part
units: m
waypoints:
  - {position: [-0.170, -0.145, 0.270]}
  - {position: [0.170, -0.145, 0.270], tolerance: 0.002}
