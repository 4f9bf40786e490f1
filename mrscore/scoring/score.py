"""The one scorer: a RunLog (simulated or foreign) against its setup's ground truth gives a
ScoreCard. Also the ScoreCard's JSON file (written atomically).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from mrscore import __version__
from mrscore._atomic import atomic_write_text
from mrscore.errors import ScoringError, SpecError, problem
from mrscore.maps.grid import FREE
from mrscore.maps.resample import map_classes
from mrscore.metrics.catalog import get_metric, registered_metrics
from mrscore.metrics.coverage import clock_s, thin_curve
from mrscore.metrics.inputs import MetricInputs, prepare_inputs
from mrscore.runlog.model import MERGED, InMemoryMaps, RunLog
from mrscore.spec.scorecard import PAPER_METRICS, MetricValue, RunEnd, ScoreCard
from mrscore.spec.setup import Setup
from mrscore.trajectories.trajectory import PoseSource, Trajectory

if TYPE_CHECKING:
    from mrscore.maps.ground_truth import GroundTruth

AREA_BASES = ("explorable", "free")
#: Ground-truth poses are preferred to the robot's own estimates (docs/metrics.md).
_POSE_PREFERENCE: tuple[PoseSource, ...] = ("ground_truth", "estimate")


def _chosen_trajectories(runlog: RunLog) -> tuple[dict[str, Trajectory], dict[str, str]]:
    """One trajectory per robot, ground truth preferred; and the source of each."""
    chosen: dict[str, Trajectory] = {}
    sources: dict[str, str] = {}
    for robot, by_source in sorted(runlog.trajectories.items()):
        for source in _POSE_PREFERENCE:
            tr = by_source.get(source)
            if tr is not None and len(tr) > 0:
                chosen[robot] = tr
                sources[robot] = source
                break
    return chosen, sources


def _check_consistency(runlog: RunLog, setup: Setup, setup_hash: str, source: str) -> None:
    meta = runlog.meta
    foreign = meta.status == "foreign"
    if not foreign and meta.setup_id != setup.id:
        raise ScoringError(
            problem(
                source,
                "setup_id",
                meta.setup_id,
                f"the run was made for another setup than {setup.id!r}",
                "score it against its own setup",
            )
        )
    if not foreign and meta.setup_hash != setup_hash:
        raise ScoringError(
            problem(
                source,
                "setup_hash",
                meta.setup_hash,
                f"differs from the hash of setup {setup.id!r} ({setup_hash[:12]}...): the setup "
                "changed since the run was made",
                "re-run it, or score the setup version it was made with",
            )
        )
    robots_with_maps = {r for r in runlog.maps.robots() if r != MERGED}
    chosen, _ = _chosen_trajectories(runlog)
    if not list(runlog.maps.robots()) and not chosen:
        raise ScoringError(
            problem(
                source,
                "maps",
                None,
                "the run has neither a map snapshot nor a trajectory",
                "record the explored maps, the robots' poses, or both",
            )
        )
    if chosen:
        missing = sorted((robots_with_maps | set(meta.robots)) - set(chosen))
        if missing:
            raise ScoringError(
                problem(
                    source,
                    "trajectories",
                    missing[0],
                    "this robot has no trajectory while others have",
                    "record its poses, or leave its map out",
                )
            )
    if len(chosen) > setup.fleet.size:
        raise ScoringError(
            problem(
                source,
                "trajectories",
                len(chosen),
                f"more robots than the setup's fleet of {setup.fleet.size}",
                "score the run against the setup it was made with",
            )
        )


def _check_end_map(inputs: MetricInputs, source: str) -> None:
    end = inputs.end_map
    if end is None:
        raise ScoringError(
            problem(
                source,
                "maps",
                None,
                f"no map snapshot lies at or before the end of the run (t_end = "
                f"{inputs.t_end_s:g} s, {inputs.end_rule})",
                "record the maps during the run, not only after it",
            )
        )


def score_run(
    runlog: RunLog,
    setup: Setup,
    *,
    ground_truth: GroundTruth | None = None,
    area_basis: str | None = None,
    tolerance_cells: int = 1,
    quality_resolutions_m: Sequence[float] = (),
) -> ScoreCard:
    """Score one run against ``setup``: the paper's five metrics and the extras, every one
    evaluated at the run's end t_end (``docs/metrics.md``).

    The ground truth is rasterised at ``setup.protocol.scoring_resolution_m`` with the doors
    that are open at some instant of the protocol's time open (:func:`scoring_doors`); the
    explorable region E is taken from the fleet's start cells. A run with trajectories but no
    map gets its cost and per-robot distances; its map metrics are null with their reason and
    its status is ``unknown``.

    Args:
        runlog: the run (simulated or foreign).
        setup: the setup it was run on.
        ground_truth: the setup's ground truth if already loaded (else loaded here).
        area_basis: ``explorable`` or ``free``; default the setup's protocol.
        tolerance_cells: k for ``map_quality_tolerant``.
        quality_resolutions_m: further scoring resolutions (m) at which the end map's
            completeness and quality are also reported, as ``map_completeness@<r>m`` and
            ``map_quality@<r>m`` (the paper: map error depends on the resolution).

    Raises:
        ScoringError: the run does not belong to the setup (setup id or hash differ; allowed
            for foreign runs), a robot has no trajectory while others have, the run has no
            map and no trajectory, no map snapshot at or before t_end, the area
            basis is unknown, or the explorable region is empty.
        GroundTruthError: the ground truth cannot be loaded.
    """
    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.maps.ground_truth import scoring_doors, start_cells
    from mrscore.maps.regions import explorable_region
    from mrscore.spec.hashing import setup_hash

    source = f"run {runlog.meta.run_id!r}"
    basis = area_basis if area_basis is not None else setup.protocol.area_basis
    if basis not in AREA_BASES:
        raise ScoringError(
            problem(None, "area_basis", basis, "unknown area basis", "use 'explorable' or 'free'")
        )
    for r in quality_resolutions_m:
        if not (r > 0 and math.isfinite(r)):
            raise ScoringError(
                problem(None, "quality_resolutions_m", r, "must be a positive number of metres")
            )
    if tolerance_cells < 0:
        raise ScoringError(
            problem(None, "tolerance_cells", tolerance_cells, "must be >= 0", "give a cell count")
        )
    digest = setup_hash(setup)
    _check_consistency(runlog, setup, digest, source)

    gt = ground_truth if ground_truth is not None else load_ground_truth(setup)
    protocol = setup.protocol
    doors = scoring_doors(setup, gt)
    truth_grid = gt.grid(protocol.scoring_resolution_m, doors)
    starts = start_cells(setup, truth_grid)
    classes = map_classes(truth_grid)
    region = explorable_region(classes, starts, "free" if basis == "free" else "explorable")
    # The FREE cells of the explorable region are exactly the free-only region (only walls
    # are added to it), so the second basis needs no second labelling of the grid.
    free_region = region if basis == "free" else region & (classes == FREE)
    if not region.any():
        raise ScoringError(
            problem(
                setup.id,
                "fleet.start",
                None,
                "the explorable region is empty: no start pose lies on free ground of the "
                "ground truth",
                "move the start poses into free space",
            )
        )
    trajectories, sources = _chosen_trajectories(runlog)
    meta = runlog.meta
    inputs = prepare_inputs(
        truth_grid,
        region,
        runlog.maps,
        trajectories,
        target_fraction=protocol.target_explored_fraction,
        timeout_s=protocol.timeout_s,
        sampling_rate_hz=protocol.sampling_rate_hz,
        free_region=free_region,
        area_basis=basis,
        pose_sources=sources,
        start_time_s=meta.start_time_s,
        end_time_s=meta.end_time_s,
        map_time_known=meta.notes.get("map_time_known", True) is not False,
        events=runlog.events,
        tolerance_cells=tolerance_cells,
    )
    if inputs.series:
        _check_end_map(inputs, source)
    card = scorecard_from_inputs(inputs, runlog, setup, digest)
    if not quality_resolutions_m or inputs.end_map is None:
        return card
    end_name = inputs.end_map.name
    end_times = list(runlog.maps.times(end_name))
    end_snapshot = runlog.maps.snapshot(end_name, end_times.index(inputs.end_map.t_s))
    extra: dict[str, MetricValue] = {}
    for r in quality_resolutions_m:
        grid_r = gt.grid(r, doors)
        classes_r = map_classes(grid_r)
        region_r = explorable_region(
            classes_r, start_cells(setup, grid_r), "free" if basis == "free" else "explorable"
        )
        at_r = prepare_inputs(
            grid_r,
            region_r,
            InMemoryMaps([end_snapshot]),
            {},
            target_fraction=protocol.target_explored_fraction,
            timeout_s=protocol.timeout_s,
            sampling_rate_hz=protocol.sampling_rate_hz,
            area_basis=basis,
            start_time_s=inputs.t0_s,
            end_at_s=inputs.t_end_s,
        )
        for name in ("map_completeness", "map_quality"):
            for value in get_metric(name).evaluate(at_r).values():
                extra[f"{name}@{r:g}m"] = value
    return card.model_copy(update={"metrics": {**card.metrics, **extra}})


def _status(inputs: MetricInputs) -> Literal["success", "failed", "unknown"]:
    if not inputs.series:
        return "unknown"  # trajectories only: nothing tells whether the target was reached
    if inputs.map_time_known:
        return "success" if inputs.reached is not None else "failed"
    # A lone final map: its time is unknown, so success can only mean "the map is complete".
    return "success" if inputs.reaching(inputs.target_fraction) is not None else "failed"


def scorecard_from_inputs(
    inputs: MetricInputs, runlog: RunLog, setup: Setup, setup_hash: str
) -> ScoreCard:
    """Evaluate every registered metric on ``inputs`` and assemble the run's ScoreCard (the
    paper's five first, then the extras by name)."""
    values: dict[str, MetricValue] = {}
    for spec in registered_metrics().values():
        values.update(spec.evaluate(inputs))
    ordered = {k: values[k] for k in PAPER_METRICS if k in values}
    ordered.update({k: v for k, v in sorted(values.items()) if k not in ordered})
    curve: tuple[tuple[float, float], ...] = ()
    if inputs.map_time_known and inputs.series:
        t, c = inputs.curve
        curve = tuple((clock_s(ts - inputs.t0_s), cv) for ts, cv in thin_curve(t, c))
    meta = runlog.meta
    return ScoreCard(
        run_id=meta.run_id,
        setup_id=setup.id,
        setup_hash=setup_hash,
        algorithm=meta.algorithm.model_dump(),
        seed=meta.seed,
        run_index=meta.run_index,
        status=_status(inputs),
        metrics=ordered,
        coverage_curve=curve,
        software={**meta.software, "mrscore_scorer": __version__},
        run_end=RunEnd(
            t0_s=clock_s(inputs.t0_s),
            t_end_s=clock_s(inputs.t_end_s),
            rule=inputs.end_rule,
            log_end_s=clock_s(inputs.log_end_s),
            ignored_s=clock_s(inputs.after_end.seconds),
            ignored_snapshots=inputs.after_end.snapshots,
            ignored_poses=inputs.after_end.poses,
        ),
    )


# ------------------------------------------------------------------------- the JSON file


def _json_safe(card: ScoreCard) -> str:
    # JSON has no NaN or infinity; a metric never produces them, but a hand-made card could.
    for key, mv in card.metrics.items():
        if mv.value is not None and not math.isfinite(mv.value):
            raise ScoringError(
                problem(
                    None, f"metrics.{key}.value", mv.value, "is not finite", "use null and a reason"
                )
            )
    return card.model_dump_json(indent=2)


def write_scorecard(card: ScoreCard, path: Path) -> Path:
    """Write ``card`` as JSON to ``path`` atomically (temp file, fsync, rename); returns it.

    Raises:
        ScoringError: a metric value is NaN or infinite.
    """
    path = Path(path)
    text = _json_safe(card) + "\n"
    atomic_write_text(path, text)
    return path


def read_scorecard(path: Path) -> ScoreCard:
    """Read and validate a ScoreCard JSON file.

    Raises:
        SpecError: missing or malformed file, or not a scorecard (one line per finding).
        SpecVersionError: a newer or unknown ``spec_version``.
    """
    from mrscore.spec.loader import load_document

    path = Path(path)
    if not path.is_file():
        raise SpecError(
            problem(path, None, None, "does not exist", "give the path of a scorecard.json")
        )
    doc: Any = load_document(path)
    if not isinstance(doc, ScoreCard):
        raise SpecError(
            problem(
                path,
                "kind",
                getattr(doc, "kind", None),
                "is not a scorecard",
                "kind must be scorecard",
            )
        )
    return doc
