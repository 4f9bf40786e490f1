"""The per-run content of a report: the final map over the ground truth with error cells
marked, every robot's trajectory, the coverage curve c(t) and the metrics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mrscore.maps.grid import OccupancyGrid
from mrscore.report.figures import (
    clip_curve,
    coverage_figure,
    distance_figure,
    figure_to_svg,
    map_figure,
    svg_data_uri,
)
from mrscore.report.html import ExportTable, FigureView, export_table
from mrscore.runlog.model import MERGED, MapSnapshot, RunLog
from mrscore.spec.scorecard import PAPER_METRICS, ScoreCard
from mrscore.spec.setup import Setup
from mrscore.trajectories.trajectory import Trajectory

#: What a page drawn without figures says instead.
NO_FIGURES_NOTE = (
    "Figures are not drawn here, to keep a run quick: 'mrscore report' on this folder (or "
    "'mrscore run ... --figures') draws them."
)


@dataclass(frozen=True)
class RunView:
    """Everything the run section of a page shows."""

    run_id: str
    setup_id: str
    algorithm: str
    status: str
    seed: int | None
    figures: tuple[FigureView, ...]
    metrics: ExportTable
    notes: tuple[str, ...]


def final_map(runlog: RunLog) -> MapSnapshot | None:
    """The map a run ends with: the last merged snapshot if there is one, else the last
    per-robot snapshot that knows the most cells."""
    maps = runlog.maps
    robots = list(maps.robots())
    if MERGED in robots:
        times = maps.times(MERGED)
        if times:
            return maps.snapshot(MERGED, len(times) - 1)
    best: MapSnapshot | None = None
    best_known = -1
    for robot in robots:
        times = maps.times(robot)
        if not times:
            continue
        snap = maps.snapshot(robot, len(times) - 1)
        known = int(np.count_nonzero(snap.grid.data >= 0))
        if known > best_known:
            best, best_known = snap, known
    return best


def robot_paths(runlog: RunLog) -> dict[str, Trajectory]:
    """Each robot's ground-truth trajectory, or its estimate where there is no ground truth."""
    out: dict[str, Trajectory] = {}
    for robot, by_source in runlog.trajectories.items():
        traj = by_source.get("ground_truth") or by_source.get("estimate")
        if traj is not None:
            out[robot] = traj
    return out


def error_cells(
    ground_truth: OccupancyGrid, explored_classes: npt.NDArray[np.int8]
) -> npt.NDArray[np.bool_]:
    """Cells of G that the explored map knows with a class other than G's: the scorer's own
    error mask (known cells outside G's extent are counted by the scorer, not drawn)."""
    from mrscore.metrics.quality import error_mask

    return error_mask(explored_classes, ground_truth.trinary())


@dataclass(frozen=True)
class FinalMap:
    """A run's final map on the ground-truth grid, ready to draw."""

    snapshot: MapSnapshot
    classes: npt.NDArray[np.int8]
    errors: npt.NDArray[np.bool_]
    trajectories: dict[str, Trajectory]

    @property
    def which(self) -> str:
        """``the merged map`` or ``the map of <robot>``."""
        return "the merged map" if self.snapshot.robot == MERGED else (
            f"the map of {self.snapshot.robot}"
        )


def final_map_layers(runlog: RunLog, ground_truth: OccupancyGrid) -> FinalMap | None:
    """The run's final map (:func:`final_map`) resampled onto ``ground_truth`` with its
    error cells and the robots' paths, or ``None`` if the run has no map snapshot."""
    from mrscore.maps.resample import resample_to_grid

    snap = final_map(runlog)
    if snap is None:
        return None
    classes = resample_to_grid(snap.grid, ground_truth)
    return FinalMap(snap, classes, error_cells(ground_truth, classes), robot_paths(runlog))


def robot_distances(card: ScoreCard) -> dict[str, float]:
    """Robot → distance travelled, from the card's ``robot_distance/<robot>`` values."""
    out: dict[str, float] = {}
    for name, mv in card.metrics.items():
        base, _, robot = name.partition("/")
        if base == "robot_distance" and robot and mv.value is not None:
            out[robot] = float(mv.value)
    return out


def metrics_rows(card: ScoreCard) -> list[dict[str, object]]:
    """One row per metric of ``card``: the paper's five first, then the extras by name."""
    names = [m for m in PAPER_METRICS if m in card.metrics]
    names += sorted(m for m in card.metrics if m not in PAPER_METRICS)
    rows: list[dict[str, object]] = []
    for name in names:
        mv = card.metrics[name]
        rows.append({
            "metric": name,
            "value": mv.value,
            "unit": mv.unit,
            "version": mv.version,
            "note": mv.reason or ", ".join(f"{k}={v}" for k, v in sorted(mv.provenance.items())),
        })
    return rows


def run_view(
    card: ScoreCard,
    *,
    runlog: RunLog | None = None,
    setup: Setup | None = None,
    ground_truth: OccupancyGrid | None = None,
    key: str = "run",
    figures: bool = True,
) -> RunView:
    """The run section of ``card``'s run.

    The map figure needs ``runlog`` and ``ground_truth`` (the ground-truth grid at the scoring
    resolution); without them the section says so and shows the rest. ``setup`` supplies the
    coverage target and timeout lines. Without ``figures`` none is drawn and the section says
    how to draw them.
    """
    drawn: list[FigureView] = []
    notes: list[str] = []
    if not figures:
        notes.append(NO_FIGURES_NOTE)
    if not figures:
        pass
    elif runlog is not None and ground_truth is not None:
        layers = final_map_layers(runlog, ground_truth)
        if layers is None:
            notes.append("The run has no map snapshot: no map figure.")
        else:
            errors = layers.errors
            fig = map_figure(ground_truth, layers.classes, errors, layers.trajectories)
            drawn.append(FigureView(
                key=f"{key}-map",
                uri=svg_data_uri(figure_to_svg(fig)),
                alt=f"final map of run {card.run_id} over the ground truth",
                caption=(
                    f"Final map ({layers.which} at t = {layers.snapshot.t_s:g} s) over the "
                    "ground truth: "
                    "ground truth in grey (free light, occupied dark), explored free in light "
                    "blue, explored occupied in dark blue, map-error cells in red "
                    f"({int(errors.sum())} cells inside the terrain); lines are the robots' "
                    "trajectories, dots their start poses."
                ),
            ))
    elif ground_truth is None:
        notes.append("The setup's ground truth is not available here: no map figure.")
    if card.coverage_curve and figures:
        target = setup.protocol.target_explored_fraction if setup is not None else None
        timeout = setup.protocol.timeout_s if setup is not None else None
        end = card.run_end.t_end_s - card.run_end.t0_s if card.run_end is not None else None
        fig = coverage_figure({"fleet": [clip_curve(card.coverage_curve, end)]},
                              target_fraction=target, timeout_s=timeout)
        drawn.append(FigureView(
            key=f"{key}-coverage",
            uri=svg_data_uri(figure_to_svg(fig)),
            alt=f"coverage curve of run {card.run_id}",
            caption="Coverage c(t) = M(t)/P against time since t0, up to the run's end "
                    "t_end; the dashed line is the target explored fraction, the dotted line "
                    "the timeout.",
        ))
    distances = robot_distances(card)
    if distances and figures:
        unit = next((mv.unit for n, mv in card.metrics.items()
                     if n.startswith("robot_distance/")), "m")
        fig = distance_figure({"run": {r: [d] for r, d in distances.items()}}, unit=unit)
        drawn.append(FigureView(
            key=f"{key}-distance",
            uri=svg_data_uri(figure_to_svg(fig)),
            alt=f"distance travelled per robot in run {card.run_id}",
            caption="Distance travelled by each robot up to t_end (robot_distance).",
        ))
    from mrscore.scoring.results import algorithm_name

    algorithm = algorithm_name(card.algorithm)
    return RunView(
        run_id=card.run_id,
        setup_id=card.setup_id,
        algorithm=algorithm,
        status=card.status,
        seed=card.seed,
        figures=tuple(drawn),
        metrics=export_table(f"{key}-metrics", "Metrics", metrics_rows(card), sortable=False),
        notes=tuple(notes),
    )
