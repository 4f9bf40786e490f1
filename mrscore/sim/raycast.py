"""A compiled 2-D ray caster over the same obstacle outlines as the pybullet world.

Lasers are horizontal, so a beam below the obstacle height meets exactly the polygon edges
that the pybullet side faces are made of; robots and moving obstacles are circles. Edges are
bucketed in a uniform grid of :data:`BUCKET_M` cells and each ray walks the buckets it crosses,
so the cost per ray grows with the distance travelled, not with the number of walls.

The simulator's motion model measures clearances to walls with :meth:`EdgeIndex.distance` and
walks the same buckets. :meth:`EdgeIndex.cast` is the tests' oracle of the laser: it answers
the hit fraction :meth:`mrscore.sim.world.World.cast` gives on walls to under a millimetre, but
sees robots as exact circles (pybullet as 16-sided prisms), so no run casts with it: one setup
and seed give one run (see :mod:`mrscore.sim.options`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable

import numba
import numpy as np
import numpy.typing as npt
from shapely.geometry import Polygon

from mrscore.sim.traversal import axis_start

#: Edge length of the buckets edges are sorted into, metres.
BUCKET_M = 2.0
#: Codes of :meth:`EdgeIndex.cast` for a ray that hit no circle.
NOTHING = -1
EDGE = -2


def polygon_edges(polygons: Iterable[Polygon]) -> npt.NDArray[np.float64]:
    """Every edge of the polygons' rings as rows ``(x0, y0, x1, y1)``, shape (S, 4)."""
    rows: list[tuple[float, float, float, float]] = []
    for poly in polygons:
        for ring in (poly.exterior, *poly.interiors):
            xy = list(ring.coords)
            for (ax, ay), (bx, by) in itertools.pairwise(xy):
                if ax != bx or ay != by:
                    rows.append((ax, ay, bx, by))
    return np.asarray(rows, dtype=np.float64).reshape(-1, 4)


class EdgeIndex:
    """Edges bucketed on a uniform grid.

    Args:
        edges: (S, 4) segments in metres.
        bounds: (x_min, y_min, x_max, y_max) of the region rays travel in.
    """

    def __init__(self, edges: npt.NDArray[np.float64], bounds: tuple[float, float, float, float]):
        self.edges = np.ascontiguousarray(edges, dtype=np.float64)
        x0, y0, x1, y1 = bounds
        self.origin = (x0 - BUCKET_M, y0 - BUCKET_M)
        self.cols = math.ceil((x1 - x0) / BUCKET_M) + 2
        self.rows = math.ceil((y1 - y0) / BUCKET_M) + 2
        buckets: list[list[int]] = [[] for _ in range(self.rows * self.cols)]
        for i, (ax, ay, bx, by) in enumerate(self.edges):
            c0, c1 = sorted((self._col(ax), self._col(bx)))
            r0, r1 = sorted((self._row(ay), self._row(by)))
            for r in range(r0, r1 + 1):
                for c in range(c0, c1 + 1):
                    buckets[r * self.cols + c].append(i)
        self.start = np.zeros(len(buckets) + 1, dtype=np.int64)
        self.start[1:] = np.cumsum([len(b) for b in buckets])
        flat = [i for b in buckets for i in b]
        self.index = np.asarray(flat, dtype=np.int64)

    def _col(self, x: float) -> int:
        return min(self.cols - 1, max(0, int((x - self.origin[0]) // BUCKET_M)))

    def _row(self, y: float) -> int:
        return min(self.rows - 1, max(0, int((y - self.origin[1]) // BUCKET_M)))

    def cast(
        self,
        ray_from: npt.NDArray[np.float64],
        ray_to: npt.NDArray[np.float64],
        circles: npt.NDArray[np.float64],
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
        """Hit fraction along every ray (1.0: no hit) and what was hit: the index of the
        circle, :data:`EDGE` for an edge, :data:`NOTHING` for no hit. ``ray_from``/``ray_to``
        are (N, 2) or (N, 3) (z ignored); ``circles`` is (M, 3) of ``(x, y, radius)``."""
        return _cast(
            np.ascontiguousarray(ray_from[:, :2]),
            np.ascontiguousarray(ray_to[:, :2]),
            self.edges,
            self.start,
            self.index,
            self.origin[0],
            self.origin[1],
            BUCKET_M,
            self.rows,
            self.cols,
            np.ascontiguousarray(circles, dtype=np.float64).reshape(-1, 3),
        )

    def distance(self, x_m: float, y_m: float, reach_m: float) -> float:
        """Distance (metres) from the point to the nearest edge, looking only within
        ``reach_m`` (returns ``reach_m`` when no edge is that close)."""
        return float(
            _distance(
                x_m,
                y_m,
                reach_m,
                self.edges,
                self.start,
                self.index,
                self.origin[0],
                self.origin[1],
                BUCKET_M,
                self.rows,
                self.cols,
            )
        )


@numba.njit(cache=True)
def _distance(
    x: float,
    y: float,
    reach: float,
    edges: npt.NDArray[np.float64],
    start: npt.NDArray[np.int64],
    index: npt.NDArray[np.int64],
    ox: float,
    oy: float,
    size: float,
    rows: int,
    cols: int,
) -> float:
    best = reach
    c0 = min(cols - 1, max(0, math.floor((x - reach - ox) / size)))
    c1 = min(cols - 1, max(0, math.floor((x + reach - ox) / size)))
    r0 = min(rows - 1, max(0, math.floor((y - reach - oy) / size)))
    r1 = min(rows - 1, max(0, math.floor((y + reach - oy) / size)))
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            b = r * cols + c
            for j in range(start[b], start[b + 1]):
                e = index[j]
                ax = edges[e, 0]
                ay = edges[e, 1]
                dx = edges[e, 2] - ax
                dy = edges[e, 3] - ay
                ll = dx * dx + dy * dy
                t = ((x - ax) * dx + (y - ay) * dy) / ll if ll > 0.0 else 0.0
                t = min(1.0, max(0.0, t))
                d = math.hypot(ax + t * dx - x, ay + t * dy - y)
                if d < best:
                    best = d
    return best


@numba.njit(cache=True)
def _segment_hit(
    px: float, py: float, dx: float, dy: float, ax: float, ay: float, bx: float, by: float
) -> float:
    """Fraction t in [0, 1] where p + t d meets segment ab, or 2.0 when it does not."""
    ex = bx - ax
    ey = by - ay
    den = dx * ey - dy * ex
    if den == 0.0:
        return 2.0
    qx = ax - px
    qy = ay - py
    t = (qx * ey - qy * ex) / den
    u = (qx * dy - qy * dx) / den
    if t < 0.0 or t > 1.0 or u < 0.0 or u > 1.0:
        return 2.0
    return t


@numba.njit(cache=True)
def _cast(
    ray_from: npt.NDArray[np.float64],
    ray_to: npt.NDArray[np.float64],
    edges: npt.NDArray[np.float64],
    start: npt.NDArray[np.int64],
    index: npt.NDArray[np.int64],
    ox: float,
    oy: float,
    size: float,
    rows: int,
    cols: int,
    circles: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    n = ray_from.shape[0]
    out = np.ones(n)
    what = np.full(n, -1, dtype=np.int64)
    for k in range(n):
        px = ray_from[k, 0]
        py = ray_from[k, 1]
        dx = ray_to[k, 0] - px
        dy = ray_to[k, 1] - py
        best = 1.0
        hit = -1
        # Circles first: a ray rarely meets one, and the best hit bounds the bucket walk.
        for m in range(circles.shape[0]):
            cx = px - circles[m, 0]
            cy = py - circles[m, 1]
            a = dx * dx + dy * dy
            b = 2.0 * (cx * dx + cy * dy)
            c = cx * cx + cy * cy - circles[m, 2] * circles[m, 2]
            disc = b * b - 4.0 * a * c
            if disc >= 0.0 and a > 0.0:
                t = (-b - math.sqrt(disc)) / (2.0 * a)
                if 0.0 <= t < best:
                    best = t
                    hit = m
        # Walk the buckets along the ray (Amanatides-Woo in bucket units).
        gx = (px - ox) / size
        gy = (py - oy) / size
        bx = math.floor(gx)
        by = math.floor(gy)
        step_x, t_dx, t_mx = axis_start(gx, dx / size)
        step_y, t_dy, t_my = axis_start(gy, dy / size)
        t_cell = 0.0
        while t_cell <= best:
            if 0 <= by < rows and 0 <= bx < cols:
                b = by * cols + bx
                for j in range(start[b], start[b + 1]):
                    e = index[j]
                    t = _segment_hit(
                        px, py, dx, dy, edges[e, 0], edges[e, 1], edges[e, 2], edges[e, 3]
                    )
                    if t < best:
                        best = t
                        hit = -2
            elif (
                (bx < 0 and step_x < 0)
                or (bx >= cols and step_x > 0)
                or (by < 0 and step_y < 0)
                or (by >= rows and step_y > 0)
            ):
                break
            # Leave the bucket; hits beyond its exit are checked in later buckets.
            if t_mx < t_my:
                t_cell = t_mx
                t_mx += t_dx
                bx += step_x
            else:
                t_cell = t_my
                t_my += t_dy
                by += step_y
            if t_cell > 1.0:
                break
        out[k] = best
        what[k] = hit
    return out, what


__all__ = ["BUCKET_M", "EDGE", "NOTHING", "EdgeIndex", "polygon_edges"]
