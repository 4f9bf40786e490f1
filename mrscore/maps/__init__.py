"""Maps: occupancy grids and the ground truth they are scored against (pure numpy, no files).

- :mod:`mrscore.maps.grid` — the :class:`OccupancyGrid` every part exchanges.
- :mod:`mrscore.maps.regions` — the explorable region E of the metric definition.
- :mod:`mrscore.maps.rasterize` — polygons to grids (thin walls never leak).
- :mod:`mrscore.maps.ground_truth` — a setup's ground truth and its grid at any resolution.
- :mod:`mrscore.maps.descriptors` — terrain descriptors (areas, road forks, dead ends,
  corridor widths).

Only the light modules are imported here; the others pull in shapely and scikit-image and
are imported where they are used.
"""

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from mrscore.maps.regions import explorable_region, reachable_free

__all__ = [
    "FREE",
    "OCCUPIED",
    "UNKNOWN",
    "OccupancyGrid",
    "explorable_region",
    "reachable_free",
]
