# The weld seams of the tube tee on the left welding table (makeWeldingCell(): the table at
# (-1.7, 0.9) m, top at 0.85 m; the 60 mm square tube along x from z = 0.89 to 0.95 m, its branch
# along +y from y = 0.93 m): around the joint, along the top and down the two sides' corners.
frame: world
units: m
waypoints:
  - {position: [-1.73, 0.93, 0.95]}
  - {position: [-1.67, 0.93, 0.95]}
  - {position: [-1.67, 0.93, 0.89]}
  - {position: [-1.73, 0.93, 0.89]}
  - {position: [-1.73, 0.93, 0.95]}
