units: mm
T_flange_sensor: {position: [10, 0, 30], orientation: [0, 0, 0.7071067811865476, 0.7071067811865476]}
