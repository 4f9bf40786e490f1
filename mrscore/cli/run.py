"""``mrscore run``: run a setup or a sweep with the reference simulator and score every run."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Annotated

import typer

from mrscore.cli.app import app
from mrscore.runner.display import print_outcome, print_plan, stdout_console
from mrscore.runner.options import (
    DEFAULT_EXECUTOR,
    DEFAULT_RETRIES,
    LASER_BACKENDS,
    RunOptions,
    check_laser_backend,
)
from mrscore.runner.reference import plan_for
from mrscore.runner.store import ResumableError
from mrscore.runner.sweep import run as run_sweep

#: The flag of each field of RunOptions that ``continue_command`` repeats, in its order;
#: ``progress`` and ``report`` are the opposites of their flags.
CONTINUE_FLAGS: tuple[tuple[str, str], ...] = (
    ("explorers", "--explorer"),
    ("mergers", "--merger"),
    ("runs", "--runs"),
    ("seed", "--seed"),
    ("where", "--where"),
    ("laser_backend", "--laser"),
    ("executor", "--executor"),
    ("workers", "--workers"),
    ("scheduler", "--scheduler"),
    ("retries", "--retries"),
    ("max_wall_s", "--max-wall-s"),
    ("out_dir", "--out"),
    ("report", "--no-report"),
    ("figures", "--figures"),
    ("progress", "--no-progress"),
    ("extend", "--extend"),
)


def continue_command(setup_or_sweep: str, options: RunOptions) -> str:
    """The ``mrscore run`` command that continues an invocation: its reference and every
    option it was given (those at their defaults left out), then ``--resume`` (unless it
    has ``--extend``, which resumes too)."""
    defaults = RunOptions()
    words = ["mrscore", "run", setup_or_sweep]
    for field, flag in CONTINUE_FLAGS:
        value = getattr(options, field)
        if value == getattr(defaults, field):
            continue
        if isinstance(value, bool):  # a flag: given, or its opposite given
            words.append(flag)
            continue
        for item in value if isinstance(value, tuple) else (value,):
            words += [flag, str(item)]
    if not options.extend:  # --extend resumes too
        words.append("--resume")
    return shlex.join(words)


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
    ] = DEFAULT_EXECUTOR,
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
    ] = DEFAULT_RETRIES,
    max_wall_s: Annotated[
        float | None,
        typer.Option("--max-wall-s", help="Wall-clock budget per run in seconds."),
    ] = None,
    no_report: Annotated[
        bool, typer.Option("--no-report", help="Do not build the HTML report at the end.")
    ] = False,
    figures: Annotated[
        bool,
        typer.Option(
            "--figures",
            help="Draw the report's figures (a few seconds); without, the report holds the "
            "tables and `mrscore report OUT` draws them.",
        ),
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
    options = RunOptions(
        out_dir=out,
        explorers=tuple(explorer or ()),
        mergers=tuple(merger or ()),
        runs=runs,
        seed=seed,
        where=tuple(where or ()),
        resume=resume,
        extend=extend,
        executor=executor,
        workers=workers,
        scheduler=scheduler,
        retries=retries,
        max_wall_s=max_wall_s,
        laser_backend=laser,
        progress=not no_progress,
        report=not no_report,
        figures=figures,
    )
    if list_plan:
        check_laser_backend(options.laser_backend)
        print_plan(plan_for(setup_or_sweep, options), options.laser_backend, console)
        return
    again = continue_command(setup_or_sweep, options)
    try:
        summary = run_sweep(setup_or_sweep, options, console=console)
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
    print_outcome(summary, console)
    if summary.failed:
        raise typer.Exit(code=1)
