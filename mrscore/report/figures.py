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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import matplotlib
import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from mrscore.maps.grid import FREE, OCCUPIED, OccupancyGrid
from mrscore.trajectories.trajectory import Trajectory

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
    gt_classes = ground_truth.trinary()
    img = map_layers(gt_classes, explored_classes, error_mask)
    x0, y0, x1, y1 = ground_truth.extent_world()
    fig = Figure(figsize=(6.4, 6.4 * max(0.4, min(2.5, (y1 - y0) / max(x1 - x0, 1e-9)))))
    ax = fig.add_subplot()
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
    if title:
        ax.set_title(title)
    handles: list[Patch | Line2D] = [
        Patch(color=_GT_FREE, label="ground truth free"),
        Patch(color=_GT_OCCUPIED, label="ground truth occupied"),
        Patch(color=_EXPLORED_FREE, label="explored free"),
        Patch(color=_EXPLORED_OCCUPIED, label="explored occupied"),
        Patch(color=_ERROR, label=f"map error ({int(error_mask.sum())} cells)"),
    ]
    robots_shown = [h for h in ax.get_lines() if not str(h.get_label()).startswith("_")]
    if len(robots_shown) <= 10:
        handles.extend(robots_shown)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    return fig


def coverage_figure(
    curves: Mapping[str, Sequence[Sequence[tuple[float, float]]]],
    *,
    target_fraction: float | None = None,
    timeout_s: float | None = None,
    title: str | None = None,
) -> Figure:
    """Coverage c(t) in percent against time since t0, one colour per series, with the target.

    Args:
        curves: series label → curves, each a sequence of (t_s since t0, coverage 0..1) pairs.
        target_fraction: the protocol's target explored fraction, drawn as a dashed line.
        timeout_s: the protocol's timeout, drawn as a dotted vertical line.
        title: optional axes title.
    """
    fig = Figure(figsize=(6.4, 3.6))
    ax = fig.add_subplot()
    for i, (label, series) in enumerate(curves.items()):
        color = SERIES_STYLES[i % len(SERIES_STYLES)][0]
        alpha = 1.0 if len(series) <= 1 else max(0.35, 1.0 / math.sqrt(len(series)))
        first = True
        for curve in series:
            if not curve:
                continue
            t = [p[0] for p in curve]
            c = [100.0 * p[1] for p in curve]
            ax.plot(t, c, color=color, linewidth=1.2, alpha=alpha,
                    label=label if first else "_nolegend_", drawstyle="steps-post")
            first = False
    if target_fraction is not None:
        ax.axhline(100.0 * target_fraction, color="#444444", linestyle="--", linewidth=1.0,
                   label=f"target {100.0 * target_fraction:g} %")
    if timeout_s is not None:
        ax.axvline(timeout_s, color="#444444", linestyle=":", linewidth=1.0,
                   label=f"timeout {timeout_s:g} s")
    ax.set_ylim(0.0, 102.0)
    ax.set_xlabel("time since t0 (s)")
    ax.set_ylabel("coverage c(t) (%)")
    ax.grid(True, linewidth=0.3)
    if title:
        ax.set_title(title)
    if len(curves) <= 12:
        ax.legend(fontsize=7, loc="lower right")
    return fig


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
