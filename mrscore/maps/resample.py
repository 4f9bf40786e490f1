"""Bringing an explored map onto the ground-truth grid G, and a ground-truth raster onto the
scoring resolution (``docs/metrics.md``, "Bringing a map onto G").

:class:`GridSampler` is nearest-cell sampling: every G cell takes the value of the map cell
under its centre; G cells whose centre falls outside the map are unknown. Maps may differ
from G in resolution, origin and yaw. Three paths, chosen automatically, give the same
answer:

* ``slice``: same resolution and yaw, origin offset a whole number of cells — pure slicing;
* ``separable``: same yaw, any resolution or offset — a row index per G row and a column
  index per G column (one fancy-index gather);
* ``rotated``: different yaw — the full per-cell transform, processed in row blocks so the
  memory stays bounded.

A known map cell outside G's extent is a map error. Those are counted on G's lattice extended
beyond its extent (the same nearest-cell sampling), so they are measured in G cells of area
r² like every other error.

:class:`MapResampler` brings *classes* onto a lattice and keeps thin walls (metric definition
v2): when the source is finer than the target, every target cell looks at k x k sub-samples
(k = ceil(target resolution / source resolution)), spaced no wider than a source cell so that
every source cell is seen; the cell is OCCUPIED when any sub-sample is, else FREE when FREE
sub-samples are at least as many as UNKNOWN ones, else UNKNOWN. A wall one source cell thick,
along an axis or diagonal, is thus still a closed wall on the coarser lattice. With k = 1 it
is plain nearest-cell sampling.
"""

from __future__ import annotations

import functools
import math
from typing import Literal

import numpy as np
import numpy.typing as npt

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

SamplingMode = Literal["slice", "separable", "rotated"]

# Tolerances: yaw below this is "the same frame"; offsets within this fraction of a cell are
# whole cells. Cell centres of two lattices can sit exactly on each other's cell borders; the
# bias makes that tie deterministic instead of up to floating-point noise.
_YAW_TOL_RAD = 1e-9
_CELL_TOL = 1e-6
_TIE_BIAS = 1e-9
_BLOCK_ROWS = 512


@functools.cache
def _class_table() -> npt.NDArray[np.int8]:
    # The class of every possible int8 cell value, from OccupancyGrid.trinary itself (the one
    # place the thresholds live); a table lookup is ten times faster on large maps.
    values = np.arange(256, dtype=np.uint8).view(np.int8).reshape(1, 256)
    table: npt.NDArray[np.int8] = OccupancyGrid(values, 1.0).trinary()[0]
    table.setflags(write=False)
    return table


def map_classes(grid: OccupancyGrid) -> npt.NDArray[np.int8]:
    """``grid.trinary()`` with the default thresholds: UNKNOWN, FREE or OCCUPIED per cell,
    shape (rows, cols), computed by table lookup."""
    data = np.ascontiguousarray(grid.data, dtype=np.int8)
    out: npt.NDArray[np.int8] = np.take(_class_table(), data.view(np.uint8))
    return out


def _to_grid_m(
    grid: OccupancyGrid, x: npt.ArrayLike, y: npt.ArrayLike
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """World coordinates to metric coordinates in ``grid``'s frame (from its origin corner)."""
    ox, oy, yaw = grid.origin
    c, s = math.cos(yaw), math.sin(yaw)
    dx = np.asarray(x, dtype=np.float64) - ox
    dy = np.asarray(y, dtype=np.float64) - oy
    return c * dx + s * dy, -s * dx + c * dy


def _index(q: npt.NDArray[np.float64], n: int) -> npt.NDArray[np.int64]:
    """Continuous cell coordinates to indices in [0, n); -1 where outside."""
    idx = np.floor(q + _TIE_BIAS).astype(np.int64)
    idx[(idx < 0) | (idx >= n)] = -1
    return idx


class GridSampler:
    """Nearest-cell sampling of a ``source`` map at the cell centres of a ``target`` grid.

    Build it once per (map, G) pair and apply it to every raster of the map (classes,
    first-known times) so they are resampled identically.
    """

    def __init__(self, source: OccupancyGrid, target: OccupancyGrid) -> None:
        self.source = source
        self.target = target
        dyaw = math.remainder(source.origin[2] - target.origin[2], 2 * math.pi)
        self._same_yaw = abs(dyaw) < _YAW_TOL_RAD
        # Target cell (row i, col j) lies at target-frame metres ((j+.5) rt, (i+.5) rt); with
        # equal yaw the source frame is that shifted by d (source-frame metres).
        x0, y0 = target.grid_to_world(np.array([0.0]), np.array([0.0]))
        dx, dy = _to_grid_m(source, x0, y0)
        self._d = (float(dx[0]), float(dy[0]))
        self.mode: SamplingMode = "rotated"
        self._slice_offset = (0, 0)
        if self._same_yaw:
            self.mode = "separable"
            if abs(source.resolution_m - target.resolution_m) <= _CELL_TOL * target.resolution_m:
                oc = self._d[0] / source.resolution_m
                orow = self._d[1] / source.resolution_m
                if abs(oc - round(oc)) < _CELL_TOL and abs(orow - round(orow)) < _CELL_TOL:
                    self.mode = "slice"
                    # target (i, j) == source (i + orow, j + oc)
                    self._slice_offset = (round(orow), round(oc))

    # ------------------------------------------------------------------ lattice ranges

    def _extended_range(self) -> tuple[int, int, int, int]:
        """Target-lattice rows [r0, r1) and cols [c0, c1) that cover both G and the source."""
        s, t = self.source, self.target
        w, h = s.cols * s.resolution_m, s.rows * s.resolution_m
        xs, ys = s.grid_to_world(np.array([0.0, w, w, 0.0]), np.array([0.0, 0.0, h, h]))
        gx, gy = _to_grid_m(t, xs, ys)
        rt = t.resolution_m
        c0 = min(0, math.floor(gx.min() / rt - 0.5))
        c1 = max(t.cols, math.ceil(gx.max() / rt - 0.5) + 1)
        r0 = min(0, math.floor(gy.min() / rt - 0.5))
        r1 = max(t.rows, math.ceil(gy.max() / rt - 0.5) + 1)
        return r0, r1, c0, c1

    def _separable_indices(
        self, r0: int, r1: int, c0: int, c1: int
    ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        s, rt = self.source, self.target.resolution_m
        qc = ((np.arange(c0, c1, dtype=np.float64) + 0.5) * rt + self._d[0]) / s.resolution_m
        qr = ((np.arange(r0, r1, dtype=np.float64) + 0.5) * rt + self._d[1]) / s.resolution_m
        return _index(qr, s.rows), _index(qc, s.cols)

    def _rotated_indices(
        self, r0: int, r1: int, c0: int, c1: int
    ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        s, t = self.source, self.target
        # Source cell coordinates are affine in the target indices: q = q0 + j*dq_j + i*dq_i.
        rt, rs = t.resolution_m, s.resolution_m
        yaw = t.origin[2] - s.origin[2]
        c, sn = math.cos(yaw), math.sin(yaw)
        dx, dy = self._d
        jj = (np.arange(c0, c1, dtype=np.float64) + 0.5) * rt
        ii = (np.arange(r0, r1, dtype=np.float64) + 0.5) * rt
        qc = (dx + c * jj)[None, :] - (sn * ii)[:, None]
        qr = (dy + sn * jj)[None, :] + (c * ii)[:, None]
        ri = _index(qr / rs, s.rows)
        ci = _index(qc / rs, s.cols)
        outside = (ri < 0) | (ci < 0)
        ri[outside] = -1
        ci[outside] = -1
        return ri, ci

    def _gather(
        self, values: npt.NDArray[np.generic], fill: float | int, r0: int, r1: int, c0: int, c1: int
    ) -> npt.NDArray[np.generic]:
        """``values`` (source-shaped) sampled on target rows [r0, r1) x cols [c0, c1)."""
        out = np.full((r1 - r0, c1 - c0), fill, dtype=values.dtype)
        if self.mode in ("slice", "separable"):
            ri, ci = self._separable_indices(r0, r1, c0, c1)
            vr, vc = ri >= 0, ci >= 0
            if vr.any() and vc.any():
                if self.mode == "slice":
                    # Valid indices are one contiguous run: copy a view, no index arrays.
                    rr, cc = ri[vr], ci[vc]
                    src = values[rr[0] : rr[-1] + 1, cc[0] : cc[-1] + 1]
                    rv, cv = np.flatnonzero(vr), np.flatnonzero(vc)
                    out[rv[0] : rv[-1] + 1, cv[0] : cv[-1] + 1] = src
                else:
                    # Two one-axis takes beat one 2-D fancy index by about two to one.
                    rows = np.take(values, ri[vr], axis=0)
                    out[np.ix_(vr, vc)] = np.take(rows, ci[vc], axis=1)
            return out
        for b0 in range(r0, r1, _BLOCK_ROWS):
            b1 = min(r1, b0 + _BLOCK_ROWS)
            ri, ci = self._rotated_indices(b0, b1, c0, c1)
            ok = ri >= 0
            block = out[b0 - r0 : b1 - r0]
            block[ok] = values[ri[ok], ci[ok]]
        return out

    # ------------------------------------------------------------------ public

    @property
    def identity(self) -> bool:
        """True when source and target are the same lattice (sampling changes nothing)."""
        return (
            self.mode == "slice"
            and self._slice_offset == (0, 0)
            and self.source.data.shape == self.target.data.shape
        )

    def sample(self, values: npt.NDArray[np.generic], fill: float | int) -> npt.NDArray[np.generic]:
        """``values`` (shape of the source map) sampled at every target cell centre.

        Returns an array of the target's shape and ``values``' dtype; ``fill`` where the
        centre falls outside the source map. When the two lattices are the same
        (:attr:`identity`) ``values`` itself is returned, not a copy.
        """
        if values.shape != self.source.data.shape:
            msg = f"values of shape {values.shape} do not match the map {self.source.data.shape}"
            raise ValueError(msg)
        if self.identity:
            return values
        return self._gather(values, fill, 0, self.target.rows, 0, self.target.cols)

    def count_outside(self, mask: npt.NDArray[np.bool_]) -> int:
        """Cells of the target lattice, extended beyond the target's extent, whose centre lies
        on a ``True`` cell of ``mask`` (source-shaped) and outside the target's extent."""
        if not mask.any():
            return 0
        t = self.target
        r0, r1, c0, c1 = self._extended_range()
        if (r0, r1, c0, c1) == (0, t.rows, 0, t.cols):
            return 0
        if self.mode == "slice":
            # Same lattice: every source cell is one target cell; count what G does not hold.
            orow, ocol = self._slice_offset
            inside = mask[
                max(0, orow) : max(0, orow + t.rows), max(0, ocol) : max(0, ocol + t.cols)
            ]
            return int(np.count_nonzero(mask)) - int(np.count_nonzero(inside))
        total = 0
        for b0 in range(r0, r1, _BLOCK_ROWS):
            b1 = min(r1, b0 + _BLOCK_ROWS)
            sampled = self._gather(mask, False, b0, b1, c0, c1)
            n = int(np.count_nonzero(sampled))
            # Subtract the part of this block that lies inside G.
            i0, i1 = max(b0, 0), min(b1, t.rows)
            if i0 < i1:
                n -= int(np.count_nonzero(sampled[i0 - b0 : i1 - b0, -c0 : -c0 + t.cols]))
            total += n
        return total


def subsample_factor(source_resolution_m: float, target_resolution_m: float) -> int:
    """k, the sub-samples per axis of a target cell: ceil(target / source resolution), 1 when
    the source is as coarse as the target or coarser."""
    return max(1, math.ceil(target_resolution_m / source_resolution_m - 1e-9))


def pool_classes(subsamples: list[npt.NDArray[np.int8]]) -> npt.NDArray[np.int8]:
    """The class of each cell from its sub-samples' classes (the rule of
    :class:`MapResampler`): OCCUPIED when any is, else FREE when FREE ones are at least as many
    as UNKNOWN ones, else UNKNOWN."""
    if len(subsamples) == 1:
        return subsamples[0]
    occupied = np.zeros(subsamples[0].shape, dtype=bool)
    balance = np.zeros(subsamples[0].shape, dtype=np.int32)  # FREE minus UNKNOWN sub-samples
    for sub in subsamples:
        occupied |= sub == OCCUPIED
        balance += sub == FREE
        balance -= sub == UNKNOWN
    out = np.full(occupied.shape, UNKNOWN, dtype=np.int8)
    out[balance >= 0] = FREE
    out[occupied] = OCCUPIED
    return out


class MapResampler:
    """The classes of a ``source`` map on a ``target`` lattice, thin walls kept (module
    docstring). Build it once per (map, G) pair and apply it to the map's classes and to its
    first-known times, so both are brought over identically."""

    def __init__(self, source: OccupancyGrid, target: OccupancyGrid) -> None:
        self.source = source
        self.target = target
        self.k = subsample_factor(source.resolution_m, target.resolution_m)
        self.base = GridSampler(source, target)
        if self.k == 1:
            self._samplers = [self.base]
            return
        rt, yaw = target.resolution_m, target.origin[2]
        c, s = math.cos(yaw), math.sin(yaw)
        shifts = ((np.arange(self.k) + 0.5) / self.k - 0.5) * rt
        shape_only = np.broadcast_to(np.int8(UNKNOWN), target.data.shape)
        self._samplers = []
        for oy in shifts:
            for ox in shifts:
                # The target lattice moved by (ox, oy) in its own frame: its cell centres are
                # the sub-sample points of the target's cells.
                x = target.origin[0] + c * ox - s * oy
                y = target.origin[1] + s * ox + c * oy
                lattice = OccupancyGrid(data=shape_only, resolution_m=rt, origin=(x, y, yaw))
                self._samplers.append(GridSampler(source, lattice))

    @property
    def identity(self) -> bool:
        """True when source and target are the same lattice."""
        return self.k == 1 and self.base.identity

    def classes(self, source_classes: npt.NDArray[np.int8]) -> npt.NDArray[np.int8]:
        """``source_classes`` (source-shaped) on the target; UNKNOWN off the source. The
        array itself is returned when the lattices are the same."""
        subs = [
            np.asarray(sp.sample(source_classes, UNKNOWN), dtype=np.int8)
            for sp in self._samplers
        ]
        return pool_classes(subs)

    def first_known(
        self,
        first_known_s: npt.NDArray[np.float32],
        source_classes: npt.NDArray[np.int8],
        target_classes: npt.NDArray[np.int8],
    ) -> npt.NDArray[np.float32]:
        """First-known times on the target: for each target cell, the earliest first-known time
        of its sub-samples that have the cell's class (NaN where the cell is unknown or no
        such time is recorded)."""
        if self.k == 1:
            return np.asarray(self.base.sample(first_known_s, np.nan), dtype=np.float32)
        out = np.full(target_classes.shape, np.inf, dtype=np.float32)
        for sp in self._samplers:
            sub_class = sp.sample(source_classes, UNKNOWN)
            sub_time = np.asarray(sp.sample(first_known_s, np.nan), dtype=np.float32)
            agree = (sub_class == target_classes) & ~np.isnan(sub_time)
            np.minimum(out, np.where(agree, sub_time, np.inf), out=out)
        out[np.isinf(out) | (target_classes == UNKNOWN)] = np.nan
        return out

    def count_outside(self, source_classes: npt.NDArray[np.int8]) -> tuple[int, int]:
        """(FREE, OCCUPIED) cells of the target lattice, extended beyond the target's extent,
        that the source makes known outside the target's extent (each one a map error)."""
        if self.k == 1:
            return (
                self.base.count_outside(source_classes == FREE),
                self.base.count_outside(source_classes == OCCUPIED),
            )
        if not (source_classes != UNKNOWN).any():
            return 0, 0
        t = self.target
        r0, r1, c0, c1 = self.base._extended_range()
        if (r0, r1, c0, c1) == (0, t.rows, 0, t.cols):
            return 0, 0
        free = occupied = 0
        for b0 in range(r0, r1, _BLOCK_ROWS):
            b1 = min(r1, b0 + _BLOCK_ROWS)
            subs = [
                np.asarray(sp._gather(source_classes, UNKNOWN, b0, b1, c0, c1), dtype=np.int8)
                for sp in self._samplers
            ]
            pooled = pool_classes(subs)
            i0, i1 = max(b0, 0), min(b1, t.rows)
            if i0 < i1:  # the part of this block inside G is not outside
                pooled[i0 - b0 : i1 - b0, -c0 : -c0 + t.cols] = UNKNOWN
            free += int(np.count_nonzero(pooled == FREE))
            occupied += int(np.count_nonzero(pooled == OCCUPIED))
        return free, occupied


def resample_to_grid(map: OccupancyGrid, target: OccupancyGrid) -> npt.NDArray[np.int8]:
    """Classes of ``map`` resampled onto ``target``'s cells (:class:`MapResampler`).

    Args:
        map: the explored map (any resolution, origin, yaw).
        target: the ground-truth grid G defining the output lattice.

    Returns:
        int8 array of shape (target.rows, target.cols): UNKNOWN (-1), FREE (0) or OCCUPIED
        (100), from ``map.trinary()``; UNKNOWN where the map does not reach.
    """
    out = MapResampler(map, target).classes(map_classes(map))
    return out.astype(np.int8, copy=False)


def known_outside_cells(map: OccupancyGrid, target: OccupancyGrid) -> int:
    """Number of G-lattice cells outside ``target``'s extent on which ``map`` is known (each
    one a map error)."""
    return sum(MapResampler(map, target).count_outside(map_classes(map)))
