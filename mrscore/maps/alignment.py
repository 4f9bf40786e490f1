"""Rigid 2-D alignment of a foreign occupancy map to the ground truth (pure numpy/scipy).

A map recorded by another stack lives in that stack's own map frame. Its occupied cells are
matched against the ground truth's occupied cells in two steps:

1. a global coarse search: for every yaw on a 2° grid, the map's occupied cells are
   rasterised at a coarse resolution and cross-correlated (FFT) with a smoothed image of the
   ground-truth walls, which gives the best translation for that yaw;
2. an ICP refinement at full resolution (nearest ground-truth occupied cell, outliers beyond
   a shrinking distance rejected, closed-form 2-D Procrustes step).

The transform maps a point ``p`` of the map's world frame into the ground-truth frame as
``R(yaw_rad) p + (x_m, y_m)``. The residual is the RMS distance (m) of the map's occupied
cells to the nearest ground-truth occupied cell after alignment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mrscore.maps.grid import OCCUPIED, OccupancyGrid

if TYPE_CHECKING:
    from scipy.spatial import cKDTree

#: Yaw step of the coarse search, degrees.
COARSE_YAW_STEP_DEG = 2.0
#: Yaw peaks of the coarse search refined by ICP.
COARSE_CANDIDATES = 6
#: The coarse search rasterises at a resolution giving about this many cells on the long side.
COARSE_CELLS = 160
#: Occupied cells used by the ICP step at most (a random, seeded subset beyond that).
MAX_ICP_POINTS = 20_000
#: A cell is an inlier when its distance to the ground truth is below this many GT cells.
INLIER_CELLS = 2.0


@dataclass(frozen=True)
class Alignment:
    """A rigid transform of a map into the ground-truth frame, and how well it fits.

    Attributes:
        x_m, y_m: translation, metres.
        yaw_rad: rotation, radians, counter-clockwise.
        residual_m: RMS distance of the map's occupied cells to the nearest ground-truth
            occupied cell after alignment (NaN when there is nothing to compare).
        inlier_fraction: fraction of the map's occupied cells within
            :data:`INLIER_CELLS` ground-truth cells of a ground-truth occupied cell.
    """

    x_m: float
    y_m: float
    yaw_rad: float
    residual_m: float = math.nan
    inlier_fraction: float = math.nan

    def apply(self, xy: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Transform points (N, 2) in metres from the map frame to the ground-truth frame."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        rot = np.array([[c, -s], [s, c]])
        out: npt.NDArray[np.float64] = xy @ rot.T + np.array([self.x_m, self.y_m])
        return out


def occupied_points(grid: OccupancyGrid) -> npt.NDArray[np.float64]:
    """World coordinates (N, 2), metres, of the centres of the grid's occupied cells."""
    rows, cols = np.nonzero(grid.trinary() == OCCUPIED)
    gx = (cols.astype(np.float64) + 0.5) * grid.resolution_m
    gy = (rows.astype(np.float64) + 0.5) * grid.resolution_m
    x, y = grid.grid_to_world(gx, gy)
    return np.column_stack([x, y])


def _rotate(xy: npt.NDArray[np.float64], yaw: float) -> npt.NDArray[np.float64]:
    c, s = math.cos(yaw), math.sin(yaw)
    out: npt.NDArray[np.float64] = xy @ np.array([[c, s], [-s, c]])
    return out


def _rasterise(
    xy: npt.NDArray[np.float64], res: float, pad: int = 0
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Count points per cell of an axis-aligned grid; returns (image, lower-left corner)."""
    lo = xy.min(axis=0) - pad * res
    idx = np.floor((xy - lo) / res).astype(np.int64)
    shape = idx.max(axis=0) + 1 + pad
    img = np.zeros((int(shape[1]), int(shape[0])), dtype=np.float64)
    np.add.at(img, (idx[:, 1], idx[:, 0]), 1.0)
    return img, lo


def _coarse_search(
    src: npt.NDArray[np.float64], dst: npt.NDArray[np.float64], res: float, keep: int
) -> list[tuple[float, float, float]]:
    """The ``keep`` best (x, y, yaw) on the yaw grid, by FFT cross-correlation of rasterised
    point sets (local maxima over yaw, best first). Several are kept because at a coarse
    resolution the true yaw may score a little below a neighbouring wrong one."""
    # Imported here: scipy.signal (and the scipy.stats it pulls in) takes about a second to
    # import, which every ``mrscore score`` would pay for an alignment few runs ask for.
    from scipy import ndimage, signal

    dst_img, dst_lo = _rasterise(dst, res, pad=2)
    # Closeness to a wall: 1 on a wall, falling off over about a coarse cell.
    dist = ndimage.distance_transform_edt(dst_img == 0)
    field = np.exp(-0.5 * dist**2)
    scored: list[tuple[float, float, float, float]] = []
    for deg in np.arange(0.0, 360.0, COARSE_YAW_STEP_DEG):
        yaw = math.radians(float(deg))
        img, lo = _rasterise(_rotate(src, yaw), res)
        corr = signal.fftconvolve(field, img[::-1, ::-1], mode="full")
        m = np.unravel_index(int(np.argmax(corr)), corr.shape)
        k_row = int(m[0]) - (img.shape[0] - 1)
        k_col = int(m[1]) - (img.shape[1] - 1)
        tx = float(dst_lo[0] + k_col * res - lo[0])
        ty = float(dst_lo[1] + k_row * res - lo[1])
        scored.append((float(corr[m]), tx, ty, yaw))
    n = len(scored)
    peaks = [
        scored[i]
        for i in range(n)
        if scored[i][0] >= scored[i - 1][0] and scored[i][0] >= scored[(i + 1) % n][0]
    ]
    peaks.sort(key=lambda c: -c[0])
    return [(x, y, yaw) for _, x, y, yaw in peaks[:keep]]


def _icp(
    src: npt.NDArray[np.float64],
    tree: cKDTree,
    dst: npt.NDArray[np.float64],
    start: tuple[float, float, float],
    max_dist_m: float,
    min_dist_m: float,
    iterations: int = 60,
) -> tuple[float, float, float]:
    x, y, yaw = start
    gate = max_dist_m
    for _ in range(iterations):
        moved = Alignment(x, y, yaw).apply(src)
        d, idx = tree.query(moved, distance_upper_bound=gate)
        ok = np.isfinite(d)
        if int(ok.sum()) < 3:
            break
        a = src[ok]
        b = dst[idx[ok]]
        ca, cb = a.mean(axis=0), b.mean(axis=0)
        h = (a - ca).T @ (b - cb)
        new_yaw = math.atan2(h[0, 1] - h[1, 0], h[0, 0] + h[1, 1])
        c, s = math.cos(new_yaw), math.sin(new_yaw)
        rot = np.array([[c, -s], [s, c]])
        t = cb - rot @ ca
        step = math.hypot(float(t[0]) - x, float(t[1]) - y) + abs(new_yaw - yaw)
        x, y, yaw = float(t[0]), float(t[1]), new_yaw
        gate = max(min_dist_m, gate * 0.7)
        if step < 1e-6 and gate == min_dist_m:
            break
    return x, y, math.atan2(math.sin(yaw), math.cos(yaw))


def _fit(src: npt.NDArray[np.float64], tree: cKDTree, inlier_m: float, a: Alignment) -> Alignment:
    d, _ = tree.query(a.apply(src))
    return Alignment(
        a.x_m,
        a.y_m,
        a.yaw_rad,
        residual_m=float(np.sqrt(np.mean(d * d))),
        inlier_fraction=float(np.mean(d <= inlier_m)),
    )


def estimate_alignment(
    map: OccupancyGrid,
    ground_truth: OccupancyGrid,
    *,
    initial: tuple[float, float, float] = (0.0, 0.0, 0.0),
    seed: int = 0,
) -> Alignment:
    """Estimate the rigid transform that brings ``map`` onto ``ground_truth``.

    Args:
        map: the foreign map, in its own frame.
        ground_truth: the ground-truth grid in the world frame.
        initial: a guess (x_m, y_m, yaw_rad); refined too, and kept if it fits better than
            the global search's result.
        seed: seed of the subset of cells used by ICP on very large maps.

    Returns:
        The transform with its residual (m) and inlier fraction.

    Raises:
        ValueError: either grid has no occupied cell (nothing to align on).
    """
    src_all = occupied_points(map)
    dst = occupied_points(ground_truth)
    if src_all.shape[0] == 0 or dst.shape[0] == 0:
        which = "map" if src_all.shape[0] == 0 else "ground truth"
        msg = f"the {which} has no occupied cell; alignment needs walls to match"
        raise ValueError(msg)
    src = src_all
    if src.shape[0] > MAX_ICP_POINTS:
        rng = np.random.default_rng(seed)
        src = src[rng.choice(src.shape[0], MAX_ICP_POINTS, replace=False)]
    from scipy.spatial import cKDTree

    tree = cKDTree(dst)
    res = max(map.resolution_m, ground_truth.resolution_m)
    inlier_m = INLIER_CELLS * ground_truth.resolution_m
    span = float(max(np.ptp(dst, axis=0).max(), np.ptp(src, axis=0).max(), res))
    coarse_res = max(res, span / COARSE_CELLS)
    starts = [*_coarse_search(src, dst, coarse_res, COARSE_CANDIDATES), initial]
    candidates = [_icp(src, tree, dst, start, 3.0 * coarse_res, res) for start in starts]
    fits = [_fit(src_all, tree, inlier_m, Alignment(*c)) for c in candidates]
    return min(fits, key=lambda f: (-round(f.inlier_fraction, 3), f.residual_m))


def apply_alignment(grid: OccupancyGrid, alignment: Alignment) -> OccupancyGrid:
    """The same grid moved into the ground-truth frame: the transform is composed into the
    grid's origin, cells are not resampled."""
    ox, oy, oyaw = grid.origin
    nx, ny = alignment.apply(np.array([[ox, oy]]))[0]
    yaw = math.atan2(math.sin(oyaw + alignment.yaw_rad), math.cos(oyaw + alignment.yaw_rad))
    return OccupancyGrid(
        data=grid.data, resolution_m=grid.resolution_m, origin=(float(nx), float(ny), yaw)
    )
