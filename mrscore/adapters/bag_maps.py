"""The map of one bag topic: nav_msgs/OccupancyGrid messages and their
map_msgs/OccupancyGridUpdate patches folded into the latest grid and, per cell, the time the
cell first became known."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from mrscore.adapters.map_yaml import MAX_ORIGIN_M
from mrscore.adapters.ros_messages import yaw_of
from mrscore.errors import AdapterError
from mrscore.maps.grid import OccupancyGrid
from mrscore.runlog.model import MERGED


class MapTrack:
    """The latest grid of one map topic and the first-known time of every cell."""

    def __init__(self, name: str, min_period_s: float, bag: str = "bag") -> None:
        self.name = name
        self.bag = bag
        self.min_period_s = min_period_s
        self.data: npt.NDArray[np.int8] | None = None
        self.resolution_m = 0.0
        self.origin = (0.0, 0.0, 0.0)
        self.first_known: npt.NDArray[np.float32] | None = None
        self.t_last = -math.inf
        self.last_decoded_record = -math.inf
        self.pending: tuple[bytes, str, int] | None = None
        self.decoded = 0
        self.skipped = 0
        self.patches = 0
        self.orphan_patches = 0

    def grid(self) -> OccupancyGrid:
        assert self.data is not None
        return OccupancyGrid(self.data.copy(), self.resolution_m, self.origin)

    def final_first_known(self) -> npt.NDArray[np.float32]:
        """First-known times, NaN for cells the final map does not know (a full map may
        forget cells that a patch or an earlier map knew; the final map decides)."""
        assert self.data is not None and self.first_known is not None
        out = self.first_known.copy()
        out[~self._known(self.data)] = np.nan
        return out

    def _known(self, d: npt.NDArray[np.int8]) -> npt.NDArray[np.bool_]:
        # Known = FREE or OCCUPIED under map_server's thresholds (19.6 %, 65 %), as K(t).
        return (d >= 0) & ((d <= 19) | (d >= 65))

    def full_map(self, msg: Any, t: float) -> None:
        info = msg.info
        rows, cols = int(info.height), int(info.width)
        raw = np.asarray(msg.data, dtype=np.int8)
        where = f"{self.bag}: " + (
            "the merged map" if self.name == MERGED else f"map of {self.name}"
        )
        if raw.size != rows * cols or rows == 0 or cols == 0:
            raise AdapterError(
                f"{where}: a map message has {raw.size} cells for "
                f"{cols} x {rows}; the bag holds a malformed nav_msgs/OccupancyGrid"
            )
        res = float(info.resolution)
        if not (res > 0 and math.isfinite(res)):
            raise AdapterError(
                f"{where}: resolution = {res!r}: a map message needs a "
                "positive resolution in metres"
            )
        pose = info.origin
        origin = (float(pose.position.x), float(pose.position.y), yaw_of(pose.orientation))
        if not all(math.isfinite(v) for v in origin) or max(map(abs, origin[:2])) > MAX_ORIGIN_M:
            shown = (float(pose.position.x), float(pose.position.y))
            q = pose.orientation
            raise AdapterError(
                f"{where}: info.origin = position {shown!r}, orientation "
                f"{(float(q.x), float(q.y), float(q.z), float(q.w))!r}: a map message needs a "
                f"finite origin within {MAX_ORIGIN_M:g} m of its frame; the bag holds a corrupt "
                "nav_msgs/OccupancyGrid (re-record it, or leave the topic out of the profile)"
            )
        data = raw.reshape(rows, cols).copy()
        if self.first_known is not None and (
            data.shape != self.first_known.shape
            or origin != self.origin
            or res != self.resolution_m
        ):
            self.first_known = self._reproject(data.shape, res, origin)
        if self.first_known is None:
            self.first_known = np.full(data.shape, np.nan, dtype=np.float32)
        self.data, self.resolution_m, self.origin = data, res, origin
        fk = self.first_known
        fk[self._known(data) & np.isnan(fk)] = np.float32(t)
        self.t_last = max(self.t_last, t)
        self.decoded += 1

    def _reproject(
        self, shape: tuple[int, ...], res: float, origin: tuple[float, float, float]
    ) -> npt.NDArray[np.float32]:
        """First-known times carried over to a map that grew or moved (nearest cell)."""
        assert self.first_known is not None
        old = OccupancyGrid(np.zeros((1, 1), np.int8), self.resolution_m, self.origin)
        new = OccupancyGrid(np.zeros((1, 1), np.int8), res, origin)
        rows, cols = int(shape[0]), int(shape[1])
        out = np.full((rows, cols), np.nan, dtype=np.float32)
        gy, gx = np.mgrid[0:rows, 0:cols]
        wx, wy = new.grid_to_world((gx + 0.5) * res, (gy + 0.5) * res)
        r, c = old.world_to_cell(wx, wy)
        inside = (r >= 0) & (r < self.first_known.shape[0]) & (c >= 0)
        inside &= c < self.first_known.shape[1]
        out[inside] = self.first_known[r[inside], c[inside]]
        return out

    def patch(self, msg: Any, t: float) -> None:
        if self.data is None or self.first_known is None:
            self.orphan_patches += 1
            return
        x0, y0 = int(msg.x), int(msg.y)
        w, h = int(msg.width), int(msg.height)
        vals = np.asarray(msg.data, dtype=np.int8)
        if vals.size != w * h:
            raise AdapterError(
                f"{self.bag}: map updates of {self.name}: a patch has {vals.size} cells for "
                f"{w} x {h}; the bag holds a malformed map_msgs/OccupancyGridUpdate"
            )
        block = vals.reshape(h, w) if w and h else vals.reshape(0, 0)
        # Clip to the map: a patch beyond the latest full map changes only what overlaps.
        r0, c0 = max(y0, 0), max(x0, 0)
        r1 = min(y0 + h, self.data.shape[0])
        c1 = min(x0 + w, self.data.shape[1])
        if r1 <= r0 or c1 <= c0:
            return
        sub = block[r0 - y0 : r1 - y0, c0 - x0 : c1 - x0]
        self.data[r0:r1, c0:c1] = sub
        fk = self.first_known[r0:r1, c0:c1]
        fk[self._known(sub) & np.isnan(fk)] = np.float32(t)
        self.t_last = max(self.t_last, t)
        self.patches += 1
