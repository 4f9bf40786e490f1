"""Polygons (metres, world frame) to an :class:`~mrscore.maps.grid.OccupancyGrid`.

The cell rule
-------------
The grid's origin is the extent's corner ``(x_min, y_min)``, yaw 0; cells are FREE (0) or
OCCUPIED (100). A cell is OCCUPIED when

1. its centre lies inside an obstacle (for a boundary that crosses a cell this is the
   "covers about half the cell" rule; over a whole obstacle the misclassified cells on either
   side of the boundary cancel out), or
2. it touches (shares any point with, edges and corners included) a part of an obstacle that
   is thinner than two cells, that is, a part the morphological opening by a disc of one cell
   radius removes.

Rule 2 is what keeps walls closed: a wall thinner than a cell still yields a 4-connected chain
of OCCUPIED cells, so no 8-connected path of FREE cells crosses it, whatever the wall's angle.
It makes thin walls one or two cells thick, so their raster area exceeds the exact one.

Area bound: for an obstacle at least two cells thick everywhere, only cells the boundary
crosses can be misclassified, and each lies within ``resolution_m / sqrt(2)`` of the boundary,
so ``|A_raster - A_exact| <= sqrt(2) * perimeter_m * resolution_m`` always. In practice an
edge acts as if moved to the nearest cell boundary, so the error stays within
``0.5 * perimeter_m * resolution_m`` (the worst case of an axis-parallel edge halfway between
cell boundaries); slanted and curved edges do much better because the errors cancel (tested
on squares, rotated rectangles, discs and L-shapes).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterable

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry
from skimage import draw as _draw

from mrscore.maps.grid import FREE, OCCUPIED, OccupancyGrid, check_resolution_m, grid_shape
from mrscore.spec.setup import Extent

#: skimage's scan-line polygon fill (rows, cols, shape) -> (row indices, col indices).
fill_polygon: Callable[..., tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]] = _draw.polygon

#: Offset (cells) of the sample point from the cell centre; see :func:`_fill_centres`.
_TIE_SHIFT = 1e-7

#: Parts of an opening's remainder thinner than this fraction of a cell are numerical slivers
#: of the buffer approximation, not real thin features.
_SLIVER_FRACTION = 0.05


def _polygons(geometry: BaseGeometry | Iterable[Polygon]) -> list[Polygon]:
    if isinstance(geometry, Polygon):
        return [geometry]
    if isinstance(geometry, BaseGeometry):
        return [g for g in shapely.get_parts(geometry) if isinstance(g, Polygon)]
    out: list[Polygon] = []
    for g in geometry:
        out.extend(_polygons(g))
    return out


def _fill_centres(
    mask: npt.NDArray[np.bool_], poly: Polygon, x0: float, y0: float, res: float
) -> None:
    """Set the cells of ``mask`` whose centre lies inside ``poly`` (holes respected)."""
    rows, cols = mask.shape
    xmin, ymin, xmax, ymax = poly.bounds
    c0 = max(0, math.floor((xmin - x0) / res) - 1)
    r0 = max(0, math.floor((ymin - y0) / res) - 1)
    c1 = min(cols, math.ceil((xmax - x0) / res) + 1)
    r1 = min(rows, math.ceil((ymax - y0) / res) + 1)
    if c1 <= c0 or r1 <= r0:
        return
    shape = (r1 - r0, c1 - c0)

    def ring_mask(coords: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        # In local cell units shifted by half a cell, integer points are cell centres, which
        # is what skimage's scan-line fill tests. The tiny shift moves the sample points just
        # off the centres, so an edge through a row of centres takes those cells on one side
        # only (a fill rule: ties never double-count on both faces of a block).
        cc = (coords[:, 0] - x0) / res - 0.5 - c0 - _TIE_SHIFT
        rr = (coords[:, 1] - y0) / res - 0.5 - r0 - _TIE_SHIFT
        local = np.zeros(shape, dtype=bool)
        ri, ci = fill_polygon(rr, cc, shape)
        local[ri, ci] = True
        return local

    local = ring_mask(np.asarray(poly.exterior.coords))
    for hole in poly.interiors:
        local &= ~ring_mask(np.asarray(hole.coords))
    mask[r0:r1, c0:c1] |= local


def _touch_segment(
    p: npt.NDArray[np.float64], q: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """(row, col) of every cell whose closed square the segment p–q (cell units) touches."""
    d = q - p
    ts = [np.array([0.0, 1.0])]
    for axis in (0, 1):
        if abs(d[axis]) > 1e-12:
            lo, hi = sorted((p[axis], q[axis]))
            lines = np.arange(math.ceil(lo), math.floor(hi) + 1, dtype=np.float64)
            ts.append((lines - p[axis]) / d[axis])
    t = np.unique(np.clip(np.concatenate(ts), 0.0, 1.0))
    # Midpoints of consecutive crossings lie strictly inside one cell each.
    mids = (t[:-1] + t[1:]) / 2.0 if t.size > 1 else t
    pts = p + np.outer(np.concatenate([mids, t]), d)
    # Every crossing point (and both end points) lies on cell edges or corners: take the cells
    # on all sides of it, so a path through a corner still leaves a 4-connected chain.
    eps = 1e-9
    xs = np.concatenate([np.floor(pts[:, 0] + s) for s in (-eps, eps, -eps, eps)])
    ys = np.concatenate([np.floor(pts[:, 1] + s) for s in (-eps, -eps, eps, eps)])
    return ys.astype(np.int64), xs.astype(np.int64)


def _touch_polygon(
    mask: npt.NDArray[np.bool_], poly: Polygon, x0: float, y0: float, res: float
) -> None:
    """Set every cell of ``mask`` that shares a point with ``poly``."""
    _fill_centres(mask, poly, x0, y0, res)
    rows, cols = mask.shape
    rings = [poly.exterior, *poly.interiors]
    for ring in rings:
        coords = (np.asarray(ring.coords) - np.array([x0, y0])) / res
        for a, b in itertools.pairwise(coords):
            rr, cc = _touch_segment(a, b)
            ok = (rr >= 0) & (rr < rows) & (cc >= 0) & (cc < cols)
            mask[rr[ok], cc[ok]] = True


def thin_parts(poly: Polygon, resolution_m: float) -> list[Polygon]:
    """The parts of ``poly`` thinner than two cells (removed by an opening of one cell radius)."""
    # Slightly less than one cell, so an obstacle exactly two cells thick counts as thick.
    r = resolution_m * 0.999
    if poly.buffer(-r).is_empty:
        return [poly]
    opened = poly.buffer(-r, join_style="mitre").buffer(r, join_style="mitre")
    rest = poly.difference(opened)
    if rest.is_empty:
        return []
    eps = _SLIVER_FRACTION * resolution_m
    out: list[Polygon] = []
    for part in _polygons(rest):
        if not part.buffer(-eps).is_empty:
            out.append(part)
    return out


def rasterize(
    obstacles: BaseGeometry | Iterable[Polygon] | None,
    extent: Extent,
    resolution_m: float,
) -> OccupancyGrid:
    """Rasterise obstacle polygons into a FREE/OCCUPIED grid covering ``extent``.

    Args:
        obstacles: shapely (multi)polygons or an iterable of polygons, metres, world frame;
            ``None`` or empty gives an all-FREE grid.
        extent: the terrain bounds; the grid's origin is ``(x_min_m, y_min_m, 0)``.
        resolution_m: cell edge length in metres (> 0).

    Returns:
        An :class:`OccupancyGrid` of shape ``grid_shape(extent, resolution_m)`` with values 0
        (FREE) and 100 (OCCUPIED), following the cell rule in the module docstring.

    Raises:
        ValueError: ``resolution_m`` is not a positive finite number.
    """
    check_resolution_m(resolution_m)
    rows, cols = grid_shape(extent, resolution_m)
    x0, y0 = extent.x_min_m, extent.y_min_m
    occupied = np.zeros((rows, cols), dtype=bool)
    polys = [] if obstacles is None else _polygons(obstacles)
    for poly in polys:
        if poly.is_empty:
            continue
        _fill_centres(occupied, poly, x0, y0, resolution_m)
        for part in thin_parts(poly, resolution_m):
            _touch_polygon(occupied, part, x0, y0, resolution_m)
    data = np.where(occupied, np.int8(OCCUPIED), np.int8(FREE)).astype(np.int8)
    return OccupancyGrid(data=data, resolution_m=resolution_m, origin=(x0, y0, 0.0))


def segment_cells(
    a: tuple[float, float], b: tuple[float, float], grid: OccupancyGrid
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """(row, col) of every cell of ``grid`` (yaw 0) the world segment a–b touches, in the grid.

    A conservative ("supercover") traversal: consecutive cells share an edge, so the cells
    form a 4-connected chain. Useful for line-of-sight checks against walls.
    """
    ox, oy, _ = grid.origin
    res = grid.resolution_m
    p = (np.asarray(a, dtype=np.float64) - (ox, oy)) / res
    q = (np.asarray(b, dtype=np.float64) - (ox, oy)) / res
    rr, cc = _touch_segment(p, q)
    ok = (rr >= 0) & (rr < grid.rows) & (cc >= 0) & (cc < grid.cols)
    cells = np.unique(np.stack([rr[ok], cc[ok]], axis=1), axis=0)
    return cells[:, 0], cells[:, 1]


__all__ = ["grid_shape", "rasterize", "segment_cells", "thin_parts"]
