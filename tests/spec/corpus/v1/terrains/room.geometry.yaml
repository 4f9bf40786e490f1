kind: geometry
spec_version: 1
description: A 10 m x 10 m room with outer walls and one box in the middle.
extent: {x_min_m: -5, y_min_m: -5, x_max_m: 5, y_max_m: 5}
obstacles:
  - {id: south, polygon: [[-5, -5], [5, -5], [5, -4.8], [-5, -4.8]]}
  - {id: north, polygon: [[-5, 4.8], [5, 4.8], [5, 5], [-5, 5]]}
  - {id: west, polygon: [[-5, -4.8], [-4.8, -4.8], [-4.8, 4.8], [-5, 4.8]]}
  - {id: east, polygon: [[4.8, -4.8], [5, -4.8], [5, 4.8], [4.8, 4.8]]}
  - {id: box, role: block, polygon: [[-1, -1], [1, -1], [1, 1], [-1, 1]]}
