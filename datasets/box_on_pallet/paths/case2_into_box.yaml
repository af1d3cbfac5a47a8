# Test case 2 of the seed paper: the tool moves from above the box down into it, to 70 mm above
# its inner floor — in the box's own frame (origin at the centre of its bottom face).
frame: part
units: m
waypoints:
  - {position: [0.000, 0.000, 0.320]}
  - {position: [0.000, 0.000, 0.080], tolerance: 0.002}
