"""Spec v1 of a ground-truth geometry file (kind ``geometry``): the terrain's obstacles as exact
polygons in metres, in the world frame (x to the right, y up).

Doors are obstacles with role ``door``. A door is closed (an obstacle) unless it is
``initially_open``; scheduled :class:`mrscore.spec.setup.DoorEvent` entries of a setup open and
close it by ``id`` during a run.
"""

from __future__ import annotations

from typing import Literal

import shapely
from pydantic import Field, StrictBool, model_validator
from shapely.geometry import Polygon

from mrscore.spec.base import SpecModel
from mrscore.spec.setup import Extent, Finite, Identifier

#: How far (metres) a vertex may lie outside the extent before it is an error; covers the
#: rounding of coordinates written with a few decimals.
EXTENT_TOLERANCE_M = 1e-6

#: Smallest polygon area (m²) accepted; anything smaller is a degenerate sliver.
MIN_AREA_M2 = 1e-9

Point = tuple[Finite, Finite]


class Obstacle(SpecModel):
    """One obstacle: a simple polygon (no holes) of at least three vertices, metres."""

    id: Identifier
    role: Literal["wall", "block", "door", "furniture"] = "wall"
    polygon: tuple[Point, ...] = Field(min_length=3)
    description: str | None = None
    #: Doors only: open at t = 0 (otherwise a door starts closed).
    initially_open: StrictBool = False

    @model_validator(mode="after")
    def _valid_polygon(self) -> Obstacle:
        poly = Polygon(self.polygon)
        if poly.convex_hull.area < MIN_AREA_M2:
            msg = (
                f"obstacle {self.id!r}: polygon has zero area (collinear or repeated "
                "vertices); give it a real thickness in metres"
            )
            raise ValueError(msg)
        if not poly.is_valid:
            reason = shapely.is_valid_reason(poly)
            msg = (
                f"obstacle {self.id!r}: polygon is not a simple polygon ({reason}); list the "
                "vertices in order around the outline without self-crossings"
            )
            raise ValueError(msg)
        if self.initially_open and self.role != "door":
            msg = (
                f"obstacle {self.id!r}: initially_open is only meaningful for role 'door', "
                f"not {self.role!r}; remove it or set role: door"
            )
            raise ValueError(msg)
        return self

    def shape(self) -> Polygon:
        """The obstacle as a shapely polygon (metres, world frame)."""
        return Polygon(self.polygon)


class Geometry(SpecModel):
    """A terrain's ground truth as exact vector geometry."""

    kind: Literal["geometry"] = "geometry"
    spec_version: Literal[1] = 1
    extent: Extent
    obstacles: tuple[Obstacle, ...] = ()
    description: str | None = None

    @model_validator(mode="after")
    def _obstacles_consistent(self) -> Geometry:
        seen: set[str] = set()
        e = self.extent
        tol = EXTENT_TOLERANCE_M
        for i, obstacle in enumerate(self.obstacles):
            if obstacle.id in seen:
                msg = (
                    f"obstacles.{i}.id = {obstacle.id!r} is used twice; give each obstacle "
                    "its own id"
                )
                raise ValueError(msg)
            seen.add(obstacle.id)
            for x, y in obstacle.polygon:
                if not (
                    e.x_min_m - tol <= x <= e.x_max_m + tol
                    and e.y_min_m - tol <= y <= e.y_max_m + tol
                ):
                    msg = (
                        f"obstacles.{i} ({obstacle.id!r}): vertex ({x}, {y}) lies outside the "
                        f"extent x [{e.x_min_m}, {e.x_max_m}], y [{e.y_min_m}, {e.y_max_m}]; "
                        "move the obstacle inside or enlarge the extent"
                    )
                    raise ValueError(msg)
        return self

    def doors(self) -> tuple[Obstacle, ...]:
        """The obstacles whose role is ``door``."""
        return tuple(o for o in self.obstacles if o.role == "door")

    def obstacle(self, obstacle_id: str) -> Obstacle:
        """The obstacle called ``obstacle_id``; raises ``KeyError`` if there is none."""
        for o in self.obstacles:
            if o.id == obstacle_id:
                return o
        raise KeyError(obstacle_id)


__all__ = ["EXTENT_TOLERANCE_M", "MIN_AREA_M2", "Geometry", "Obstacle"]
