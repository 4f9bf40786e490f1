"""The ground truth of a setup: exact geometry (polygons and doors) or a ground-truth raster,
and its FREE/OCCUPIED grid at any resolution. Loading it from its files is
:func:`mrscore.adapters.ground_truth.load_ground_truth`.

Ground-truth grids cover the setup's ``environment.extent`` with origin ``(x_min, y_min)`` and
yaw 0, so every part of mrscore (scorer, simulator, descriptors) sees the same cells.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mrscore.errors import GroundTruthError, problem
from mrscore.maps.grid import (
    UNKNOWN,
    OccupancyGrid,
    check_resolution_m,
    grid_shape,
)
from mrscore.spec.setup import (
    MAX_GRID_CELLS,
    DoorEvent,
    Extent,
    Setup,
    grid_cells,
)

if TYPE_CHECKING:
    # shapely, the rasteriser and the geometry model are imported where they are used: a
    # raster ground truth needs none of them.
    from shapely.geometry import Polygon
    from shapely.geometry.base import BaseGeometry

    from mrscore.spec.geometry import Geometry



@dataclass(eq=False)
class GroundTruth:
    """A terrain's ground truth.

    Attributes:
        extent: the terrain bounds (the grid's origin is its lower-left corner).
        static: polygons that never change (walls, blocks, furniture), metres.
        doors: door polygons by obstacle id.
        initially_open: the doors open at t = 0.
        raster: for raster ground truth, the source grid (its own resolution and frame);
            ``None`` for geometry.
        source: the file the ground truth came from (for messages).
    """

    extent: Extent
    static: tuple[Polygon, ...] = ()
    doors: dict[str, Polygon] = field(default_factory=dict)
    initially_open: frozenset[str] = frozenset()
    raster: OccupancyGrid | None = None
    source: str = ""
    _cache: dict[tuple[float, frozenset[str]], OccupancyGrid] = field(
        default_factory=dict, repr=False
    )

    @cached_property
    def obstacles(self) -> BaseGeometry | None:
        """Every obstacle with all doors closed, as one shapely geometry; ``None`` for raster
        ground truth."""
        if self.raster is not None:
            return None
        from shapely.ops import unary_union

        return unary_union([*self.static, *self.doors.values()])

    @property
    def is_raster(self) -> bool:
        """True when the ground truth is an occupancy map rather than exact geometry."""
        return self.raster is not None

    def obstacle_polygons(self, open_doors: frozenset[str] = frozenset()) -> list[Polygon]:
        """Static obstacles plus the doors not in ``open_doors`` (geometry ground truth)."""
        self._check_doors(open_doors)
        return [*self.static, *(p for d, p in self.doors.items() if d not in open_doors)]

    def _check_doors(self, open_doors: Iterable[str]) -> None:
        unknown = sorted(set(open_doors) - set(self.doors))
        if unknown:
            raise GroundTruthError(
                problem(
                    self.source,
                    "doors",
                    unknown[0],
                    "is not a door of this ground truth",
                    f"use one of {sorted(self.doors)}" if self.doors else "it has no doors",
                )
            )

    def grid(self, resolution_m: float, open_doors: frozenset[str] = frozenset()) -> OccupancyGrid:
        """The FREE (0) / OCCUPIED (100) grid at ``resolution_m`` (cached).

        Geometry is rasterised with :func:`mrscore.maps.rasterize.rasterize` with the doors in
        ``open_doors`` open and every other door closed. A raster ground truth is resampled
        onto the extent's grid: for a target cell ``k = ceil(target / source resolution)``
        sub-samples per axis are looked up (nearest source cell); the cell is OCCUPIED when
        any of them is (so a one-pixel wall, diagonal or not, stays a closed wall), else FREE
        when FREE sub-samples are at least as many as UNKNOWN ones, else UNKNOWN (-1, also
        outside the source map). With ``k = 1`` this is plain nearest neighbour.

        Raises:
            GroundTruthError: ``open_doors`` names a door that does not exist, or the grid
                would have more than ``MAX_GRID_CELLS`` cells.
            ValueError: ``resolution_m`` is not a positive finite number.
        """
        check_resolution_m(resolution_m)
        cells = grid_cells(self.extent, resolution_m)
        if cells > MAX_GRID_CELLS:
            raise GroundTruthError(
                problem(
                    self.source,
                    "resolution_m",
                    resolution_m,
                    f"gives a grid of {cells:,} cells, more than the limit of "
                    f"{MAX_GRID_CELLS:,}",
                    "use a coarser resolution",
                )
            )
        key = (float(resolution_m), frozenset(open_doors))
        cached = self._cache.get(key)
        if cached is not None:
            return cached
        if self.raster is not None:
            if open_doors:
                self._check_doors(open_doors)
            grid = resample_classes(self.raster, self.extent, resolution_m)
        else:
            from mrscore.maps.rasterize import rasterize

            grid = rasterize(self.obstacle_polygons(key[1]), self.extent, resolution_m)
        grid.data.setflags(write=False)
        self._cache[key] = grid
        return grid


def resample_classes(source: OccupancyGrid, extent: Extent, resolution_m: float) -> OccupancyGrid:
    """Resample ``source``'s trinary classes onto the grid of ``extent`` (the thin-wall rule
    of :class:`mrscore.maps.resample.MapResampler`, the same as for explored maps).

    Returns:
        A grid of ``grid_shape(extent, resolution_m)`` cells with its corner at the extent's
        lower-left corner and yaw 0.
    """
    from mrscore.maps.resample import MapResampler, map_classes

    rows, cols = grid_shape(extent, resolution_m)
    origin = (extent.x_min_m, extent.y_min_m, 0.0)
    # The resampler reads only the target's shape, resolution and origin.
    shape_only = np.broadcast_to(np.int8(UNKNOWN), (rows, cols))
    lattice = OccupancyGrid(data=shape_only, resolution_m=resolution_m, origin=origin)
    data = MapResampler(source, lattice).classes(map_classes(source))
    out = np.array(data, dtype=np.int8)
    return OccupancyGrid(data=out, resolution_m=resolution_m, origin=origin)


def ground_truth_from_geometry(geometry: Geometry, source: str = "") -> GroundTruth:
    """A :class:`GroundTruth` of exact geometry (doors split out by id)."""
    static = tuple(o.shape() for o in geometry.obstacles if o.role != "door")
    doors = {o.id: o.shape() for o in geometry.obstacles if o.role == "door"}
    initially_open = frozenset(o.id for o in geometry.doors() if o.initially_open)
    return GroundTruth(
        extent=geometry.extent,
        static=static,
        doors=doors,
        initially_open=initially_open,
        source=source,
    )


def scoring_doors(setup: Setup, gt: GroundTruth) -> frozenset[str]:
    """The doors that are open in the ground truth the metrics use (definition v2,
    ``docs/metrics.md``): those open at t = 0 and those the setup's schedule opens at some
    instant within the protocol's time (an ``open`` event at ``t_s <= timeout_s``). The
    explorable region is thus everything the fleet can reach while the schedule runs, not only
    what lies behind the doors open at the start."""
    timeout = setup.protocol.timeout_s
    opened = {
        e.door
        for e in setup.environment.events
        if isinstance(e, DoorEvent) and e.action == "open" and e.t_s <= timeout
    }
    return frozenset(gt.initially_open | (opened & set(gt.doors)))


def start_cells(setup: Setup, grid: OccupancyGrid) -> list[tuple[int, int]]:
    """``(row, col)`` of every robot's start pose in ``grid``, in fleet order.

    Raises:
        GroundTruthError: more robots than start poses, or a start pose outside the grid.
    """
    try:
        poses = setup.start_poses()
    except ValueError as exc:
        raise GroundTruthError(
            problem(setup.id, "fleet.start", None, str(exc), "add start poses or fewer robots")
        ) from None
    if not poses:
        return []
    xs = np.array([p.x_m for p in poses])
    ys = np.array([p.y_m for p in poses])
    rows, cols = grid.world_to_cell(xs, ys)
    out: list[tuple[int, int]] = []
    x0, y0, x1, y1 = grid.extent_world()
    for i, (r, c) in enumerate(zip(rows.tolist(), cols.tolist(), strict=True)):
        if not (0 <= r < grid.rows and 0 <= c < grid.cols):
            raise GroundTruthError(
                problem(
                    setup.id,
                    f"fleet.start (robot {i})",
                    (poses[i].x_m, poses[i].y_m),
                    f"lies outside the map x [{x0}, {x1}], y [{y0}, {y1}]",
                    "move the start pose inside the terrain",
                )
            )
        out.append((int(r), int(c)))
    return out


def start_classes(setup: Setup, grid: OccupancyGrid) -> npt.NDArray[np.int8]:
    """The grid class (FREE/OCCUPIED/UNKNOWN) under each robot's start pose, fleet order."""
    cells = start_cells(setup, grid)
    if not cells:
        return np.zeros(0, dtype=np.int8)
    r, c = zip(*cells, strict=True)
    out: npt.NDArray[np.int8] = grid.data[np.array(r), np.array(c)].astype(np.int8)
    return out


__all__ = [
    "GroundTruth",
    "ground_truth_from_geometry",
    "resample_classes",
    "scoring_doors",
    "start_cells",
    "start_classes",
]
