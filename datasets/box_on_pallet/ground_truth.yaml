# The truth behind this simulated recording.
T_world_part: {position: [0.04, -0.03, 0.144], orientation: [0, 0, 0.069756496411, 0.997564048675]}
sensor_poses:
  pass_0: ground_truth/pass_0.tum
  pass_1: ground_truth/pass_1.tum
  pass_2: ground_truth/pass_2.tum
  pass_3: ground_truth/pass_3.tum
