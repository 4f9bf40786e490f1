"""Maps: occupancy grids and the ground truth they are scored against (pure numpy, no files).

- :mod:`mrscore.maps.grid` — the :class:`OccupancyGrid` every part exchanges.
- :mod:`mrscore.maps.regions` — the explorable region E of the metric definition.
- :mod:`mrscore.maps.rasterize` — polygons to grids (thin walls never leak).
- :mod:`mrscore.maps.ground_truth` — a setup's ground truth and its grid at any resolution.
- :mod:`mrscore.maps.descriptors` — terrain descriptors (areas, road forks, dead ends,
  corridor widths).

- :mod:`mrscore.maps.alignment` — rigid alignment of a foreign map to the ground truth.

Only the grid is imported here: the other modules pull in scipy, shapely and scikit-image,
and importing :mod:`mrscore.maps.grid` must stay cheap for the command line.
"""

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

__all__ = [
    "FREE",
    "OCCUPIED",
    "UNKNOWN",
    "OccupancyGrid",
]
