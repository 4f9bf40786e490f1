kind: geometry
spec_version: 1
description: The same room without the box.
extent: {x_min_m: -5, y_min_m: -5, x_max_m: 5, y_max_m: 5}
obstacles:
  - {id: south, polygon: [[-5, -5], [5, -5], [5, -4.8], [-5, -4.8]]}
  - {id: north, polygon: [[-5, 4.8], [5, 4.8], [5, 5], [-5, 5]]}
