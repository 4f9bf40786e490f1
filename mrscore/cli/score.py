"""``mrscore score``: score foreign logs (maps, trajectories, bags) or a RunLog against a
setup."""

from __future__ import annotations

import contextlib
import json
import math
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from mrscore.cli.app import app
from mrscore.errors import AdapterError

if TYPE_CHECKING:
    from mrscore.scoring.foreign import ForeignScore

#: Provenance entries worth a column in the table (the JSON and the ScoreCard have all).
_NOTE_KEYS = ("pose_source", "end_map", "censored", "outside_cells")


def _format(value: float | None) -> str:
    if value is None:
        return "—"
    if value == 0 or 1e-3 <= abs(value) < 1e6:
        return f"{value:.4g}" if abs(value) < 1 else f"{value:,.2f}"
    return f"{value:.3e}"


def _print_table(result: ForeignScore) -> None:
    from rich.console import Console
    from rich.table import Table

    from mrscore.spec.scorecard import PAPER_METRICS

    card = result.card
    console = Console()
    table = Table(
        title=f"{card.setup_id} — run {card.run_id} — {card.status}", title_justify="left"
    )
    table.add_column("metric")
    table.add_column("value", justify="right")
    table.add_column("unit")
    table.add_column("note")
    extras = [k for k in card.metrics if k not in PAPER_METRICS]
    for i, name in enumerate([k for k in PAPER_METRICS if k in card.metrics] + extras):
        mv = card.metrics[name]
        shown = {k: v for k, v in mv.provenance.items() if k in _NOTE_KEYS}
        note = mv.reason or ", ".join(f"{k}: {v}" for k, v in shown.items())
        if i == len([k for k in PAPER_METRICS if k in card.metrics]):
            table.add_section()
        table.add_row(name, _format(mv.value), mv.unit, note)
    console.print(table)
    alignment = result.runlog.meta.notes.get("alignment", {})
    for robot, est in (alignment.get("estimates") or {}).items():
        console.print(
            f"alignment of {robot}: x {est['x_m']:.3f} m, y {est['y_m']:.3f} m, yaw "
            f"{math.degrees(est['yaw_rad']):.2f} deg, residual {est['residual_m']:.3f} m, "
            f"inliers {100 * est['inlier_fraction']:.1f} %",
            markup=False,
            highlight=False,
        )
    if result.written:
        console.print(
            "wrote " + " and ".join(str(p) for p in result.written),
            markup=False,
            highlight=False,
            soft_wrap=True,
        )


@contextlib.contextmanager
def _warnings_as_lines() -> Iterator[None]:
    """Show each warning about the logs as one line on stderr, ``mrscore: warning: ...``
    (Python's own display adds the source line of the library); others pass as they are."""
    import sys
    import warnings

    from mrscore.adapters.poses import AdapterWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", AdapterWarning)
        try:
            yield
        finally:
            for w in caught:
                if issubclass(w.category, AdapterWarning):
                    print(f"mrscore: warning: {w.message}", file=sys.stderr)
                else:
                    warnings.showwarning(w.message, w.category, w.filename, w.lineno)


@app.command("score")
def score_command(
    setup: Annotated[
        str, typer.Option("--setup", help="Setup id (see `mrscore setups list`) or setup file.")
    ],
    map_: Annotated[
        list[str] | None,
        typer.Option(
            "--map",
            help="map_server YAML: the merged map, or ROBOT=FILE for one robot's (repeatable).",
        ),
    ] = None,
    trajectory: Annotated[
        list[str] | None,
        typer.Option(
            "--trajectory",
            help="[ROBOT=]FILE in TUM, KITTI, EuRoC, CSV or Parquet (repeatable); the robot "
            "defaults to the file name.",
        ),
    ] = None,
    bag: Annotated[
        list[Path] | None,
        typer.Option(
            "--bag",
            help="ROS 1 .bag file, ROS 2 bag folder or .mcap/.db3 file (repeatable).",
            readable=False,  # checked by the reader, with a one-line message
        ),
    ] = None,
    profile: Annotated[
        str | None,
        typer.Option("--profile", help="Adapter profile: a shipped name or a profile file."),
    ] = None,
    folder: Annotated[
        Path | None,
        typer.Option(
            "--dir", help="Folder of logs read with the profile's file patterns.", readable=False
        ),
    ] = None,
    runlog: Annotated[
        Path | None,
        typer.Option("--runlog", help="Score an mrscore RunLog folder as it is.", readable=False),
    ] = None,
    align: Annotated[
        str,
        typer.Option("--align", help="none, auto (estimate against the ground truth) or X,Y,YAW."),
    ] = "none",
    clock: Annotated[
        str | None,
        typer.Option("--clock", help="Bag clock: header (message stamps) or record (bag time)."),
    ] = None,
    trajectory_format: Annotated[
        str,
        typer.Option(
            "--format",
            help="Trajectory file format: auto, tum, kitti, euroc, csv, parquet (or another "
            "registered format).",
        ),
    ] = "auto",
    pose_source: Annotated[
        str | None,
        typer.Option("--pose-source", help="Trajectory files hold ground_truth or estimate poses."),
    ] = None,
    kitti_rate_hz: Annotated[
        float | None,
        typer.Option("--kitti-rate", help="Pose rate (Hz) of KITTI files, which have no stamps."),
    ] = None,
    allow_unsorted: Annotated[
        bool,
        typer.Option("--allow-unsorted", help="Sort trajectory files by time instead of failing."),
    ] = False,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            help="Write the RunLog and the ScoreCard here (a new folder, or one without them).",
            readable=False,
        ),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    progress: Annotated[
        bool | None,
        typer.Option("--progress/--no-progress", help="Progress bar while reading bags."),
    ] = None,
    strict: Annotated[
        bool,
        typer.Option(
            "--strict",
            help="Refuse logs that give a warning (pose jumps faster than any robot of the "
            "setup, poses out of the plane); nothing is written then.",
        ),
    ] = False,
) -> None:
    """Score a foreign run (or a RunLog) against a setup's ground truth."""
    import sys

    # The library is imported here, not at the top: registering the verb must stay cheap
    # for every other command.
    from mrscore.adapters.ingest import IngestOptions
    from mrscore.adapters.trajectory_formats import TRAJECTORY_FORMATS, format_names
    from mrscore.scoring.foreign import parse_align, score_foreign, split_robot, summary_json

    if clock not in (None, "header", "record"):
        raise AdapterError(f"--clock = {clock!r}: use header or record")
    if trajectory_format != "auto" and trajectory_format not in TRAJECTORY_FORMATS:
        raise AdapterError(f"--format = {trajectory_format!r}: use {format_names()}")
    if pose_source not in (None, "ground_truth", "estimate"):
        raise AdapterError(f"--pose-source = {pose_source!r}: use ground_truth or estimate")
    options = IngestOptions(
        align=parse_align(align),
        clock=clock,  # type: ignore[arg-type]
        trajectory_format=trajectory_format,
        trajectory_source=pose_source,  # type: ignore[arg-type]
        allow_unsorted=allow_unsorted,
        kitti_rate_hz=kitti_rate_hz,
        progress=sys.stderr.isatty() if progress is None else progress,
    )
    with _warnings_as_lines():
        result = score_foreign(
            setup,
            maps=[split_robot(m) for m in map_ or []],
            trajectories=[split_robot(t) for t in trajectory or []],
            bags=list(bag or []),
            profile=profile,
            files_dir=folder,
            runlog_dir=runlog,
            options=options,
            out_dir=out,
            strict=strict,
        )
    if as_json:
        typer.echo(json.dumps(summary_json(result), indent=2, allow_nan=False))
    else:
        _print_table(result)
