"""``mrscore run``: run a setup or a sweep with the reference simulator and score every run."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from mrscore.cli.app import app
from mrscore.runner.plan import where_text
from mrscore.runner.store import ResumableError
from mrscore.runner.sweep import (
    LASER_BACKENDS,
    PlannedSweep,
    check_laser_backend,
    plan_sweep,
    stdout_console,
)
from mrscore.runner.sweep import run as run_sweep


def continue_command(setup_or_sweep: str, options: dict[str, object]) -> str:
    """The ``mrscore run`` command that continues an invocation: its reference and every
    option it was given (those at their defaults left out), then ``--resume`` (unless it
    has ``--extend``, which resumes too).

    ``options`` maps each option flag to its value: a list for a repeatable option, a bool
    for a flag, ``None`` when not given.
    """
    words = ["mrscore", "run", setup_or_sweep]
    for flag, value in options.items():
        if value is None or value is False:
            continue
        if value is True:
            words.append(flag)
            continue
        for item in value if isinstance(value, list) else [value]:
            words += [flag, str(item)]
    if "--extend" not in words:  # --extend resumes too
        words.append("--resume")
    return shlex.join(words)


def _print_plan(planned: PlannedSweep, laser_backend: str, console: Console) -> None:
    """The plan as a table: one row per run, in the order the runs are submitted."""
    table = Table(title=f"plan of {planned.resolved.reference}", title_justify="left")
    for column in ("run id", "setup", "explorer", "merger", "run", "seed"):
        table.add_column(column, justify="right" if column in ("run", "seed") else "left")
    for spec in planned.plan:
        table.add_row(
            spec.run_id,
            spec.setup_id,
            spec.explorer,
            spec.merger,
            str(spec.run_index),
            str(spec.seed),
        )
    console.print(table)
    subset = f" ({where_text(planned.where)})" if planned.where else ""
    console.print(
        f"{len(planned.plan)} runs of {len(planned.resolved.setups)} setups{subset} with the "
        f"{laser_backend} laser; nothing was run"
    )


@app.command(
    "run",
    help=(
        "Run SETUP_OR_SWEEP with the reference simulator, score every run, and write the runs, "
        "results.parquet, summary.csv and a summary table. Exit code 0 when every run "
        "finished (successful or not), 1 when some run crashed on every attempt (everything "
        "else is written) or when the output folder cannot be written (full disk, no "
        "permission), 130 when interrupted (finished runs are kept; continue with --resume)."
    ),
)
def run_command(
    setup_or_sweep: Annotated[
        str,
        typer.Argument(
            metavar="SETUP_OR_SWEEP",
            help="A setup id, a sweep id (see `mrscore setups list`) or a setup/sweep file.",
        ),
    ],
    explorer: Annotated[
        list[str] | None,
        typer.Option("--explorer", help="Explorer to run (repeatable); default the sweep's."),
    ] = None,
    merger: Annotated[
        list[str] | None,
        typer.Option("--merger", help="Map merger to run (repeatable); default the sweep's."),
    ] = None,
    runs: Annotated[
        int | None,
        typer.Option("--runs", help="Runs per setup and algorithm; default protocol.runs."),
    ] = None,
    seed: Annotated[
        int | None,
        typer.Option("--seed", help="Base seed: run i uses SEED + i; default protocol seeds."),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option("--out", help="Output folder; default mrscore-out/<id>."),
    ] = None,
    executor: Annotated[
        str,
        typer.Option("--executor", help="Where runs execute: local (process pool) or dask."),
    ] = "local",
    workers: Annotated[
        int | None,
        typer.Option("--workers", help="Runs at the same time; default one per CPU."),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler", help="Dask scheduler address (tcp://host:8786); default a local cluster."
        ),
    ] = None,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume",
            help="Continue the sweep in --out (or start it if the folder does not exist yet); "
            "finished runs are kept. The plan (runs, explorers, mergers) must be the one the "
            "folder was started with; see --extend.",
        ),
    ] = False,
    extend: Annotated[
        bool,
        typer.Option(
            "--extend",
            help="Like --resume, and add runs to the folder's plan: a larger --runs, more "
            "explorers or mergers. Finished runs are kept.",
        ),
    ] = False,
    where: Annotated[
        list[str] | None,
        typer.Option(
            "--where",
            metavar="AXIS=VALUES",
            help="Run only the setups whose label AXIS has one of VALUES: a comma list of "
            "names and inclusive ranges, e.g. n=1..4 or terrain=maze,office (repeatable; "
            "every filter must hold).",
        ),
    ] = None,
    laser: Annotated[
        str,
        typer.Option(
            "--laser",
            help=f"How the simulator casts laser beams: {', '.join(LASER_BACKENDS)} (one caster, "
            "so that a setup and seed give one run; 'compiled' is a test oracle and refused).",
        ),
    ] = LASER_BACKENDS[0],
    list_plan: Annotated[
        bool,
        typer.Option(
            "--list", help="Print the plan (runs, setups, algorithms, seeds); run nothing."
        ),
    ] = False,
    retries: Annotated[
        int,
        typer.Option("--retries", help="Retries of a run that crashed (bounded)."),
    ] = 2,
    max_wall_s: Annotated[
        float | None,
        typer.Option("--max-wall-s", help="Wall-clock budget per run in seconds."),
    ] = None,
    no_report: Annotated[
        bool, typer.Option("--no-report", help="Do not build the HTML report at the end.")
    ] = False,
    no_progress: Annotated[
        bool, typer.Option("--no-progress", help="Do not show the progress bar.")
    ] = False,
) -> None:
    """Run SETUP_OR_SWEEP, write every run, results.parquet, summary.csv, and print a summary.

    Exit code 0 when every run finished (successful or not), 1 when some run crashed on every
    attempt (everything else is written), 130 when interrupted (finished runs are kept).
    """
    console = stdout_console()
    if list_plan:
        check_laser_backend(laser)
        planned = plan_sweep(
            setup_or_sweep,
            explorers=explorer or None,
            mergers=merger or None,
            runs=runs,
            seed=seed,
            where=where or None,
        )
        _print_plan(planned, laser, console)
        return
    again = continue_command(
        setup_or_sweep,
        {
            "--explorer": explorer or None,
            "--merger": merger or None,
            "--runs": runs,
            "--seed": seed,
            "--where": where or None,
            "--laser": laser if laser != LASER_BACKENDS[0] else None,
            "--executor": executor if executor != "local" else None,
            "--workers": workers,
            "--scheduler": scheduler,
            "--retries": retries if retries != 2 else None,
            "--max-wall-s": max_wall_s,
            "--out": out,
            "--no-report": no_report,
            "--no-progress": no_progress,
            "--extend": extend,
        },
    )
    try:
        summary = run_sweep(
            setup_or_sweep,
            out_dir=out,
            explorers=explorer or None,
            mergers=merger or None,
            runs=runs,
            seed=seed,
            executor=executor,
            workers=workers,
            scheduler=scheduler,
            resume=resume,
            extend=extend,
            retries=retries,
            progress=not no_progress,
            report=not no_report,
            max_wall_s=max_wall_s,
            console=console,
            where=where or None,
            laser_backend=laser,
        )
    except KeyboardInterrupt:
        # Finished runs are on disk already; say how to continue instead of a traceback.
        print(
            f"mrscore: interrupted; finished runs are kept, continue with: {again}",
            file=sys.stderr,
        )
        raise typer.Exit(code=130) from None
    except ResumableError as exc:
        print(
            f"mrscore: error: {exc.head}; {exc.fix}, then continue with: {again}",
            file=sys.stderr,
        )
        raise typer.Exit(code=1) from None
    console.print(
        f"{summary.planned} runs: {summary.skipped} already done, {summary.executed} run now, "
        f"{summary.successes} successful, {len(summary.failed)} crashed "
        f"({summary.wall_s:.1f} s)"
    )
    for run_id in summary.failed:
        console.print(
            f"  crashed: {run_id} (see {summary.out_dir / 'runs' / run_id / 'error.json'})"
        )
    console.print(f"runs:    {summary.out_dir / 'runs'}")
    console.print(f"results: {summary.results_path}")
    console.print(f"summary: {summary.summary_path}")
    console.print(f"plan:    {summary.plan_path}")
    if summary.report_path is not None:
        console.print(f"report:  {summary.report_path}")
    if summary.failed:
        raise typer.Exit(code=1)
