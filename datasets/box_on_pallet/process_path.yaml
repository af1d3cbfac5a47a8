# The process path of the default dataset, in the box's frame (origin at the centre of its bottom
# face, z up, x along its 400 mm side). Test case 1 of the seed paper: along the top edge of the
# -y wall, 20 mm above the rim. Test case 2: over and down into the box.
frame: part
units: m
waypoints:
  - {position: [-0.170, -0.145, 0.270]}
  - {position: [0.170, -0.145, 0.270], tolerance: 0.002}   # along the top edge
  - {position: [0.000, 0.000, 0.320], tolerance: 0.010}    # over the box
  - {position: [0.000, 0.000, 0.080], tolerance: 0.002}    # into it, 70 mm above its floor
