"""The building blocks of generated terrains: obstacles from rectangles, polygons, walls.

Every coordinate is rounded to the millimetre (:func:`round_mm`) as it is made, so a
generated geometry written to a file reads back equal and its bytes are reproducible.
"""

from __future__ import annotations

from typing import Literal

from shapely.geometry import Polygon

from mrscore.spec.geometry import Obstacle
from mrscore.spec.setup import Extent

Role = Literal["wall", "block", "door", "furniture"]

#: Decimal places of every written coordinate (millimetres).
_DIGITS = 3


def round_mm(v: float) -> float:
    """``v`` rounded to the millimetre (metres in, metres out), never ``-0.0``."""
    out = round(float(v), _DIGITS)
    return 0.0 if out == 0 else out  # no "-0.0" in files


def rect(
    obstacle_id: str,
    x0: float,
    y0: float,
    x1: float,
    y1: float,
    *,
    role: Role = "wall",
    description: str | None = None,
    initially_open: bool = False,
) -> Obstacle:
    """An axis-aligned rectangular obstacle with corners (x0, y0), (x1, y1), metres."""
    xa, xb = sorted((round_mm(x0), round_mm(x1)))
    ya, yb = sorted((round_mm(y0), round_mm(y1)))
    return Obstacle(
        id=obstacle_id,
        role=role,
        polygon=((xa, ya), (xb, ya), (xb, yb), (xa, yb)),
        description=description,
        initially_open=initially_open,
    )


def polygon_obstacle(obstacle_id: str, poly: Polygon, *, role: Role = "block") -> Obstacle:
    """An obstacle from a shapely polygon's exterior (rounded to millimetres)."""
    coords = [(round_mm(x), round_mm(y)) for x, y in list(poly.exterior.coords)[:-1]]
    return Obstacle(id=obstacle_id, role=role, polygon=tuple(coords))


def outer_walls(extent: Extent, thickness_m: float, prefix: str = "outer") -> list[Obstacle]:
    """Four walls of ``thickness_m`` lining the inside of ``extent`` (flush with its edges)."""
    x0, y0, x1, y1 = extent.x_min_m, extent.y_min_m, extent.x_max_m, extent.y_max_m
    t = thickness_m
    return [
        rect(f"{prefix}_south", x0, y0, x1, y0 + t, description="outer wall"),
        rect(f"{prefix}_north", x0, y1 - t, x1, y1, description="outer wall"),
        rect(f"{prefix}_west", x0, y0 + t, x0 + t, y1 - t, description="outer wall"),
        rect(f"{prefix}_east", x1 - t, y0 + t, x1, y1 - t, description="outer wall"),
    ]


def lattice_wall(
    obstacle_id: str,
    a: tuple[float, float],
    b: tuple[float, float],
    thickness_m: float,
    extent: Extent,
    role: Role = "wall",
) -> Obstacle:
    """An axis-aligned wall centred on the segment a–b, extended by half its thickness at
    both ends (so walls meeting at a lattice node close the corner), clipped to ``extent``."""
    h = thickness_m / 2.0
    (xa, ya), (xb, yb) = a, b
    x0, x1 = min(xa, xb) - h, max(xa, xb) + h
    y0, y1 = min(ya, yb) - h, max(ya, yb) + h
    x0, x1 = max(x0, extent.x_min_m), min(x1, extent.x_max_m)
    y0, y1 = max(y0, extent.y_min_m), min(y1, extent.y_max_m)
    return rect(obstacle_id, x0, y0, x1, y1, role=role)


__all__ = [
    "Role",
    "lattice_wall",
    "outer_walls",
    "polygon_obstacle",
    "rect",
    "round_mm",
]
