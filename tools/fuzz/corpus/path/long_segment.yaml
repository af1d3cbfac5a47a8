frame: world
units: mm
waypoints:
  - {position: [0, -300, 400], orientation: [0, 1, 0, 0], tolerance: 2}
  - {position: [1e9, -300, 400]}
