# camera frame, m
laser_plane: {normal: [0, 0.7071, 0.7071], d: 0.2}
