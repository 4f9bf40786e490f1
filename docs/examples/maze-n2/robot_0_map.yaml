image: robot_0_map.pgm
mode: trinary
resolution: 0.4
origin: [-40.0, -40.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
