T_world_part: {position: [52, -38, 144], orientation: [0, 0, 0.0436194009165, 0.99904822099]}
