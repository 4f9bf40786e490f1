"""From a results table to the per-sweep content of a report: the paper's figures 4–7 (plus
map completeness), the summary and significance tables.

Rows are the results table's rows (one per run × metric, see :mod:`mrscore.scoring.results`)
as dicts. Medians, confidence intervals and tests come from :mod:`mrscore.stats`; failed runs
stay in every sample at their censored value, as the statistics module defines.
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

from mrscore.report.figures import (
    FleetPoint,
    coverage_figure,
    distance_figure,
    distribution_figure,
    figure_to_svg,
    fleet_size_figure,
    svg_data_uri,
)
from mrscore.report.html import FigureView as FigureView  # still importable from here
from mrscore.stats import Summary, compare, summarize

Better = Literal["lower", "higher"]


@dataclass(frozen=True)
class MetricInfo:
    """How a metric is shown: label, which direction is better, the paper's figure number."""

    name: str
    label: str
    better: Better
    paper_figure: int | None


#: The metrics of the paper's figures 4–7 in order, then map completeness (which the paper
#: defines but did not plot).
FIGURE_METRICS: tuple[MetricInfo, ...] = (
    MetricInfo("exploration_time", "exploration time", "lower", 4),
    MetricInfo("exploration_cost", "exploration cost", "lower", 5),
    MetricInfo("exploration_efficiency", "exploration efficiency", "higher", 6),
    MetricInfo("map_quality", "map quality", "higher", 7),
    MetricInfo("map_completeness", "map completeness", "higher", None),
)

GroupKey = tuple[str, str, int, str]  # terrain, setup_id, fleet_size, algorithm


def _finite(v: object) -> float | None:
    if v is None:
        return None
    f = float(v)  # type: ignore[arg-type]
    return f if math.isfinite(f) else None


def group_runs(
    rows: Iterable[Mapping[str, Any]], metric: str
) -> dict[GroupKey, list[Mapping[str, Any]]]:
    """The rows of ``metric`` grouped by (terrain, setup id, fleet size, algorithm)."""
    out: dict[GroupKey, list[Mapping[str, Any]]] = defaultdict(list)
    for row in rows:
        if row["metric"] == metric:
            key = (str(row["terrain"]), str(row["setup_id"]), int(row["fleet_size"]),
                   str(row["algorithm"]))
            out[key].append(row)
    return dict(out)


def summarize_group(rows: Sequence[Mapping[str, Any]], confidence: float) -> Summary:
    """The statistics of one group's metric values (:func:`mrscore.stats.summarize`): null
    values are left out of the sample but counted; failed runs stay in at their censored
    value and are flagged."""
    return summarize(
        [_finite(r["value"]) for r in rows],
        [r["status"] == "success" for r in rows],
        confidence=confidence,
        censored=[bool(r["censored"]) for r in rows],
    )


def fleet_points(
    rows: Sequence[Mapping[str, Any]], metric: str, confidence: float
) -> list[FleetPoint]:
    """One :class:`FleetPoint` per (terrain, fleet size, algorithm) for ``metric``."""
    points: list[FleetPoint] = []
    for (terrain, _setup, fleet_size, algorithm), group in sorted(group_runs(rows, metric).items()):
        s = summarize_group(group, confidence)
        if s.median is None or s.ci_low is None or s.ci_high is None:
            continue
        points.append(FleetPoint(terrain, algorithm, fleet_size, s.median, s.ci_low, s.ci_high,
                                 s.runs, s.successes))
    return points


def distinct_series(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """``rows`` with algorithm names made unique per explorer and merger.

    Runs of one simulator can share a display name (``algorithm``) across explorers and
    mergers; a series must not mix them, so such names get ``(explorer+merger)`` appended.
    """
    pairs: dict[str, set[tuple[object, object]]] = defaultdict(set)
    for row in rows:
        pairs[str(row["algorithm"])].add((row.get("explorer"), row.get("merger")))
    ambiguous = {name for name, p in pairs.items() if len(p) > 1}
    out: list[dict[str, Any]] = []
    for row in rows:
        new = dict(row)
        if new["algorithm"] in ambiguous:
            pair = "+".join(str(v) for v in (new.get("explorer"), new.get("merger")) if v)
            new["algorithm"] = f"{new['algorithm']} ({pair})"
        out.append(new)
    return out


def unit_of(rows: Sequence[Mapping[str, Any]], metric: str) -> str:
    """The unit the table states for ``metric`` (empty if the metric is absent)."""
    for row in rows:
        if row["metric"] == metric:
            return str(row["unit"] or "")
    return ""


def algorithms_of(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Algorithm names in order of first appearance."""
    return list(dict.fromkeys(str(r["algorithm"]) for r in rows))


def fleet_figures(
    rows: Sequence[Mapping[str, Any]],
    confidence: float,
    *,
    algorithms: Sequence[str] | None = None,
    step: Callable[[str], None] | None = None,
) -> list[FigureView]:
    """The fleet-size figures (paper figures 4–7, then map completeness) of ``rows``.

    Metrics absent from the table are skipped. ``step`` is called once per figure (progress).
    """
    algos = list(algorithms) if algorithms is not None else algorithms_of(rows)
    out: list[FigureView] = []
    for info in FIGURE_METRICS:
        points = fleet_points(rows, info.name, confidence)
        if step is not None:
            step(info.label)
        if not points:
            continue
        unit = unit_of(rows, info.name)
        # Panels in the order the results list the terrains: a sweep's own axis order (the
        # paper's loop, cross, zigzag, maze), not the alphabet.
        present = {p.terrain for p in points}
        terrains = [t for t in dict.fromkeys(str(r["terrain"]) for r in rows) if t in present]
        fig = fleet_size_figure(points, metric_label=info.label, unit=unit,
                                confidence=confidence, algorithms=algos, terrains=terrains)
        paper = f" (the paper's figure {info.paper_figure})" if info.paper_figure else ""
        out.append(FigureView(
            key=f"fig-{info.name}",
            uri=svg_data_uri(figure_to_svg(fig)),
            alt=f"{info.label} against fleet size, one panel per terrain",
            caption=(
                f"{info.label.capitalize()}{paper} against fleet size for "
                f"{', '.join(terrains)}: median over the runs with its {confidence:g} "
                "distribution-free confidence interval; marker area grows with the number of "
                "successful runs; a hollow marker is a point whose runs all failed, drawn at "
                "its censored value; "
                f"{'lower' if info.better == 'lower' else 'higher'} is better."
            ),
        ))
    return out


def summary_rows(rows: Sequence[Mapping[str, Any]], confidence: float) -> list[dict[str, object]]:
    """One row per terrain × fleet size × algorithm × figure metric with the statistics."""
    out: list[dict[str, object]] = []
    for info in FIGURE_METRICS:
        unit = unit_of(rows, info.name)
        for (terrain, setup_id, fleet_size, algorithm), group in sorted(
            group_runs(rows, info.name).items()
        ):
            s = summarize_group(group, confidence)
            out.append({
                "terrain": terrain,
                "fleet_size": fleet_size,
                "algorithm": algorithm,
                "setup_id": setup_id,
                "metric": info.name,
                "unit": unit,
                "runs": s.runs,
                "successes": s.successes,
                "censored": s.censored,
                "median": s.median,
                "ci_low": s.ci_low,
                "ci_high": s.ci_high,
                "ci_level": s.ci_level,
                "median_censored": s.median_censored,
            })
    return out


def significance_rows(
    rows: Sequence[Mapping[str, Any]], alpha: float = 0.05
) -> list[dict[str, object]]:
    """Every pair of algorithms on every setup and figure metric, compared with the statistics
    module's test (Mann–Whitney U): medians, statistic, p-value and verdict."""
    out: list[dict[str, object]] = []
    for info in FIGURE_METRICS:
        by_setup: dict[tuple[str, str, int], dict[str, list[float]]] = defaultdict(dict)
        groups = group_runs(rows, info.name)
        for (terrain, setup_id, fleet_size, algorithm), group in groups.items():
            vals = [v for v in (_finite(r["value"]) for r in group) if v is not None]
            by_setup[(terrain, setup_id, fleet_size)][algorithm] = vals
        for (terrain, setup_id, fleet_size), per_algo in sorted(by_setup.items()):
            names = list(per_algo)
            for i in range(len(names)):
                for j in range(i + 1, len(names)):
                    a, b = per_algo[names[i]], per_algo[names[j]]
                    if not a or not b:
                        continue
                    c = compare(a, b, alpha=alpha)
                    out.append({
                        "terrain": terrain,
                        "fleet_size": fleet_size,
                        "setup_id": setup_id,
                        "metric": info.name,
                        "algorithm_a": names[i],
                        "algorithm_b": names[j],
                        "n_a": c.n_a,
                        "n_b": c.n_b,
                        "median_a": statistics.median(a),
                        "median_b": statistics.median(b),
                        "test": c.test,
                        "U": c.statistic,
                        "p_value": c.p_value,
                        "cliffs_delta": c.effect_size,
                        # The test, p and delta have their own columns: the verdict stays short.
                        "verdict": "significant" if c.significant else "not significant",
                    })
    return out


def coverage_figures(
    curves: Sequence[tuple[str, str, Sequence[tuple[float, float]]]],
    *,
    target_fraction: float | None,
    timeout_s: float | None,
    terrain_order: Sequence[str] = (),
) -> list[FigureView]:
    """One coverage figure per terrain, every run's c(t), coloured by series, with each
    series' median and quartile band over its runs (:func:`coverage_figure`).

    Args:
        curves: (terrain, series label, c(t) pairs) per run, each curve ending at its run's
            t_end (:func:`mrscore.report.figures.clip_curve`).
        target_fraction: the protocol's target, drawn as a line.
        timeout_s: the protocol's timeout, drawn as a line.
        terrain_order: terrains in the order to draw them (the sweep's); others follow
            alphabetically.
    """
    by_terrain: dict[str, dict[str, list[Sequence[tuple[float, float]]]]] = defaultdict(dict)
    for terrain, algorithm, curve in curves:
        by_terrain[terrain].setdefault(algorithm, []).append(curve)
    rank = {t: i for i, t in enumerate(terrain_order)}
    out: list[FigureView] = []
    for terrain, per_algo in sorted(
        by_terrain.items(), key=lambda item: (rank.get(item[0], len(rank)), item[0])
    ):
        fig = coverage_figure(per_algo, target_fraction=target_fraction, timeout_s=timeout_s,
                              title=terrain)
        n = sum(len(v) for v in per_algo.values())
        out.append(FigureView(
            key=f"fig-coverage-{len(out)}",
            uri=svg_data_uri(figure_to_svg(fig)),
            alt=f"coverage curves on {terrain}",
            caption=f"Coverage c(t) of {n} runs on {terrain}, one colour per series; each thin "
                    "line is one run and ends at the run's t_end; the thick line is the "
                    "median over the series' runs and the shaded band spans their quartiles "
                    "(an ended run counts at its final coverage); the dashed line is the "
                    "target explored fraction.",
        ))
    return out


def distribution_figures(
    rows: Sequence[Mapping[str, Any]],
    *,
    algorithms: Sequence[str] | None = None,
    step: Callable[[str], None] | None = None,
) -> list[FigureView]:
    """For the runs of one setup: each figure metric's distribution over the runs, one box
    per algorithm with every run as a dot (failed runs hollow, at their censored value).

    Metrics absent from the table are skipped. ``step`` is called once per figure (progress).
    """
    algos = list(algorithms) if algorithms is not None else algorithms_of(rows)
    out: list[FigureView] = []
    for info in FIGURE_METRICS:
        if step is not None:
            step(info.label)
        per_algo: dict[str, list[tuple[float, bool]]] = {a: [] for a in algos}
        for row in rows:
            value = _finite(row["value"]) if row["metric"] == info.name else None
            if value is not None and str(row["algorithm"]) in per_algo:
                per_algo[str(row["algorithm"])].append((value, row["status"] == "success"))
        if not any(per_algo.values()):
            continue
        fig = distribution_figure(per_algo, metric_label=info.label,
                                  unit=unit_of(rows, info.name), better=info.better)
        paper = f" (the paper's figure {info.paper_figure})" if info.paper_figure else ""
        counts = ", ".join(f"{a}: {len(v)}" for a, v in per_algo.items())
        out.append(FigureView(
            key=f"fig-{info.name}",
            uri=svg_data_uri(figure_to_svg(fig)),
            alt=f"{info.label} over the runs, one box per algorithm",
            caption=(
                f"{info.label.capitalize()}{paper} over the runs ({counts}): quartile box, "
                "median line, whiskers to 1.5 interquartile ranges, one dot per run (hollow: "
                f"failed, at its censored value); {info.better} is better."
            ),
        ))
    return out


def robot_distances_of(
    rows: Sequence[Mapping[str, Any]], algorithms: Sequence[str] | None = None
) -> dict[str, dict[str, list[float]]]:
    """Algorithm → robot → distance per run, from the ``robot_distance/<robot>`` rows."""
    algos = list(algorithms) if algorithms is not None else algorithms_of(rows)
    out: dict[str, dict[str, list[float]]] = {a: {} for a in algos}
    for row in rows:
        base, _, robot = str(row["metric"]).partition("/")
        value = _finite(row["value"])
        if base == "robot_distance" and robot and value is not None:
            out.setdefault(str(row["algorithm"]), {}).setdefault(robot, []).append(value)
    return {a: d for a, d in out.items() if d}


def distance_figure_view(
    rows: Sequence[Mapping[str, Any]], *, algorithms: Sequence[str] | None = None
) -> FigureView | None:
    """The per-robot distance bars of one setup's runs, or ``None`` without distances."""
    distances = robot_distances_of(rows, algorithms)
    if not distances:
        return None
    unit = next((str(r["unit"]) for r in rows
                 if str(r["metric"]).startswith("robot_distance/") and r["unit"]), "m")
    fig = distance_figure(distances, unit=unit)
    return FigureView(
        key="fig-robot-distance",
        uri=svg_data_uri(figure_to_svg(fig)),
        alt="distance travelled per robot, one bar per algorithm",
        caption=(
            "Distance travelled by each robot up to t_end (robot_distance): one bar per "
            "algorithm at the median over its runs, the error bar spanning the runs' least "
            "and greatest distance."
        ),
    )
