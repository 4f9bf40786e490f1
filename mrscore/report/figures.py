"""The report's figures, drawn with matplotlib and embedded in pages as SVG.

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot (no global
state, safe in worker threads); :func:`figure_to_svg` turns it into deterministic SVG text and
:func:`svg_data_uri` into the ``data:`` URI the pages use. Figures are shown through ``<img>``
so that text inside a figure (for example a submitted algorithm name in a legend) can never
run as script in the page.
"""

from __future__ import annotations

import base64
import io
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from mrscore.maps.grid import FREE, OCCUPIED, OccupancyGrid
from mrscore.trajectories.trajectory import Trajectory

if TYPE_CHECKING:
    # matplotlib is imported by the functions that draw (it takes longer to import than a
    # short run takes to score): pages without figures never load it.
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

#: Series styles in the paper's spirit: the first algorithm red squares, the second blue
#: circles, then further distinct colour/marker pairs.
SERIES_STYLES: tuple[tuple[str, str], ...] = (
    ("#d62728", "s"),
    ("#1f77b4", "o"),
    ("#2ca02c", "^"),
    ("#9467bd", "D"),
    ("#ff7f0e", "v"),
    ("#8c564b", "P"),
    ("#e377c2", "X"),
    ("#17becf", "<"),
    ("#7f7f7f", ">"),
    ("#bcbd22", "h"),
)

#: Map layer colours (RGB, 0..1).
_GT_FREE = (0.94, 0.94, 0.94)
_GT_OCCUPIED = (0.62, 0.62, 0.62)
_EXPLORED_FREE = (0.78, 0.88, 0.98)
_EXPLORED_OCCUPIED = (0.10, 0.16, 0.36)
_ERROR = (0.84, 0.15, 0.16)


@dataclass(frozen=True)
class FleetPoint:
    """One plotted point of a fleet-size figure: a metric's median over the runs of one
    setup (terrain × fleet size) and algorithm.

    Attributes:
        terrain: panel the point belongs to.
        algorithm: series the point belongs to.
        fleet_size: robots in the fleet (the abscissa).
        median: median of the metric over the runs, failures included at their censored value.
        ci_low, ci_high: bounds of the distribution-free confidence interval of the median.
        runs: number of runs.
        successes: number of successful runs (sets the marker size).
    """

    terrain: str
    algorithm: str
    fleet_size: int
    median: float
    ci_low: float
    ci_high: float
    runs: int
    successes: int


def figure_to_svg(fig: Figure) -> str:
    """Deterministic SVG text of ``fig`` (no date stamp, fixed element ids)."""
    import matplotlib

    buf = io.StringIO()
    with matplotlib.rc_context({"svg.hashsalt": "mrscore", "svg.fonttype": "path"}):
        fig.savefig(buf, format="svg", metadata={"Date": None}, bbox_inches="tight")
    return buf.getvalue()


def svg_data_uri(svg: str) -> str:
    """``svg`` as a base64 ``data:image/svg+xml`` URI."""
    return "data:image/svg+xml;base64," + base64.b64encode(svg.encode("utf-8")).decode("ascii")


def map_layers(
    ground_truth_classes: npt.NDArray[np.int8],
    explored_classes: npt.NDArray[np.int8],
    error_mask: npt.NDArray[np.bool_],
) -> npt.NDArray[np.float64]:
    """An RGB image (rows, cols, 3) of the explored map over the ground truth.

    Args:
        ground_truth_classes: (rows, cols) FREE (0) / OCCUPIED (100) classes of the ground truth.
        explored_classes: (rows, cols) UNKNOWN (-1) / FREE / OCCUPIED of the explored map,
            resampled onto the ground-truth grid.
        error_mask: (rows, cols) cells counted as map errors.

    Raises:
        ValueError: if the shapes differ.
    """
    shape = ground_truth_classes.shape
    if explored_classes.shape != shape or error_mask.shape != shape:
        msg = (
            f"map layers disagree: ground truth {shape}, explored {explored_classes.shape}, "
            f"errors {error_mask.shape}"
        )
        raise ValueError(msg)
    img = np.empty((*shape, 3), dtype=np.float64)
    img[...] = _GT_FREE
    img[ground_truth_classes == OCCUPIED] = _GT_OCCUPIED
    img[explored_classes == FREE] = _EXPLORED_FREE
    img[explored_classes == OCCUPIED] = _EXPLORED_OCCUPIED
    img[error_mask] = _ERROR
    return img


def _draw_map(
    ax: Axes,
    ground_truth: OccupancyGrid,
    explored_classes: npt.NDArray[np.int8],
    error_mask: npt.NDArray[np.bool_],
    trajectories: Mapping[str, Trajectory],
) -> None:
    """Draw the final map over the ground truth, error cells in red, and every robot's path
    into ``ax``: the one drawing of a map that every map figure uses."""
    gt_classes = ground_truth.trinary()
    img = map_layers(gt_classes, explored_classes, error_mask)
    x0, y0, x1, y1 = ground_truth.extent_world()
    ax.imshow(img, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest")
    for i, (robot, traj) in enumerate(sorted(trajectories.items())):
        if len(traj) == 0:
            continue
        color = SERIES_STYLES[i % len(SERIES_STYLES)][0]
        ax.plot(traj.xy_m[:, 0], traj.xy_m[:, 1], color=color, linewidth=1.0, label=robot)
        ax.plot(traj.xy_m[0, 0], traj.xy_m[0, 1], marker="o", color=color, markersize=4)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _map_legend(error_cells: int | None) -> list[Patch | Line2D]:
    from matplotlib.patches import Patch

    label = "map error" if error_cells is None else f"map error ({error_cells} cells)"
    return [
        Patch(color=_GT_FREE, label="ground truth free"),
        Patch(color=_GT_OCCUPIED, label="ground truth occupied"),
        Patch(color=_EXPLORED_FREE, label="explored free"),
        Patch(color=_EXPLORED_OCCUPIED, label="explored occupied"),
        Patch(color=_ERROR, label=label),
    ]


def _aspect(ground_truth: OccupancyGrid) -> float:
    x0, y0, x1, y1 = ground_truth.extent_world()
    return max(0.4, min(2.5, (y1 - y0) / max(x1 - x0, 1e-9)))


def map_figure(
    ground_truth: OccupancyGrid,
    explored_classes: npt.NDArray[np.int8],
    error_mask: npt.NDArray[np.bool_],
    trajectories: Mapping[str, Trajectory],
    *,
    title: str | None = None,
) -> Figure:
    """The final map over the ground truth, error cells in red, every robot's path.

    Args:
        ground_truth: the ground-truth grid (0/100 cells) at the scoring resolution.
        explored_classes: the explored map's classes on the ground-truth grid (rows, cols).
        error_mask: the map-error cells on the ground-truth grid (rows, cols).
        trajectories: one trajectory per robot, world frame in metres.
        title: optional axes title.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 6.4 * _aspect(ground_truth)))
    ax = fig.add_subplot()
    _draw_map(ax, ground_truth, explored_classes, error_mask, trajectories)
    if title:
        ax.set_title(title)
    handles = _map_legend(int(error_mask.sum()))
    robots_shown = [h for h in ax.get_lines() if not str(h.get_label()).startswith("_")]
    if len(robots_shown) <= 10:
        handles.extend(robots_shown)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    return fig


@dataclass(frozen=True)
class MapPanel:
    """One panel of :func:`maps_figure`: a run's final map on the ground-truth grid.

    Attributes:
        title: the panel's title (the algorithm, say).
        explored_classes: the explored map's classes on the ground-truth grid (rows, cols).
        error_mask: the map-error cells on the ground-truth grid (rows, cols).
        trajectories: one trajectory per robot, world frame in metres.
    """

    title: str
    explored_classes: npt.NDArray[np.int8]
    error_mask: npt.NDArray[np.bool_]
    trajectories: Mapping[str, Trajectory]


def maps_figure(ground_truth: OccupancyGrid, panels: Sequence[MapPanel]) -> Figure:
    """Final maps side by side over one ground truth (one panel each, at most three in a row),
    drawn as :func:`map_figure` draws one; each panel's title counts its error cells."""
    n = max(len(panels), 1)
    ncols = min(3, n)
    nrows = math.ceil(n / ncols)
    side = 4.2
    from matplotlib.figure import Figure

    fig = Figure(figsize=(side * ncols, side * _aspect(ground_truth) * nrows + 0.8))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for k, panel in enumerate(panels):
        ax = axes[k // ncols][k % ncols]
        _draw_map(ax, ground_truth, panel.explored_classes, panel.error_mask, panel.trajectories)
        ax.set_title(f"{panel.title}\n{int(panel.error_mask.sum())} error cells", fontsize=9)
    for k in range(len(panels), nrows * ncols):
        axes[k // ncols][k % ncols].set_visible(False)
    fig.legend(handles=_map_legend(None), loc="lower center", ncol=5, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0.0, 0.06, 1.0, 1.0))
    return fig


def clip_curve(
    curve: Sequence[tuple[float, float]], end_s: float | None
) -> list[tuple[float, float]]:
    """``curve`` (pairs of time since t0 and coverage) ending at ``end_s``: points after it
    dropped and, when the last kept point is earlier, its coverage held up to ``end_s``. Without
    ``end_s`` the curve is returned as it is."""
    points = [(float(t), float(c)) for t, c in curve]
    if end_s is None or not points:
        return points
    kept = [p for p in points if p[0] <= end_s]
    if not kept:
        return [(end_s, points[0][1])]
    if kept[-1][0] < end_s:
        kept.append((end_s, kept[-1][1]))
    return kept


def curve_band(
    curves: Sequence[Sequence[tuple[float, float]]], grid: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Median and quartiles over runs of step curves c(t) at the times ``grid``.

    A run counts at every time: before its first point at 0, after its end at its final
    coverage (an ended run keeps what it explored).

    Returns:
        (25th percentile, median, 75th percentile), each shaped like ``grid``.
    """
    values = np.zeros((len(curves), len(grid)), dtype=np.float64)
    for i, curve in enumerate(curves):
        if not curve:
            continue
        t = np.array([p[0] for p in curve], dtype=np.float64)
        c = np.array([p[1] for p in curve], dtype=np.float64)
        idx = np.searchsorted(t, grid, side="right") - 1
        values[i] = np.where(idx >= 0, c[np.clip(idx, 0, None)], 0.0)
    q25, q50, q75 = np.percentile(values, [25.0, 50.0, 75.0], axis=0)
    return q25, q50, q75


def coverage_figure(
    curves: Mapping[str, Sequence[Sequence[tuple[float, float]]]],
    *,
    target_fraction: float | None = None,
    timeout_s: float | None = None,
    title: str | None = None,
) -> Figure:
    """Coverage c(t) in percent against time since t0, one colour per series, with the target.

    Each run's curve is drawn as given (thin when a series has several runs: give them already
    ended at the run's t_end, see :func:`clip_curve`). A series of two or more runs also gets
    its median over the runs (thick) and the band between the quartiles, up to the end of its
    longest run; an ended run counts at its final coverage.

    Args:
        curves: series label → curves, each a sequence of (t_s since t0, coverage 0..1) pairs.
        target_fraction: the protocol's target explored fraction, drawn as a dashed line.
        timeout_s: the protocol's timeout, drawn as a dotted vertical line.
        title: optional axes title.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 3.6))
    ax = fig.add_subplot()
    for i, (label, series) in enumerate(curves.items()):
        color = SERIES_STYLES[i % len(SERIES_STYLES)][0]
        drawn = [c for c in series if c]
        several = len(drawn) > 1
        for k, curve in enumerate(drawn):
            t = [p[0] for p in curve]
            c = [100.0 * p[1] for p in curve]
            ax.plot(t, c, color=color, linewidth=0.6 if several else 1.2,
                    alpha=0.45 if several else 1.0, drawstyle="steps-post",
                    label=label if not several and k == 0 else "_nolegend_")
        if several:
            end = max(curve[-1][0] for curve in drawn)
            times = sorted({p[0] for curve in drawn for p in curve if p[0] <= end} | {end})
            grid = np.array(times, dtype=np.float64)
            q25, q50, q75 = curve_band(drawn, grid)
            ax.fill_between(grid, 100.0 * q25, 100.0 * q75, step="post", color=color,
                            alpha=0.18, linewidth=0.0)
            ax.plot(grid, 100.0 * q50, color=color, linewidth=2.0, drawstyle="steps-post",
                    label=f"{label}: median of {len(drawn)} runs, quartile band")
    if target_fraction is not None:
        ax.axhline(100.0 * target_fraction, color="#444444", linestyle="--", linewidth=1.0,
                   label=f"target {100.0 * target_fraction:g} %")
    ends = [curve[-1][0] for series in curves.values() for curve in series if curve]
    longest = max(ends, default=0.0)
    if timeout_s is not None:
        # Runs far shorter than the timeout would be squeezed against the left edge: the
        # axis then ends after the longest run and the legend says where the timeout is.
        beyond = longest > 0.0 and timeout_s > 1.5 * longest
        ax.axvline(timeout_s, color="#444444", linestyle=":", linewidth=1.0,
                   label=f"timeout {timeout_s:g} s" + (" (off the right edge)" if beyond else ""))
        if beyond:
            ax.set_xlim(0.0, 1.05 * longest)
    ax.set_ylim(0.0, 102.0)
    ax.set_xlim(left=0.0)
    ax.set_xlabel("time since t0 (s)")
    ax.set_ylabel("coverage c(t) (%)")
    ax.grid(True, linewidth=0.3)
    if title:
        ax.set_title(title)
    if len(curves) <= 12:
        ax.legend(fontsize=7, loc="lower right")
    return fig


def distribution_figure(
    values: Mapping[str, Sequence[tuple[float, bool]]],
    *,
    metric_label: str,
    unit: str,
    better: str | None = None,
) -> Figure:
    """One metric's distribution over runs, one box per algorithm with every run as a dot.

    Boxes are the quartiles with the median line, whiskers 1.5 interquartile ranges; every
    run is drawn over its box (jittered sideways by a fixed pattern), filled when it succeeded
    and hollow when it failed (its value censored as the statistics define).

    Args:
        values: algorithm → (value, succeeded) per run; algorithms without a value are left
            out of the boxes but keep their place on the axis.
        metric_label: the metric's name for the axis.
        unit: the metric's unit.
        better: ``"lower"`` or ``"higher"``, stated in the title when given.
    """
    algos = list(values)
    import matplotlib.colors
    from matplotlib.figure import Figure

    fig = Figure(figsize=(max(3.6, 1.3 * len(algos) + 1.8), 3.4))
    ax = fig.add_subplot()
    positions = [i + 1 for i, a in enumerate(algos) if values[a]]
    data = [[v for v, _ in values[a]] for a in algos if values[a]]
    if data:
        boxes = ax.boxplot(data, positions=positions, widths=0.55, patch_artist=True,
                           showfliers=False)
        for k, patch in enumerate(boxes["boxes"]):
            j = positions[k] - 1
            patch.set_gid(f"box-{j}")
            patch.set_facecolor((*matplotlib.colors.to_rgb(SERIES_STYLES[j % 10][0]), 0.2))
            patch.set_edgecolor(SERIES_STYLES[j % len(SERIES_STYLES)][0])
        for median in boxes["medians"]:
            median.set_color("#222222")
    for j, algo in enumerate(algos):
        color, marker = SERIES_STYLES[j % len(SERIES_STYLES)]
        runs = values[algo]
        if not runs:
            continue
        offsets = np.linspace(-0.18, 0.18, len(runs)) if len(runs) > 1 else np.zeros(1)
        x = j + 1 + offsets
        y = np.array([v for v, _ in runs], dtype=np.float64)
        ok = np.array([s for _, s in runs], dtype=bool)
        if ok.any():
            ax.scatter(x[ok], y[ok], s=18, marker=marker, color=color, zorder=3)
        if (~ok).any():
            ax.scatter(x[~ok], y[~ok], s=18, marker=marker, facecolors="none",
                       edgecolors=color, linewidths=1.0, zorder=3)
    ax.set_xticks(range(1, len(algos) + 1), algos, rotation=15 if len(algos) > 3 else 0,
                  fontsize=8)
    ax.set_xlim(0.4, len(algos) + 0.6)
    ax.set_ylabel(f"{metric_label} ({unit})" if unit else metric_label)
    ax.ticklabel_format(axis="y", useOffset=False, style="plain")
    ax.grid(True, axis="y", linewidth=0.3)
    title = metric_label
    if better:
        title += f" ({better} is better)"
    ax.set_title(title, fontsize=10)
    return fig


def distance_figure(
    distances: Mapping[str, Mapping[str, Sequence[float]]], *, unit: str = "m"
) -> Figure:
    """Distance travelled per robot: one group of bars per robot, one bar per algorithm (its
    median over the runs, with the runs' range as an error bar when there are several).

    Args:
        distances: algorithm → robot → the robot's distance in each run.
        unit: the distances' unit.
    """
    algos = list(distances)
    robots = sorted({r for per_robot in distances.values() for r in per_robot},
                    key=_natural_key)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(max(4.0, 0.55 * len(robots) * max(len(algos), 1) + 1.8), 3.4))
    ax = fig.add_subplot()
    width = 0.8 / max(len(algos), 1)
    for j, algo in enumerate(algos):
        color = SERIES_STYLES[j % len(SERIES_STYLES)][0]
        xs, heights, lo, hi = [], [], [], []
        for i, robot in enumerate(robots):
            runs = [v for v in distances[algo].get(robot, ()) if math.isfinite(v)]
            if not runs:
                continue
            med = float(np.median(runs))
            xs.append(i - 0.4 + width * (j + 0.5))
            heights.append(med)
            lo.append(med - min(runs))
            hi.append(max(runs) - med)
        if not xs:
            continue
        bars = ax.bar(xs, heights, width=width * 0.92, color=color, label=algo)
        for bar in bars:
            bar.set_gid(f"bar-{j}")
        if any(lo) or any(hi):
            ax.errorbar(xs, heights, yerr=np.vstack([lo, hi]), fmt="none", ecolor="#333333",
                        elinewidth=0.8, capsize=2)
    ax.set_xticks(range(len(robots)), robots, fontsize=8)
    ax.set_xlabel("robot")
    ax.set_ylabel(f"distance travelled ({unit})")
    ax.grid(True, axis="y", linewidth=0.3)
    if len(algos) > 1 or any(len(v) > 1 for d in distances.values() for v in d.values()):
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2),
                  ncol=min(3, len(algos)), frameon=False)
    return fig


def _natural_key(text: str) -> list[object]:
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", text)]


def _marker_area(successes: int, max_runs: int) -> float:
    # Area grows with the number of successful runs, as in the paper's figures 4-7.
    return 14.0 + 70.0 * successes / max(max_runs, 1)


def fleet_size_figure(
    points: Sequence[FleetPoint],
    *,
    metric_label: str,
    unit: str,
    confidence: float = 0.95,
    algorithms: Sequence[str] | None = None,
    terrains: Sequence[str] | None = None,
) -> Figure:
    """The paper's figures 4–7: a metric against fleet size, one panel per terrain (2 columns:
    2x2 for four terrains), one series per algorithm, median with confidence-interval error
    bars, marker area by the number of successful runs.

    A point whose runs all failed is drawn with a hollow marker at its censored median (for
    exploration time: the timeout); the legend counts those points per series.

    Args:
        points: the medians to draw.
        metric_label: the metric's name for the axis, e.g. ``"exploration time"``.
        unit: the metric's unit, e.g. ``"s"``.
        confidence: the confidence level of the intervals (stated in the title).
        algorithms: series order (default: order of first appearance); fixes the styles.
        terrains: panel order (default: sorted).
    """
    algos = list(algorithms) if algorithms is not None else list(
        dict.fromkeys(p.algorithm for p in points)
    )
    panels = list(terrains) if terrains is not None else sorted({p.terrain for p in points})
    if not panels:
        panels = ["(no data)"]
    ncols = 1 if len(panels) == 1 else 2
    nrows = math.ceil(len(panels) / ncols)
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.ticker import MaxNLocator

    fig = Figure(figsize=(5.2 * ncols, 3.4 * nrows + 0.9))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    max_runs = max((p.runs for p in points), default=1)
    failed_counts = {a: 0 for a in algos}
    for k, terrain in enumerate(panels):
        ax = axes[k // ncols][k % ncols]
        for j, algo in enumerate(algos):
            color, marker = SERIES_STYLES[j % len(SERIES_STYLES)]
            pts = sorted(
                (p for p in points if p.terrain == terrain and p.algorithm == algo),
                key=lambda p: p.fleet_size,
            )
            if not pts:
                continue
            x = np.array([p.fleet_size for p in pts], dtype=np.float64)
            y = np.array([p.median for p in pts], dtype=np.float64)
            lo = np.clip(y - np.array([p.ci_low for p in pts]), 0.0, None)
            hi = np.clip(np.array([p.ci_high for p in pts]) - y, 0.0, None)
            ax.errorbar(x, y, yerr=np.vstack([lo, hi]), fmt="none", ecolor=color,
                        elinewidth=0.8, capsize=2, alpha=0.8)
            ax.plot(x, y, color=color, linewidth=0.6, alpha=0.5)
            ok = np.array([p.successes > 0 for p in pts])
            sizes = np.array([_marker_area(p.successes, max_runs) for p in pts])
            if ok.any():
                ax.scatter(x[ok], y[ok], s=sizes[ok], marker=marker, color=color,
                           edgecolors=color, zorder=3)
            if (~ok).any():
                failed_counts[algo] += int((~ok).sum())
                ax.scatter(x[~ok], y[~ok], s=_marker_area(max_runs, max_runs), marker=marker,
                           facecolors="none", edgecolors=color, linewidths=1.2, zorder=3)
        ax.set_title(terrain)
        sizes_here = sorted({p.fleet_size for p in points if p.terrain == terrain})
        if 0 < len(sizes_here) <= 12:
            ax.set_xticks(sizes_here)
            ax.set_xlim(sizes_here[0] - 0.5, sizes_here[-1] + 0.5)
        else:
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel("fleet size (robots)")
        ax.set_ylabel(f"{metric_label} ({unit})" if unit else metric_label)
        # Values such as a completeness of 0.99001 must read as such, not as an offset.
        ax.ticklabel_format(axis="y", useOffset=False, style="plain")
        ax.grid(True, linewidth=0.3)
    for k in range(len(panels), nrows * ncols):
        axes[k // ncols][k % ncols].set_visible(False)
    handles: list[Line2D] = []
    for j, algo in enumerate(algos):
        color, marker = SERIES_STYLES[j % len(SERIES_STYLES)]
        label = algo
        if failed_counts[algo]:
            k = failed_counts[algo]
            label += f" ({k} all-failed point{'s' if k != 1 else ''}, hollow)"
        handles.append(Line2D([], [], color=color, marker=marker, linestyle="none", label=label))
    for succ in sorted({1, max_runs}):
        handles.append(Line2D([], [], color="#555555", marker="o", linestyle="none",
                              markersize=math.sqrt(_marker_area(succ, max_runs)),
                              label=f"{succ} successful run{'s' if succ != 1 else ''}"))
    fig.legend(handles=handles, loc="lower center", ncol=min(4, len(handles)), fontsize=8,
               frameon=False)
    fig.suptitle(f"{metric_label}: median with {confidence:g} confidence interval")
    fig.tight_layout(rect=(0.0, 0.07 + 0.02 * (len(handles) // 4), 1.0, 0.96))
    return fig
