"""The occupancy grid every part of mrscore exchanges (pure numpy, no file formats).

Cell values follow nav_msgs/OccupancyGrid: ``-1`` unknown, ``0..100`` occupancy probability
in percent. Row 0 is the row at the origin (lowest y), column 0 the column at the origin
(lowest x), as in ROS. ``origin`` is the world pose of the outer corner of cell (0, 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from mrscore.spec.setup import Extent

UNKNOWN = -1
FREE = 0
OCCUPIED = 100

#: map_server's defaults: p <= 0.196 is free, p >= 0.65 occupied, in between unknown.
FREE_THRESHOLD = 0.196
OCCUPIED_THRESHOLD = 0.65


def grid_shape(extent: Extent, resolution_m: float) -> tuple[int, int]:
    """(rows, cols) of a grid covering ``extent`` at ``resolution_m``; partial cells count."""
    # The small tolerance keeps an 80 m extent at 0.2 m at 400 cells despite float rounding.
    cols = max(1, math.ceil(extent.width_m / resolution_m - 1e-9))
    rows = max(1, math.ceil(extent.height_m / resolution_m - 1e-9))
    return rows, cols


def check_resolution_m(resolution_m: float) -> None:
    """Check a cell size in metres.

    Raises:
        ValueError: ``resolution_m`` is not a positive finite number.
    """
    if not (resolution_m > 0 and math.isfinite(resolution_m)):
        msg = f"resolution_m = {resolution_m} must be a positive number of metres"
        raise ValueError(msg)


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """An occupancy grid.

    Attributes:
        data: int8 array of shape (rows, cols); -1 unknown, 0..100 occupancy percent.
        resolution_m: cell edge length in metres.
        origin: (x_m, y_m, yaw_rad) of the corner of cell (0, 0) in the world frame.
    """

    data: npt.NDArray[np.int8]
    resolution_m: float
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.data.ndim != 2:
            msg = f"occupancy grid data must be 2-D, got shape {self.data.shape}"
            raise ValueError(msg)
        check_resolution_m(self.resolution_m)

    @property
    def rows(self) -> int:
        return int(self.data.shape[0])

    @property
    def cols(self) -> int:
        return int(self.data.shape[1])

    @property
    def cell_area_m2(self) -> float:
        return self.resolution_m * self.resolution_m

    def trinary(
        self, free_threshold: float = FREE_THRESHOLD, occupied_threshold: float = OCCUPIED_THRESHOLD
    ) -> npt.NDArray[np.int8]:
        """Classes per cell: UNKNOWN (-1), FREE (0) or OCCUPIED (100)."""
        d = self.data
        out = np.full(d.shape, UNKNOWN, dtype=np.int8)
        known = d >= 0
        p = d.astype(np.float32) / 100.0
        out[known & (p <= free_threshold)] = FREE
        out[known & (p >= occupied_threshold)] = OCCUPIED
        return out

    def cell_centers_world(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """World coordinates (x, y) of every cell centre, each of shape (rows, cols)."""
        cols, rows = np.meshgrid(np.arange(self.cols) + 0.5, np.arange(self.rows) + 0.5)
        return self.grid_to_world(cols * self.resolution_m, rows * self.resolution_m)

    def grid_to_world(
        self, gx: npt.NDArray[np.float64], gy: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Map-frame metric coordinates (from the origin corner) to world coordinates."""
        ox, oy, yaw = self.origin
        c, s = math.cos(yaw), math.sin(yaw)
        return ox + c * gx - s * gy, oy + s * gx + c * gy

    def world_to_cell(
        self, x: npt.ArrayLike, y: npt.ArrayLike
    ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """World coordinates to (row, col) indices; indices may fall outside the grid."""
        ox, oy, yaw = self.origin
        c, s = math.cos(yaw), math.sin(yaw)
        dx = np.asarray(x, dtype=np.float64) - ox
        dy = np.asarray(y, dtype=np.float64) - oy
        gx = c * dx + s * dy
        gy = -s * dx + c * dy
        col = np.floor(gx / self.resolution_m).astype(np.int64)
        row = np.floor(gy / self.resolution_m).astype(np.int64)
        return row, col

    def extent_world(self) -> tuple[float, float, float, float]:
        """Axis-aligned world bounds (x_min, y_min, x_max, y_max) of the grid."""
        w = self.cols * self.resolution_m
        h = self.rows * self.resolution_m
        xs, ys = self.grid_to_world(np.array([0.0, w, w, 0.0]), np.array([0.0, 0.0, h, h]))
        return float(xs.min()), float(ys.min()), float(xs.max()), float(ys.max())
