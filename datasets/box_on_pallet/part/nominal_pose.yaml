# T_world_part as the cell layout says: the starting guess for localization
T_world_part: {position: [0.052, -0.038, 0.144], orientation: [0, 0, 0.0436194009165, 0.99904822099]}
