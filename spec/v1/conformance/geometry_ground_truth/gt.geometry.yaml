kind: geometry
spec_version: 1
description: a 14 m square room with walls 3 m thick
extent: {x_min_m: 0.0, y_min_m: 0.0, x_max_m: 14.0, y_max_m: 14.0}
obstacles:
- {id: south, role: wall, polygon: [[0.0, 0.0], [14.0, 0.0], [14.0, 3.0], [0.0, 3.0]]}
- {id: north, role: wall, polygon: [[0.0, 11.0], [14.0, 11.0], [14.0, 14.0], [0.0, 14.0]]}
- {id: west, role: wall, polygon: [[0.0, 3.0], [3.0, 3.0], [3.0, 11.0], [0.0, 11.0]]}
- {id: east, role: wall, polygon: [[11.0, 3.0], [14.0, 3.0], [14.0, 11.0], [11.0, 11.0]]}
