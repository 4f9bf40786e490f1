"""What the metrics of one run are computed from, prepared once: the ground truth G and its
explorable region E, the coverage history of every map, t0, the end of the run t_end, the maps
at t_end on G and the trajectories. Everything here is arrays and numbers; files and setups
stay outside.

Every metric of a run is evaluated at one instant, t_end (metric definition v2,
``docs/metrics.md``): the instant the target was reached within the timeout, else t0 + timeout,
or the log's last instant if that is earlier. What a log holds after t_end is ignored and
counted (:class:`AfterEnd`).

One module over 500 lines on purpose: one value (:class:`MetricInputs`) and the one function
that prepares it (:func:`prepare_inputs`); every helper here serves that preparation and the
one rule of t_end.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from mrscore.maps.resample import MapResampler, map_classes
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
        t_s: the time of the snapshot it comes from (later than t_end when the cells known
            after t_end were removed from it by their first-known times).
    """

    name: str
    classes: npt.NDArray[np.int8]
    outside_free: int
    outside_occupied: int
    choice: str
    t_s: float = math.nan

    @property
    def outside_cells(self) -> int:
        """Known cells beyond G's extent (each an error)."""
        return self.outside_free + self.outside_occupied


#: Two instants closer than this are the same instant of a log's clock (nanoseconds, the
#: finest clock; a simulator that sums 0.1 s steps reaches 242.70000000000002 for 242.7).
CLOCK_TOL_S = 1e-9


@dataclass(frozen=True)
class AfterEnd:
    """What a log holds after t_end, ignored by every metric.

    Attributes:
        seconds: log's last instant minus t_end (0 when the log ends at t_end).
        snapshots: map snapshots after t_end (all maps).
        poses: poses after t_end (all robots).
    """

    seconds: float = 0.0
    snapshots: int = 0
    poses: int = 0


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
        end_map: the explored map at t_end, or None when the run has no map then.
        robot_maps: how many robots have maps.
        shared_cells: cells of E known in the maps of two or more robots at t_end.
        trajectories: one trajectory per robot (ground truth preferred).
        pose_sources: the source used per robot.
        t0_s: the instant the first robot starts moving (or the fallback named by t0_source).
        t0_source: ``motion``, ``first pose`` (nobody moved) or ``run start``.
        t_end_s: the end of the run, the one instant every metric is evaluated at.
        end_rule: why t_end is where it is: ``target reached``, ``timeout`` or ``log end``.
        log_end_s: the log's last instant (its ``end_time_s``, else its last pose or snapshot).
        after_end: what the log holds after t_end (ignored).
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
    shared_cells: int | None
    trajectories: Mapping[str, Trajectory]
    pose_sources: Mapping[str, str]
    t0_s: float
    t0_source: str
    t_end_s: float
    end_rule: str
    log_end_s: float
    after_end: AfterEnd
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
        """(first instant in s with c(t) >= fraction, the map that got there first), or None;
        only instants up to t_end count (what the log holds later is ignored).

        c(t) is the maximum over :attr:`series`, so it reaches a level as soon as one map does.
        """
        hit = _first_reaching(self.series, self.explorable_cells, fraction)
        if hit is None or hit[0] > self.t_end_s:
            return None
        return hit

    @cached_property
    def reached(self) -> tuple[float, str] | None:
        """Where the target was reached, within the timeout: (instant s, map name) or None."""
        return _reached_within(self.reaching(self.target_fraction), self.t0_s, self.timeout_s)

    @cached_property
    def distances_m(self) -> dict[str, float]:
        """Planar path length (m) of every robot between t0 and t_end, by robot name (sorted);
        computed once, as the cost, the efficiency and the per-robot distances all read it."""
        return {
            r: path_length_m(tr, self.t0_s, self.t_end_s)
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


def _first_reaching(
    series: Iterable[CoverageSeries], explorable_cells: int, fraction: float
) -> tuple[float, str] | None:
    """(first instant with max-over-maps coverage >= fraction, the map that got there)."""
    if explorable_cells == 0:
        return None
    n = cells_needed(fraction, explorable_cells)
    best: tuple[float, str] | None = None
    for s in series:
        t = s.first_reaching(n)
        if t is not None and (best is None or t < best[0]):
            best = (t, s.name)
    return best


def _reached_within(
    hit: tuple[float, str] | None, t0_s: float, timeout_s: float
) -> tuple[float, str] | None:
    if hit is None or max(hit[0], t0_s) - t0_s > timeout_s:
        return None
    return hit


def _on_grid(
    resampler: MapResampler,
    own: npt.NDArray[np.int8],
    explorable: npt.NDArray[np.bool_],
    first_known_s: npt.NDArray[np.float32] | None,
    t_snap: float,
) -> tuple[npt.NDArray[np.int8], int, npt.NDArray[np.float32] | None]:
    """(classes on G, |K ∩ E|, first-known times of the K ∩ E cells or None)."""
    classes = resampler.classes(own).astype(np.int8, copy=False)
    ke = (classes != UNKNOWN) & explorable
    count = int(np.count_nonzero(ke))
    times: npt.NDArray[np.float32] | None = None
    if first_known_s is not None:
        fk = resampler.first_known(first_known_s.astype(np.float32, copy=False), own, classes)
        # float32 like the raster: sorting 16 M float32 values is six times faster.
        times = fk[ke]  # a copy even when the resampler returned the raster itself
        # A known cell without a first-known time became known at the latest at the snapshot;
        # none can have become known after it.
        t32 = np.float32(t_snap)
        times[np.isnan(times)] = t32
        np.minimum(times, t32, out=times)
    return classes, count, times


@dataclass
class _MapAtEnd:
    """One map (robot or merged) at t_end, on G."""

    name: str
    t_s: float
    resampler: MapResampler
    own: npt.NDArray[np.int8]  # the map's classes in its own lattice, as known at t_end
    classes: npt.NDArray[np.int8]  # on G
    count: int  # |K(t_end) ∩ E|


def _known_by(
    snap: MapSnapshot, own: npt.NDArray[np.int8], t_end_s: float
) -> npt.NDArray[np.int8]:
    """``own`` (the snapshot's classes) with the cells not yet known at ``t_end_s`` (by the
    snapshot's first-known times) made UNKNOWN; cells without a time count as known only from
    the snapshot's own instant."""
    assert snap.first_known_s is not None
    fk = snap.first_known_s.astype(np.float32, copy=False)
    t32 = np.float32(t_end_s)
    known_then = (fk <= t32) | (np.isnan(fk) & (np.float32(snap.t_s) <= t32))
    out = own.copy()
    out[~known_then] = UNKNOWN
    return out


def _map_at(
    maps: MapSource,
    name: str,
    times: list[float],
    has_fk: list[bool],
    t_end_s: float,
    truth_grid: OccupancyGrid,
    explorable: npt.NDArray[np.bool_],
    last: _MapAtEnd | None,
) -> _MapAtEnd | None:
    """The map ``name`` at t_end: the first snapshot at or after t_end when it carries
    first-known times (its cells known by t_end), else the last snapshot at or before t_end;
    None when the map knows nothing yet. ``last`` (the final snapshot, already on G) is
    reused when it is the one."""
    t = np.asarray(times, dtype=np.float64)
    later = int(np.searchsorted(t, t_end_s - CLOCK_TOL_S, side="left"))
    held = int(np.searchsorted(t, t_end_s + CLOCK_TOL_S, side="right")) - 1
    final = len(times) - 1
    if later <= final and has_fk[later]:
        k, masked = later, times[later] > t_end_s + CLOCK_TOL_S
    elif held >= 0:
        k, masked = held, False
    else:
        return None
    if k == final and not masked and last is not None:
        return last
    snap = maps.snapshot(name, k)
    resampler = MapResampler(snap.grid, truth_grid)
    own = map_classes(snap.grid)
    if masked:
        own = _known_by(snap, own, t_end_s)
        if not (own != UNKNOWN).any():
            return None  # the map knew nothing yet at t_end
    classes, count, _ = _on_grid(resampler, own, explorable, None, snap.t_s)
    return _MapAtEnd(name, float(snap.t_s), resampler, own, classes, count)


def _after_end(
    t_end_s: float,
    log_end_s: float,
    snapshot_times: Iterable[list[float]],
    trajectories: Mapping[str, Trajectory],
) -> AfterEnd:
    after = t_end_s + CLOCK_TOL_S  # a clock value a rounding step past t_end is at t_end
    snaps = sum(int(np.count_nonzero(np.asarray(ts) > after)) for ts in snapshot_times)
    poses = sum(int(np.count_nonzero(tr.t_s > after)) for tr in trajectories.values())
    return AfterEnd(seconds=max(0.0, log_end_s - t_end_s), snapshots=snaps, poses=poses)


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
    end_at_s: float | None = None,
) -> MetricInputs:
    """Resample every map snapshot onto G once, find t0 and t_end, and collect what the
    metrics need at t_end.

    Args:
        truth_grid: G at the scoring resolution (values 0 / 100, -1 where G has no class).
        explorable: bool mask of E on G, shape (rows, cols).
        maps: the run's map snapshots (per robot and/or :data:`MERGED`); may hold none.
        trajectories: one trajectory per robot (choose the source before calling).
        target_fraction, timeout_s, sampling_rate_hz: from the protocol.
        free_region: E under the free-only basis, for the extras that use it.
        start_time_s, end_time_s: the run's start and end when known (s); the end defaults to
            the last snapshot or pose.
        map_time_known: False for a single final map without a time: its one snapshot is the
            map at t_end whatever its time stamp.
        end_at_s: evaluate at this t_end instead of finding it (the same run's end, for the
            same map scored at another resolution).

    Raises:
        ValueError: when ``explorable`` does not have G's shape (a bug in the caller).
    """
    truth = map_classes(truth_grid)
    if explorable.shape != truth.shape:
        msg = f"explorable mask {explorable.shape} does not match G {truth.shape}"
        raise ValueError(msg)
    names = list(maps.robots())
    robot_names = [n for n in names if n != MERGED]
    all_series: dict[str, CoverageSeries] = {}
    last_maps: dict[str, _MapAtEnd] = {}
    times_of: dict[str, list[float]] = {}
    has_fk: dict[str, list[bool]] = {}
    last_time = -math.inf
    for name in names:
        times = [float(t) for t in maps.times(name)]
        counts: list[int] = []
        fks: list[npt.NDArray[np.float32] | None] = []
        flags: list[bool] = []
        for k in range(len(times)):
            snap = maps.snapshot(name, k)
            resampler = MapResampler(snap.grid, truth_grid)
            own = map_classes(snap.grid)
            classes, count, fk = _on_grid(resampler, own, explorable, snap.first_known_s, snap.t_s)
            counts.append(count)
            fks.append(fk)
            flags.append(snap.first_known_s is not None)
            if k == len(times) - 1:
                last_maps[name] = _MapAtEnd(name, float(snap.t_s), resampler, own, classes, count)
        if not times:
            continue
        last_time = max(last_time, times[-1])
        all_series[name] = CoverageSeries.from_snapshots(name, times, counts, fks)
        times_of[name], has_fk[name] = times, flags
    robot_series = [all_series[n] for n in robot_names if n in all_series]
    series = robot_series or ([all_series[MERGED]] if MERGED in all_series else [])
    coverage_source = "none" if not series else ("merged" if series[0].name == MERGED else "robots")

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
    log_end = float(max(end_time_s, t0))

    # t_end: the reach instant within the timeout, else the timeout, else the log's end.
    n_cells = int(np.count_nonzero(explorable))
    hit = _reached_within(_first_reaching(series, n_cells, target_fraction), t0, timeout_s)
    if end_at_s is not None:
        t_end, end_rule = float(end_at_s), "given"
    elif map_time_known and hit is not None:
        t_end, end_rule = max(hit[0], t0), "target reached"
    elif t0 + timeout_s < log_end:
        t_end, end_rule = t0 + timeout_s, "timeout"
    else:
        t_end, end_rule = log_end, "log end"

    at_end: dict[str, _MapAtEnd] = {}
    for name in all_series:
        if not map_time_known:
            at_end[name] = last_maps[name]
            continue
        m = _map_at(
            maps, name, times_of[name], has_fk[name], t_end, truth_grid, explorable,
            last_maps.get(name),
        )
        if m is not None:
            at_end[name] = m

    pick: _MapAtEnd | None = None
    choice = ""
    if MERGED in at_end:
        pick, choice = at_end[MERGED], "merged map"
    else:
        for name in robot_names:
            m = at_end.get(name)
            if m is not None and (pick is None or m.count > pick.count):
                pick, choice = m, "robot map with the highest coverage"
    end_map: EndMap | None = None
    if pick is not None:
        outside_free, outside_occupied = pick.resampler.count_outside(pick.own)
        end_map = EndMap(
            name=pick.name,
            classes=pick.classes,
            outside_free=outside_free,
            outside_occupied=outside_occupied,
            choice=choice,
            t_s=pick.t_s,
        )
    shared: int | None = None
    if robot_names:
        several = np.zeros(truth.shape, dtype=np.uint8)
        for name in robot_names:
            m = at_end.get(name)
            if m is not None:
                several += ((m.classes != UNKNOWN) & explorable) & (several < 2)
        shared = int(np.count_nonzero(several >= 2))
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
        shared_cells=shared,
        trajectories=dict(trajectories),
        pose_sources=dict(pose_sources or {}),
        t0_s=float(t0),
        t0_source=t0_source,
        t_end_s=float(t_end),
        end_rule=end_rule,
        log_end_s=log_end,
        after_end=_after_end(t_end, log_end, times_of.values(), trajectories),
        target_fraction=target_fraction,
        timeout_s=timeout_s,
        sampling_rate_hz=sampling_rate_hz,
        map_time_known=map_time_known,
        collisions=sum(1 for e in events if e.kind == "collision" and e.t_s <= t_end),
        tolerance_cells=tolerance_cells,
    )
