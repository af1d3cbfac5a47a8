# cellmap's own robot for the default run (keys: datasets/robots/README.md): cellmap_arm
# (arm.urdf, a KR 16-2-sized 6-axis arm of primitives) with a welding torch, standing on the
# floor of the box_on_pallet cell 1.2 m in front of the pallet's long side, facing it (+y).
urdf: arm.urdf
base: {position: [0.0, -1.2, 0.0], orientation: [0, 0, 0.7071067811865476, 0.7071067811865476]}
tool:
  # A straight MIG/MAG torch with a 22 deg neck, in the flange frame (tool0: z out of the flange).
  # The TCP is the wire tip 15 mm beyond the nozzle, z along the neck.
  tcp: {position: [0.050572, 0.0, 0.425170], orientation: [0, 0.190809, 0, 0.981627]}
  shapes:
    - {type: box, size: [0.08, 0.08, 0.05], pose: {position: [0, 0, 0.025]}}        # the clamp
    - {type: capsule, radius: 22 mm, length: 210 mm, pose: {position: [0, 0, 0.175]}}  # the body
    # The neck and nozzle: from the body's end on the flange axis (z = 0.3) along the neck, its
    # rounded end the nozzle's face, 15 mm short of the TCP. The wire's stick-out is no collision
    # shape: it touches the seam by design; the nozzle must not.
    - type: capsule
      radius: 13 mm
      length: 107 mm
      pose: {position: [0.020041, 0.0, 0.349604], orientation: [0, 0.190809, 0, 0.981627]}
# OPW parameters (checked against arm.urdf's chain on load): the KR 16-2's lengths.
# The rest pose planning starts from (and a path check's first IK solution is chosen nearest
# to): the upper arm up, the forearm level towards the pallet, the torch pointing down 1.3 m
# above the floor, clear of the cell.
home: [0, 0, 0, 0, 90 deg, 0]
kinematics:
  opw:
    a1: 260 mm
    a2: 35 mm
    b: 0 mm
    c1: 675 mm
    c2: 680 mm
    c3: 670 mm
    c4: 158 mm
    offsets: [0, 0, -90 deg, 0, 0, 0]
    sign_corrections: [1, 1, 1, 1, 1, 1]
