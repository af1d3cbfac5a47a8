T_world_part: {position: [0, .nan, 0], orientation: [0, 0, 0, 0]}
fitness: 1
