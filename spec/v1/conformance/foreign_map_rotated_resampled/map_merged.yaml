image: map_merged.pgm
resolution: 0.500000
origin: [10.250000, -0.250000, 1.570796]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196

