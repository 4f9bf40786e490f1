"""Statistics over repeated runs of one setup (docs/metrics.md): counts, the median with a
distribution-free confidence interval, mean and spread.

The interval is the order-statistic interval of the median: with the sample sorted,
[x_(l), x_(n−l+1)] covers the population median with probability 1 − 2·F(l−1), F the
Binomial(n, ½) CDF; l is the largest rank whose coverage reaches the requested level. Small
samples cannot reach every level — with 5 runs the widest interval, [min, max], covers with
probability 1 − 2/32 = 0.9375 < 0.95 — so the level actually achieved is always reported
(``ci_level``) beside the one requested (``confidence``).

Failed runs stay in the sample at their censored value (the timeout, for the exploration
time) and are counted; a median or bound that falls on a censored value is flagged.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pyarrow as pa

from mrscore import _arrow
from mrscore.stats._binomial_table import COVERAGE, MAX_N


@dataclass(frozen=True)
class MedianInterval:
    """Ranks (1-based) of the order statistics bounding the median and their coverage."""

    lower_rank: int
    upper_rank: int
    level: float


def median_interval_ranks(n: int, confidence: float = 0.95) -> MedianInterval:
    """The distribution-free interval for the median of ``n`` values.

    Returns ranks (l, n − l + 1) with the largest l whose coverage 1 − 2·F(l−1) is at least
    ``confidence``; when no rank reaches it, l = 1 ([min, max]) with its smaller coverage.

    Raises:
        ValueError: ``n`` < 1 or ``confidence`` outside (0, 1).
    """
    if n < 1:
        msg = f"n = {n}: the median interval needs at least one value"
        raise ValueError(msg)
    if not 0 < confidence < 1:
        msg = f"confidence = {confidence} must lie in (0, 1)"
        raise ValueError(msg)
    best = 1
    for rank in range(1, (n + 1) // 2 + 1):
        if _coverage(n, rank) >= confidence:
            best = rank
        else:
            break
    return MedianInterval(best, n - best + 1, _coverage(n, best))


def _coverage(n: int, rank: int) -> float:
    if n <= MAX_N and 1 <= rank <= (n + 1) // 2:
        return COVERAGE[n][rank - 1]
    from scipy import stats as sps

    return float(max(0.0, 1.0 - 2.0 * sps.binom.cdf(rank - 1, n, 0.5)))


@dataclass(frozen=True)
class Summary:
    """Statistics of one metric over the runs of one setup and algorithm.

    Attributes:
        runs: runs in the group (values given, null or not).
        count: runs with a value (the sample).
        successes, failures: runs that reached / did not reach the target.
        missing: runs whose value is null (undefined for that run; not in the sample).
        censored: sample values censored at the timeout (failed runs, kept in the sample).
        median, ci_low, ci_high: the median and its distribution-free interval.
        ci_level: the interval's achieved coverage; confidence: the level requested.
        ci_lower_rank, ci_upper_rank: the interval's order-statistic ranks (1-based).
        mean, std (n − 1 denominator), q1, q3, iqr, min, max: of the sample.
        median_censored, ci_high_censored: the median / upper bound is a censored value, so
            the true one is at least that.
    """

    runs: int
    count: int
    successes: int
    failures: int
    missing: int
    censored: int
    confidence: float
    median: float | None = None
    ci_low: float | None = None
    ci_high: float | None = None
    ci_level: float | None = None
    ci_lower_rank: int | None = None
    ci_upper_rank: int | None = None
    mean: float | None = None
    std: float | None = None
    q1: float | None = None
    q3: float | None = None
    iqr: float | None = None
    min: float | None = None
    max: float | None = None
    median_censored: bool = False
    ci_high_censored: bool = False

    def as_dict(self) -> dict[str, Any]:
        """The fields as a plain dict."""
        return dict(self.__dict__)


def summarize(
    values: Sequence[float | None],
    successes: Sequence[bool],
    confidence: float = 0.95,
    *,
    censored: Sequence[bool] | None = None,
) -> Summary:
    """Summarise one metric over repeated runs.

    Args:
        values: one value per run; None (or NaN) where the metric is undefined for the run.
        successes: per run, True when it reached the target (same length as ``values``).
        confidence: the requested level of the median's interval.
        censored: per run, True when its value is censored at the timeout.

    Raises:
        ValueError: lengths differ, or ``confidence`` is outside (0, 1).
    """
    n_runs = len(values)
    if len(successes) != n_runs or (censored is not None and len(censored) != n_runs):
        msg = f"{n_runs} values but {len(successes)} success flags" + (
            f" and {len(censored)} censoring flags" if censored is not None else ""
        )
        raise ValueError(msg)
    if not 0 < confidence < 1:
        msg = f"confidence = {confidence} must lie in (0, 1)"
        raise ValueError(msg)
    flags = list(censored) if censored is not None else [False] * n_runs
    sample: list[float] = []
    sample_censored: list[bool] = []
    for v, c in zip(values, flags, strict=True):
        if v is None or not math.isfinite(float(v)):
            continue
        sample.append(float(v))
        sample_censored.append(bool(c))
    n_success = sum(1 for s in successes if s)
    empty = Summary(
        runs=n_runs,
        count=len(sample),
        successes=n_success,
        failures=n_runs - n_success,
        missing=n_runs - len(sample),
        censored=sum(sample_censored),
        confidence=confidence,
    )
    if not sample:
        return empty
    x = np.asarray(sample, dtype=np.float64)
    order = np.argsort(x, kind="stable")
    xs = x[order]
    cs = np.asarray(sample_censored, dtype=bool)[order]
    n = xs.size
    ci = median_interval_ranks(n, confidence)
    median = float(np.median(xs))
    # Censored values sit at the timeout; anything at or above the smallest of them may be
    # an underestimate.
    floor = float(xs[cs].min()) if cs.any() else math.inf
    q1, q3 = (float(q) for q in np.percentile(xs, [25.0, 75.0]))
    return replace(
        empty,
        median=median,
        ci_low=float(xs[ci.lower_rank - 1]),
        ci_high=float(xs[ci.upper_rank - 1]),
        ci_level=ci.level,
        ci_lower_rank=ci.lower_rank,
        ci_upper_rank=ci.upper_rank,
        mean=float(xs.mean()),
        std=float(xs.std(ddof=1)) if n > 1 else None,
        q1=q1,
        q3=q3,
        iqr=q3 - q1,
        min=float(xs[0]),
        max=float(xs[-1]),
        median_censored=median >= floor,
        ci_high_censored=float(xs[ci.upper_rank - 1]) >= floor,
    )


#: Columns that identify a group of the results table, then those carried along.
GROUP_KEYS = ("setup_id", "setup_hash", "algorithm", "metric", "metric_version")
CARRIED = ("sweep_id", "terrain", "fleet_size", "explorer", "merger", "unit")

SUMMARY_SCHEMA = pa.schema(
    [
        ("setup_id", pa.string()),
        ("setup_hash", pa.string()),
        ("sweep_id", pa.string()),
        ("terrain", pa.string()),
        ("fleet_size", pa.int64()),
        ("explorer", pa.string()),
        ("merger", pa.string()),
        ("algorithm", pa.string()),
        ("metric", pa.string()),
        ("metric_version", pa.int64()),
        ("unit", pa.string()),
        ("runs", pa.int64()),
        ("count", pa.int64()),
        ("successes", pa.int64()),
        ("failures", pa.int64()),
        ("missing", pa.int64()),
        ("censored", pa.int64()),
        ("confidence", pa.float64()),
        ("median", pa.float64()),
        ("ci_low", pa.float64()),
        ("ci_high", pa.float64()),
        ("ci_level", pa.float64()),
        ("ci_lower_rank", pa.int64()),
        ("ci_upper_rank", pa.int64()),
        ("mean", pa.float64()),
        ("std", pa.float64()),
        ("q1", pa.float64()),
        ("q3", pa.float64()),
        ("iqr", pa.float64()),
        ("min", pa.float64()),
        ("max", pa.float64()),
        ("median_censored", pa.bool_()),
        ("ci_high_censored", pa.bool_()),
    ]
)


def summarize_table(results: pa.Table, confidence: float = 0.95) -> pa.Table:
    """Summaries of a results table (results v1) grouped by setup × algorithm × metric.

    One row per (setup_id, setup_hash, algorithm, metric, metric_version), in order of first
    appearance; the columns of :data:`SUMMARY_SCHEMA`.

    Raises:
        ValueError: ``confidence`` is outside (0, 1).
    """
    rows = results.select([*GROUP_KEYS, *CARRIED, "status", "value", "censored"]).to_pylist()
    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in GROUP_KEYS), []).append(row)
    out: dict[str, list[Any]] = {name: [] for name in SUMMARY_SCHEMA.names}
    for key, group in groups.items():
        s = summarize(
            [r["value"] for r in group],
            [r["status"] == "success" for r in group],
            confidence,
            censored=[bool(r["censored"]) for r in group],
        )
        record = {**dict(zip(GROUP_KEYS, key, strict=True))}
        record.update({c: group[0][c] for c in CARRIED})
        record.update(s.as_dict())
        for name in SUMMARY_SCHEMA.names:
            out[name].append(record[name])
    return _arrow.table(out, SUMMARY_SCHEMA)
