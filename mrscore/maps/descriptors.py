"""Terrain descriptors computed from the ground truth (``docs/reference_setups.md``): areas,
obstacle density, road forks, dead ends and the corridor width distribution.

The skeleton
------------
Road forks and dead ends are read off the skeleton of the reachable free space R (FREE cells
8-connected to a start cell). R is thinned to a one-cell-wide 8-connected skeleton
(:func:`skimage.morphology.skeletonize`); with ``D`` the distance (metres) from a skeleton
cell to the nearest cell outside R, a branch that ends in an end point ``e`` and meets the rest
of the skeleton at a junction ``j`` is a *spur* — an artefact of a convex corner of R rather
than a corridor — when ``length(branch) + D(e) < SPUR_FACTOR * D(j)``. A spur into a corner of
a corridor of half-width ``w`` has length about ``sqrt(2) * w`` and ends near the corner
(``D(e) ~ 0``), so it falls under ``2 * w``; a real dead-end corridor reaches at least one
corridor width beyond the junction and ends with ``D(e) ~ w``. Spurs are removed repeatedly
until none is left. Junction cells (three or more skeleton neighbours) closer to each other
than their local half-width are merged into one *road fork*; *dead ends* are the remaining
end points (cells with one skeleton neighbour).

Corridor width is ``2 * D`` sampled on every remaining skeleton cell, where D is the
Euclidean distance transform of R (cell centre to the nearest cell centre outside R): exact
to within one cell.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, ConfigDict
from scipy import ndimage
from skimage import morphology as _morphology

from mrscore.maps.grid import OCCUPIED
from mrscore.maps.ground_truth import GroundTruth, scoring_doors, start_cells
from mrscore.maps.regions import explorable_region, reachable_free
from mrscore.spec.setup import Setup

#: A branch is a spur when its length plus its end's clearance is below this many times the
#: clearance at its junction (see the module docstring).
SPUR_FACTOR = 2.0
#: Pruning passes at most (each pass removes every current spur).
_MAX_PASSES = 20

#: skimage's thinning to a one-cell-wide 8-connected skeleton (bool image -> bool image).
skeletonize: Callable[[npt.NDArray[np.bool_]], npt.NDArray[np.bool_]] = _morphology.skeletonize

#: Decimals kept: areas and ratios, like the metrics' areas, lose only the noise of the
#: floating-point products of cell counts (``6400.000000000001``); widths keep millimetres.
AREA_DECIMALS = 9
WIDTH_DECIMALS = 3

_EIGHT = np.ones((3, 3), dtype=bool)
_OFFSETS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


class CorridorWidth(BaseModel):
    """Distribution of the corridor width along the skeleton, metres."""

    model_config = ConfigDict(frozen=True)

    min: float
    p10: float
    median: float
    mean: float
    p90: float
    max: float


class TerrainDescriptors(BaseModel):
    """What a terrain looks like to an explorer, from its ground truth at ``resolution_m``.

    Attributes:
        resolution_m: cell size the descriptors were computed at.
        terrain_area_m2: area of the extent.
        explorable_area_m2: P of the metric definition (reachable FREE cells plus the
            OCCUPIED cells 8-adjacent to them).
        free_area_m2: reachable FREE cells only.
        occupied_area_m2: every OCCUPIED cell of the grid.
        obstacle_density: ``occupied_area_m2 / terrain_area_m2`` (walls included).
        road_forks: junctions of the pruned skeleton of the reachable free space.
        dead_ends: end points of that skeleton.
        corridor_width_m: width distribution (metres) along the skeleton; ``None`` when
            nothing is reachable.
    """

    model_config = ConfigDict(frozen=True)

    resolution_m: float
    terrain_area_m2: float
    explorable_area_m2: float
    free_area_m2: float
    occupied_area_m2: float
    obstacle_density: float
    road_forks: int
    dead_ends: int
    corridor_width_m: CorridorWidth | None


def _neighbour_count(skel: npt.NDArray[np.bool_]) -> npt.NDArray[np.int32]:
    k = np.ones((3, 3), dtype=np.int32)
    k[1, 1] = 0
    counts: npt.NDArray[np.int32] = ndimage.convolve(skel.astype(np.int32), k, mode="constant")
    return np.where(skel, counts, 0)


def _trace(
    skel: npt.NDArray[np.bool_], counts: npt.NDArray[np.int32], start: tuple[int, int]
) -> tuple[list[tuple[int, int]], float, tuple[int, int] | None]:
    """Walk from end point ``start`` to the first junction: (cells before it, length in
    cells, the junction or None when the walk ends at another end point)."""
    path = [start]
    seen = {start}
    length = 0.0
    cur = start
    rows, cols = skel.shape
    while True:
        if cur != start and counts[cur] >= 3:
            return path[:-1], length, cur
        nxt: list[tuple[int, int]] = []
        for dr, dc in _OFFSETS:
            r, c = cur[0] + dr, cur[1] + dc
            if 0 <= r < rows and 0 <= c < cols and skel[r, c] and (r, c) not in seen:
                nxt.append((r, c))
        if not nxt:
            return path, length, None
        # Step onto a junction cell if one is adjacent (cells around a junction often touch
        # each other too); otherwise prefer an edge neighbour over a diagonal one.
        nxt.sort(key=lambda p: (counts[p] < 3, abs(p[0] - cur[0]) + abs(p[1] - cur[1])))
        step = nxt[0]
        length += math.hypot(step[0] - cur[0], step[1] - cur[1])
        path.append(step)
        seen.add(step)
        cur = step


def prune_skeleton(
    skeleton: npt.NDArray[np.bool_], clearance: npt.NDArray[np.float64]
) -> npt.NDArray[np.bool_]:
    """Remove spurs from ``skeleton`` (rule in the module docstring).

    Args:
        skeleton: bool (rows, cols), one cell wide, 8-connected.
        clearance: distance to the nearest obstacle cell, in cells, same shape.
    """
    skel = skeleton.copy()
    for _ in range(_MAX_PASSES):
        counts = _neighbour_count(skel)
        ends = list(zip(*np.nonzero(skel & (counts == 1)), strict=True))
        removed = False
        for end in ends:
            e = (int(end[0]), int(end[1]))
            if not skel[e]:
                continue
            path, length, junction = _trace(skel, counts, e)
            if junction is None:
                continue  # an isolated segment is a whole corridor, not a spur
            if length + clearance[e] < SPUR_FACTOR * clearance[junction]:
                for p in path:
                    skel[p] = False
                removed = True
        if not removed:
            break
        # Re-thin: removing a branch can leave a stub cell at its junction.
        skel = skeletonize(skel)
    return skel


def skeleton_features(
    reachable: npt.NDArray[np.bool_],
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.float64], int, int]:
    """Pruned skeleton, clearance (cells), road forks and dead ends of a free region."""
    padded = np.pad(reachable, 1, constant_values=False)
    clearance = ndimage.distance_transform_edt(padded)
    skel = skeletonize(padded)
    skel = prune_skeleton(skel, clearance)
    counts = _neighbour_count(skel)
    junctions = skel & (counts >= 3)
    dead_ends = int(np.count_nonzero(skel & (counts == 1)))
    forks = 0
    if junctions.any():
        # Junction cells within their local half-width of each other are one fork.
        labels, n = ndimage.label(junctions, structure=_EIGHT)
        centres = np.array(ndimage.center_of_mass(junctions, labels, range(1, n + 1)))
        radius = np.array(
            ndimage.maximum(clearance, labels, range(1, n + 1)), dtype=np.float64
        ).reshape(-1)
        parent = list(range(n))

        def find(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        for a in range(n):
            for b in range(a + 1, n):
                if np.hypot(*(centres[a] - centres[b])) < max(radius[a], radius[b]):
                    parent[find(a)] = find(b)
        forks = len({find(i) for i in range(n)})
    return skel[1:-1, 1:-1], clearance[1:-1, 1:-1], forks, dead_ends


def describe_grid(
    classes: npt.NDArray[np.int8],
    starts: list[tuple[int, int]],
    resolution_m: float,
) -> TerrainDescriptors:
    """Descriptors of a FREE/OCCUPIED grid (row 0 at the origin) seen from ``starts``."""
    a = resolution_m * resolution_m
    reachable = reachable_free(classes, starts)
    explorable = explorable_region(classes, starts, "explorable")
    occupied = int(np.count_nonzero(classes == OCCUPIED))

    def area(cells: int) -> float:
        return round(cells * a, AREA_DECIMALS)

    width: CorridorWidth | None = None
    forks = dead_ends = 0
    if reachable.any():
        skel, clearance, forks, dead_ends = skeleton_features(reachable)
        samples = 2.0 * clearance[skel] * resolution_m
        if samples.size == 0:  # a single cell: take the region's own clearance
            samples = np.array([2.0 * clearance.max() * resolution_m])
        p10, median, p90 = np.percentile(samples, [10, 50, 90])
        width = CorridorWidth(
            **{
                name: round(float(value), WIDTH_DECIMALS)
                for name, value in (
                    ("min", samples.min()),
                    ("p10", p10),
                    ("median", median),
                    ("mean", samples.mean()),
                    ("p90", p90),
                    ("max", samples.max()),
                )
            }
        )
    return TerrainDescriptors(
        resolution_m=resolution_m,
        terrain_area_m2=area(classes.size),
        explorable_area_m2=area(int(np.count_nonzero(explorable))),
        free_area_m2=area(int(np.count_nonzero(reachable))),
        occupied_area_m2=area(occupied),
        obstacle_density=round(occupied / classes.size, AREA_DECIMALS),
        road_forks=forks,
        dead_ends=dead_ends,
        corridor_width_m=width,
    )


def describe(
    setup: Setup, gt: GroundTruth, resolution_m: float | None = None
) -> TerrainDescriptors:
    """Terrain descriptors of ``setup``'s ground truth ``gt`` (from
    :func:`mrscore.adapters.ground_truth.load_ground_truth`), with the doors open that the
    metrics open (:func:`mrscore.maps.ground_truth.scoring_doors`).

    Args:
        setup: the setup (its start poses and protocol).
        gt: its ground truth.
        resolution_m: cell size; default ``protocol.scoring_resolution_m``.

    Raises:
        GroundTruthError: a start pose is off the map.
    """
    res = setup.protocol.scoring_resolution_m if resolution_m is None else resolution_m
    grid = gt.grid(res, scoring_doors(setup, gt))
    starts = start_cells(setup, grid)
    return describe_grid(grid.data, starts, res)


__all__ = [
    "AREA_DECIMALS",
    "SPUR_FACTOR",
    "WIDTH_DECIMALS",
    "CorridorWidth",
    "TerrainDescriptors",
    "describe",
    "describe_grid",
    "prune_skeleton",
    "skeleton_features",
]
