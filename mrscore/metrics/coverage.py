"""Explored area and coverage over time (``docs/metrics.md``): M(t) = |K(t) ∩ E|·a,
c(t) = M(t)/P.

A map's history is a :class:`CoverageSeries`: for each of its snapshots the count |K ∩ E| and,
when the snapshot carries first-known times, the sorted first-known times of those cells. The
count at any instant follows one rule: between two snapshots, the later one decides when it
carries first-known times (it describes every earlier instant exactly), otherwise the earlier
one holds (a map keeps what it knows until the next snapshot).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mrscore.maps.grid import UNKNOWN


def known_mask(classes: npt.NDArray[np.int8]) -> npt.NDArray[np.bool_]:
    """K: cells a map marks FREE or OCCUPIED (classes as from ``OccupancyGrid.trinary``)."""
    out: npt.NDArray[np.bool_] = classes != UNKNOWN
    return out


def explored_area_m2(
    classes: npt.NDArray[np.int8], explorable: npt.NDArray[np.bool_], cell_area_m2: float
) -> float:
    """M = |K ∩ E|·a in m², for classes and E on the same grid (both shape (rows, cols))."""
    return int(np.count_nonzero(known_mask(classes) & explorable)) * cell_area_m2


def coverage(classes: npt.NDArray[np.int8], explorable: npt.NDArray[np.bool_]) -> float:
    """c = |K ∩ E| / |E| (a fraction in [0, 1]); 0 when E is empty."""
    n = int(np.count_nonzero(explorable))
    if n == 0:
        return 0.0
    return int(np.count_nonzero(known_mask(classes) & explorable)) / n


def exact_time(t: np.float32 | float) -> float:
    """A first-known time (stored as float32) as the clock value it stands for: the shortest
    decimal that float32 rounds to the same number, so 242.7 s stays 242.7 and does not come
    back as 242.6999969482422. Clocks of up to seven significant digits (0.1 s steps up to
    about 10^5 s) are recovered exactly."""
    return float(np.format_float_positional(np.float32(t), unique=True, trim="-"))


def clock_s(t: float) -> float:
    """A time or duration in seconds rounded to the nanosecond, the finest clock a log has (ROS
    stamps): differences of clock values such as 242.7 − 0.2 are stored as 242.5, not
    242.50000000000003."""
    return round(float(t), 9)


def cells_needed(target_fraction: float, explorable_cells: int) -> int:
    """The smallest count n with n / |E| >= target (the comparison is made on whole cells so
    that a target of 0.99 is not missed by floating-point rounding)."""
    return max(1, math.ceil(target_fraction * explorable_cells - 1e-9))


@dataclass(frozen=True, eq=False)
class CoverageSeries:
    """|K(t) ∩ E| of one map (a robot's or the merged one) over time.

    Attributes:
        name: the robot name, or ``merged``.
        times_s: float64 (n,), snapshot times in seconds, increasing.
        counts: int64 (n,), |K ∩ E| of each snapshot.
        first_known: per snapshot, the sorted float32 first-known times (s) of its K ∩ E
            cells (float32 like the rasters they come from), or None for a snapshot without
            first-known times.
    """

    name: str
    times_s: npt.NDArray[np.float64]
    counts: npt.NDArray[np.int64]
    first_known: tuple[npt.NDArray[np.float32] | None, ...]

    def __post_init__(self) -> None:
        n = self.times_s.shape[0]
        if self.counts.shape != (n,) or len(self.first_known) != n:
            msg = "coverage series arrays disagree in length"
            raise ValueError(msg)

    @classmethod
    def from_snapshots(
        cls,
        name: str,
        times_s: Sequence[float],
        counts: Sequence[int],
        first_known: Sequence[npt.ArrayLike | None],
    ) -> CoverageSeries:
        """Build a series from per-snapshot values in time order (first-known arrays are
        sorted here). Of several snapshots at the same instant the last one is kept: it is
        the map's latest state at that instant.

        Raises:
            ValueError: the times are not in order or the lengths differ.
        """
        t = np.asarray(times_s, dtype=np.float64)
        if len(counts) != t.size or len(first_known) != t.size:
            msg = "coverage series arrays disagree in length"
            raise ValueError(msg)
        if t.size > 1 and (np.diff(t) < 0).any():
            msg = f"snapshot times of {name!r} must be in time order"
            raise ValueError(msg)
        keep = np.ones(t.size, dtype=bool)
        keep[:-1] = t[1:] != t[:-1]
        idx = np.flatnonzero(keep)
        fk = tuple(
            None if first_known[i] is None else np.sort(np.asarray(first_known[i], np.float32))
            for i in idx.tolist()
        )
        return cls(
            name=name,
            times_s=t[idx],
            counts=np.asarray(counts, dtype=np.int64)[idx],
            first_known=fk,
        )

    @property
    def final_count(self) -> int:
        """|K ∩ E| of the last snapshot (0 for an empty series)."""
        return int(self.counts[-1]) if self.counts.size else 0

    def count_at(self, t_s: npt.ArrayLike) -> npt.NDArray[np.int64]:
        """|K(t) ∩ E| at each instant of ``t_s`` (any shape); 0 before anything is known."""
        t = np.asarray(t_s, dtype=np.float64)
        out = np.zeros(t.shape, dtype=np.int64)
        if self.times_s.size == 0:
            return out
        later = np.searchsorted(self.times_s, t, side="left")  # first snapshot at or after t
        held = np.searchsorted(self.times_s, t, side="right") - 1  # last snapshot at or before t
        decided = np.zeros(t.shape, dtype=bool)
        for k, fk in enumerate(self.first_known):
            if fk is None:
                continue
            sel = later == k
            if sel.any():
                # Compare in float32, the raster's precision (and no float64 copy of fk).
                out[sel] = np.searchsorted(fk, t[sel].astype(np.float32), side="right")
                decided |= sel
        rest = ~decided & (held >= 0)
        out[rest] = self.counts[held[rest]]
        return out

    def first_reaching(self, n_cells: int) -> float | None:
        """The first instant (s) at which |K(t) ∩ E| >= ``n_cells``; None if never."""
        prev = -math.inf
        for k in range(self.times_s.shape[0]):
            t_k = float(self.times_s[k])
            if self.counts[k] >= n_cells:
                fk = self.first_known[k]
                if fk is None:
                    return t_k
                # Exact: the n-th cell became known at fk[n-1]; instants up to the previous
                # snapshot are that snapshot's to decide, and it had not reached n.
                return max(exact_time(fk[n_cells - 1]), prev)
            prev = t_k
        return None


def coverage_curve(
    series: Sequence[CoverageSeries],
    explorable_cells: int,
    t_grid_s: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """c(t) = max over the given maps of |K(t) ∩ E| / |E|, at every instant of ``t_grid_s``."""
    if explorable_cells == 0 or not series:
        return np.zeros(t_grid_s.shape, dtype=np.float64)
    best = np.zeros(t_grid_s.shape, dtype=np.int64)
    for s in series:
        np.maximum(best, s.count_at(t_grid_s), out=best)
    return best / float(explorable_cells)


def time_grid(
    series: Sequence[CoverageSeries], t0_s: float, t_end_s: float, sampling_rate_hz: float
) -> npt.NDArray[np.float64]:
    """The instants c(t) is evaluated at: t0, every 1/rate after it, every snapshot time, and
    t_end — all within [t0, t_end], sorted and unique."""
    if t_end_s < t0_s:
        t_end_s = t0_s
    step = 1.0 / sampling_rate_hz
    n = math.floor((t_end_s - t0_s) / step + 1e-9)
    parts = [t0_s + step * np.arange(n + 1, dtype=np.float64), np.array([t0_s, t_end_s])]
    parts += [s.times_s for s in series]
    t = np.unique(np.concatenate(parts))
    return t[(t >= t0_s) & (t <= t_end_s)]


def normalised_area(t_s: npt.NDArray[np.float64], c: npt.NDArray[np.float64]) -> float | None:
    """∫ c(t) dt over [t[0], t[-1]] divided by (t[-1] − t[0]) (Couceiro et al.), with c held
    constant from each instant to the next; None for a zero-length interval."""
    if t_s.size < 2 or t_s[-1] <= t_s[0]:
        return None
    return float(np.sum(c[:-1] * np.diff(t_s)) / (t_s[-1] - t_s[0]))


def thin_curve(
    t_s: npt.NDArray[np.float64], c: npt.NDArray[np.float64], max_points: int = 1000
) -> tuple[tuple[float, float], ...]:
    """A plotting copy of a curve: points where the value changes (plus both ends), then at
    most ``max_points`` of those, evenly spread. Metrics never use the thinned curve."""
    if t_s.size == 0:
        return ()
    keep = np.ones(t_s.shape, dtype=bool)
    keep[1:-1] = (c[1:-1] != c[:-2]) | (c[1:-1] != c[2:])
    idx = np.flatnonzero(keep)
    if idx.size > max_points:
        pick = np.unique(np.linspace(0, idx.size - 1, max_points).round().astype(np.int64))
        idx = idx[pick]
    return tuple((float(t_s[i]), float(c[i])) for i in idx)
