"""What the metrics of one run are computed from, prepared once: the ground truth G and its
explorable region E, the coverage history of every map, the end map on G, the trajectories,
t0 and the run's end. Everything here is arrays and numbers; files and setups stay outside.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from mrscore.metrics.coverage import (
    CoverageSeries,
    cells_needed,
    coverage_curve,
    time_grid,
)
from mrscore.metrics.paths import fleet_motion_start_s, path_length_m
from mrscore.metrics.quality import (
    ClassCounts,
    class_counts,
    map_error_cells,
    tolerant_error_cells,
)
from mrscore.metrics.resample import GridSampler, map_classes
from mrscore.runlog.model import MERGED, MapSnapshot, MapSource, RunEvent
from mrscore.trajectories.trajectory import Trajectory


@dataclass(frozen=True, eq=False)
class EndMap:
    """The explored map at the end of the run, on G.

    Attributes:
        name: robot name or ``merged``.
        classes: int8 (rows, cols) on G: UNKNOWN, FREE or OCCUPIED.
        outside_free: FREE cells the map holds beyond G's extent (G-lattice cells).
        outside_occupied: OCCUPIED cells the map holds beyond G's extent.
        choice: why this map: ``merged map`` or ``robot map with the highest coverage``.
    """

    name: str
    classes: npt.NDArray[np.int8]
    outside_free: int
    outside_occupied: int
    choice: str

    @property
    def outside_cells(self) -> int:
        """Known cells beyond G's extent (each an error)."""
        return self.outside_free + self.outside_occupied


@dataclass(frozen=True, eq=False)
class MetricInputs:
    """The prepared inputs of every metric of one run.

    Attributes:
        truth: int8 (rows, cols), G's classes (FREE / OCCUPIED; UNKNOWN where G has none).
        explorable: bool (rows, cols), E under ``area_basis``.
        free_region: bool (rows, cols), E under the free-only basis (None if not given).
        area_basis: ``explorable`` or ``free``: which region ``explorable`` is.
        resolution_m: G's cell edge r in metres; a = r².
        series: the maps c(t) is taken over (each robot's, else the merged one).
        coverage_source: ``robots``, ``merged`` or ``none``.
        end_map: the explored map at the end, or None when the run has no map.
        robot_maps: how many robots have maps.
        overlap_cells: cells of E known in two or more robots' final maps.
        trajectories: one trajectory per robot (ground truth preferred).
        pose_sources: the source used per robot.
        t0_s: the instant the first robot starts moving (or the fallback named by t0_source).
        t0_source: ``motion``, ``first pose`` (nobody moved) or ``run start``.
        t_end_s: the end of the run.
        target_fraction: the protocol's target coverage.
        timeout_s: the protocol's timeout.
        sampling_rate_hz: instants per second at which c(t) is sampled.
        map_time_known: False when the input is a single final map without a time.
        collisions: events of kind ``collision``.
        tolerance_cells: k for map quality with tolerance.
    """

    truth: npt.NDArray[np.int8]
    explorable: npt.NDArray[np.bool_]
    free_region: npt.NDArray[np.bool_] | None
    area_basis: str
    resolution_m: float
    series: tuple[CoverageSeries, ...]
    coverage_source: str
    end_map: EndMap | None
    robot_maps: int
    overlap_cells: int | None
    trajectories: Mapping[str, Trajectory]
    pose_sources: Mapping[str, str]
    t0_s: float
    t0_source: str
    t_end_s: float
    target_fraction: float
    timeout_s: float
    sampling_rate_hz: float
    map_time_known: bool = True
    collisions: int = 0
    tolerance_cells: int = 1

    @property
    def cell_area_m2(self) -> float:
        """a = r², m²."""
        return self.resolution_m * self.resolution_m

    @cached_property
    def explorable_cells(self) -> int:
        """|E|."""
        return int(np.count_nonzero(self.explorable))

    @property
    def explorable_area_m2(self) -> float:
        """P = |E|·a, m²."""
        return self.explorable_cells * self.cell_area_m2

    def reaching(self, fraction: float) -> tuple[float, str] | None:
        """(first instant in s with c(t) >= fraction, the map that got there first), or None.

        c(t) is the maximum over :attr:`series`, so it reaches a level as soon as one map does.
        """
        if self.explorable_cells == 0:
            return None
        n = cells_needed(fraction, self.explorable_cells)
        best: tuple[float, str] | None = None
        for s in self.series:
            t = s.first_reaching(n)
            if t is not None and (best is None or t < best[0]):
                best = (t, s.name)
        return best

    @cached_property
    def reached(self) -> tuple[float, str] | None:
        """Where the target was reached, within the timeout: (instant s, map name) or None."""
        hit = self.reaching(self.target_fraction)
        if hit is None or max(hit[0], self.t0_s) - self.t0_s > self.timeout_s:
            return None
        return hit

    @property
    def stop_s(self) -> float:
        """The end of the exploration: the instant the target was reached, else the run's end."""
        if self.map_time_known and self.reached is not None:
            return max(self.reached[0], self.t0_s)
        return self.t_end_s

    @cached_property
    def distances_m(self) -> dict[str, float]:
        """Planar path length (m) of every robot between t0 and :attr:`stop_s`, by robot name
        (sorted); computed once, as the cost, the efficiency and the per-robot distances all
        read it."""
        return {
            r: path_length_m(tr, self.t0_s, self.stop_s)
            for r, tr in sorted(self.trajectories.items())
        }

    @cached_property
    def curve(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(instants s, c(t)) on the sampling grid over [t0, t_end]."""
        t = time_grid(self.series, self.t0_s, self.t_end_s, self.sampling_rate_hz)
        return t, coverage_curve(self.series, self.explorable_cells, t)

    @cached_property
    def end_error_cells(self) -> int:
        """|error| of the end map: known cells whose class differs from G, plus those beyond
        G's extent (0 without an end map)."""
        if self.end_map is None:
            return 0
        return map_error_cells(self.end_map.classes, self.truth, self.end_map.outside_cells)

    @cached_property
    def end_error_cells_tolerant(self) -> int:
        """|error| of the end map with a tolerance of :attr:`tolerance_cells` cells."""
        if self.end_map is None:
            return 0
        return tolerant_error_cells(
            self.end_map.classes, self.truth, self.tolerance_cells, self.end_map.outside_cells
        )

    @cached_property
    def end_class_counts(self) -> dict[int, ClassCounts]:
        """Per-class agreement of the end map with G: {FREE: ..., OCCUPIED: ...}."""
        if self.end_map is None:
            return {}
        end = self.end_map
        return {
            FREE: class_counts(end.classes, self.truth, self.explorable, FREE, end.outside_free),
            OCCUPIED: class_counts(
                end.classes, self.truth, self.explorable, OCCUPIED, end.outside_occupied
            ),
        }

    @cached_property
    def end_known_cells(self) -> int:
        """|K(end) ∩ E|."""
        if self.end_map is None:
            return 0
        return int(np.count_nonzero((self.end_map.classes != UNKNOWN) & self.explorable))


def _snapshot_on_grid(
    snap: MapSnapshot, truth_grid: OccupancyGrid, explorable: npt.NDArray[np.bool_]
) -> tuple[
    GridSampler, npt.NDArray[np.int8], npt.NDArray[np.int8], int, npt.NDArray[np.float32] | None
]:
    """(sampler, map classes, classes on G, |K ∩ E|, first-known times of K ∩ E cells)."""
    sampler = GridSampler(snap.grid, truth_grid)
    own = map_classes(snap.grid)
    classes = sampler.sample(own, UNKNOWN).astype(np.int8, copy=False)
    ke = (classes != UNKNOWN) & explorable
    count = int(np.count_nonzero(ke))
    times: npt.NDArray[np.float32] | None = None
    if snap.first_known_s is not None:
        fk = sampler.sample(snap.first_known_s.astype(np.float32, copy=False), np.nan)
        # float32 like the raster: sorting 16 M float32 values is six times faster.
        times = fk[ke]  # a copy even when the sampler returned the raster itself
        # A known cell without a first-known time became known at the latest at the snapshot;
        # none can have become known after it.
        t_snap = np.float32(snap.t_s)
        times[np.isnan(times)] = t_snap
        np.minimum(times, t_snap, out=times)
    return sampler, own, classes, count, times


def prepare_inputs(
    truth_grid: OccupancyGrid,
    explorable: npt.NDArray[np.bool_],
    maps: MapSource,
    trajectories: Mapping[str, Trajectory],
    *,
    target_fraction: float,
    timeout_s: float,
    sampling_rate_hz: float,
    free_region: npt.NDArray[np.bool_] | None = None,
    area_basis: str = "explorable",
    pose_sources: Mapping[str, str] | None = None,
    start_time_s: float | None = None,
    end_time_s: float | None = None,
    map_time_known: bool = True,
    events: Iterable[RunEvent] = (),
    tolerance_cells: int = 1,
) -> MetricInputs:
    """Resample every map snapshot onto G once and collect what the metrics need.

    Args:
        truth_grid: G at the scoring resolution (values 0 / 100, -1 where G has no class).
        explorable: bool mask of E on G, shape (rows, cols).
        maps: the run's map snapshots (per robot and/or :data:`MERGED`).
        trajectories: one trajectory per robot (choose the source before calling).
        target_fraction, timeout_s, sampling_rate_hz: from the protocol.
        free_region: E under the free-only basis, for the extras that use it.
        start_time_s, end_time_s: the run's start and end when known (s); the end defaults to
            the last snapshot or pose.
        map_time_known: False for a single final map without a time.

    Raises:
        ValueError: when ``explorable`` does not have G's shape (a bug in the caller).
    """
    truth = map_classes(truth_grid)
    if explorable.shape != truth.shape:
        msg = f"explorable mask {explorable.shape} does not match G {truth.shape}"
        raise ValueError(msg)
    names = list(maps.robots())
    robot_names = [n for n in names if n != MERGED]
    series: list[CoverageSeries] = []
    merged_series: CoverageSeries | None = None
    overlap = np.zeros(truth.shape, dtype=np.uint8) if robot_names else None
    end: tuple[str, int, GridSampler, npt.NDArray[np.int8], npt.NDArray[np.int8]] | None = None
    merged_end: tuple[GridSampler, npt.NDArray[np.int8], npt.NDArray[np.int8]] | None = None
    last_time = -math.inf
    for name in names:
        times = list(maps.times(name))
        counts: list[int] = []
        fks: list[npt.NDArray[np.float32] | None] = []
        final: tuple[GridSampler, npt.NDArray[np.int8], npt.NDArray[np.int8]] | None = None
        for k in range(len(times)):
            sampler, own, classes, count, fk = _snapshot_on_grid(
                maps.snapshot(name, k), truth_grid, explorable
            )
            counts.append(count)
            fks.append(fk)
            final = (sampler, own, classes)
        if final is None:
            continue
        last_time = max(last_time, times[-1])
        s = CoverageSeries.from_snapshots(name, times, counts, fks)
        if name == MERGED:
            merged_series, merged_end = s, final
            continue
        series.append(s)
        if overlap is not None:
            ke = (final[2] != UNKNOWN) & explorable
            overlap += ke & (overlap < 2)
        if end is None or s.final_count > end[1]:
            end = (name, s.final_count, *final)
    if not series and merged_series is not None:
        series = [merged_series]
    coverage_source = "none" if not series else ("merged" if series[0].name == MERGED else "robots")

    end_map: EndMap | None = None
    pick: tuple[str, GridSampler, npt.NDArray[np.int8], npt.NDArray[np.int8], str] | None = None
    if merged_end is not None:
        pick = (MERGED, *merged_end, "merged map")
    elif end is not None:
        pick = (end[0], end[2], end[3], end[4], "robot map with the highest coverage")
    if pick is not None:
        name, sampler, own, classes, choice = pick
        end_map = EndMap(
            name=name,
            classes=classes,
            outside_free=sampler.count_outside(own == FREE),
            outside_occupied=sampler.count_outside(own == OCCUPIED),
            choice=choice,
        )

    t0 = fleet_motion_start_s(trajectories)
    t0_source = "motion"
    if t0 is None:
        firsts = [float(tr.t_s[0]) for tr in trajectories.values() if len(tr)]
        if firsts:
            t0, t0_source = min(firsts), "first pose"
        else:
            t0 = start_time_s if start_time_s is not None else 0.0
            t0_source = "run start"
    if end_time_s is None:
        lasts = [float(tr.t_s[-1]) for tr in trajectories.values() if len(tr)]
        candidates = [*lasts, last_time] if last_time > -math.inf else lasts
        end_time_s = max(candidates) if candidates else t0
    return MetricInputs(
        truth=truth,
        explorable=explorable,
        free_region=free_region,
        area_basis=area_basis,
        resolution_m=truth_grid.resolution_m,
        series=tuple(series),
        coverage_source=coverage_source,
        end_map=end_map,
        robot_maps=len(robot_names),
        overlap_cells=None if overlap is None else int(np.count_nonzero(overlap >= 2)),
        trajectories=dict(trajectories),
        pose_sources=dict(pose_sources or {}),
        t0_s=float(t0),
        t0_source=t0_source,
        t_end_s=float(max(end_time_s, t0)),
        target_fraction=target_fraction,
        timeout_s=timeout_s,
        sampling_rate_hz=sampling_rate_hz,
        map_time_known=map_time_known,
        collisions=sum(1 for e in events if e.kind == "collision"),
        tolerance_cells=tolerance_cells,
    )
