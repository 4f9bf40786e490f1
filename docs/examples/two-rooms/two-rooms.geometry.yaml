# Two 8 m x 8 m rooms joined by a 2 m door gap, walls 0.2 m thick. Metres, world frame.
kind: geometry
spec_version: 1
extent: {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 16.0, y_max_m: 8.0}
obstacles:
  - {id: south, role: wall, polygon: [[0, 0], [16, 0], [16, 0.2], [0, 0.2]]}
  - {id: north, role: wall, polygon: [[0, 7.8], [16, 7.8], [16, 8], [0, 8]]}
  - {id: west, role: wall, polygon: [[0, 0], [0.2, 0], [0.2, 8], [0, 8]]}
  - {id: east, role: wall, polygon: [[15.8, 0], [16, 0], [16, 8], [15.8, 8]]}
  - {id: middle_low, role: wall, polygon: [[7.9, 0], [8.1, 0], [8.1, 3], [7.9, 3]]}
  - {id: middle_high, role: wall, polygon: [[7.9, 5], [8.1, 5], [8.1, 8], [7.9, 8]]}
