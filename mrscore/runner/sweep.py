"""Run a setup or a sweep: plan the runs, execute them, keep every finished one, summarise.

:func:`run` is what ``mrscore run`` calls. It is safe to interrupt at any moment: each run is
written atomically when it finishes (see :mod:`mrscore.runner.store`), and resuming
(``RunOptions(resume=True)``) picks up where the interrupted invocation stopped without
redoing a finished run.

The parts live beside this module: :mod:`~mrscore.runner.options` (what a run can be told),
:mod:`~mrscore.runner.reference` (reference → setups → plan), :mod:`~mrscore.runner.resume`
(the folder's stored plan), :mod:`~mrscore.runner.execution` (executing the plan) and
:mod:`~mrscore.runner.display` (what is shown). Their names that were importable from here
still are.
"""

from __future__ import annotations

import contextlib
import dataclasses
import time
import warnings
from pathlib import Path
from typing import Any

from rich.console import Console

from mrscore.errors import MrscoreError, problem
from mrscore.runner.display import SweepDisplay, stdout_console
from mrscore.runner.execution import RESULTS_EVERY_S, SweepExecution
from mrscore.runner.executors import make_executor
from mrscore.runner.options import (
    LASER_BACKENDS,
    OPTION_NAMES,
    RunOptions,
    check_laser_backend,
)
from mrscore.runner.reference import (
    PlannedSweep,
    ResolvedReference,
    default_out_dir,
    plan_for,
    plan_sweep,
    resolve_reference,
)
from mrscore.runner.resume import (
    load_finished,
    merge_with_stored,
    plan_document,
    recorded_options,
)
from mrscore.runner.store import RunStore, write_error, write_json_atomic
from mrscore.runner.summary import RunSummary, print_summary
from mrscore.runner.task import Task, simulate_and_score

__all__ = [
    "LASER_BACKENDS",
    "RESULTS_EVERY_S",
    "RUN_PAGES_MAX_RUNS",
    "PlannedSweep",
    "ResolvedReference",
    "RunOptions",
    "RunSummary",
    "check_laser_backend",
    "default_out_dir",
    "plan_sweep",
    "resolve_reference",
    "run",
    "stdout_console",
]

#: The report links one page per run (final map, trajectories, coverage) up to this many runs;
#: beyond, rendering every run would take longer than the sweep is worth browsing run by run.
RUN_PAGES_MAX_RUNS = 24


def run(
    ref: str,
    options: RunOptions | None = None,
    *,
    task: Task | None = None,
    console: Console | None = None,
    **keywords: Any,
) -> RunSummary:
    """Run the setup or sweep ``ref`` and write its runs, results and summary into the
    output folder.

    Args:
        ref: a setup id, a sweep id, or the path of a setup or sweep file.
        options: how to run it (see :class:`~mrscore.runner.options.RunOptions`); default
            ``mrscore run``'s defaults. With at most :data:`RUN_PAGES_MAX_RUNS` runs the
            report also links a page per run.
        task: what runs one job (default: simulate with :func:`mrscore.sim.simulate`, then
            score); must be picklable for worker processes.
        console: where the summary table goes (default stdout).
        keywords: deprecated: the fields of :class:`RunOptions` one by one (``out_dir=``,
            ``runs=``, ...), as :func:`run` took them before ``options``; they override the
            fields of ``options``. Pass a ``RunOptions`` instead.

    Returns:
        What was done and the paths written.

    Raises:
        TypeError: a keyword that is not a field of :class:`RunOptions`.
        MrscoreError: unknown reference or algorithm, bad options or filters, an output
            folder already holding results without resuming, a resumed folder whose setups,
            seeds, filters or laser backend changed or whose plan changed without
            ``extend``, or an output folder that cannot be written (one line each; a full
            disk stops the sweep with a :class:`~mrscore.runner.store.ResumableError`, the
            finished runs kept).
    """
    started = time.perf_counter()
    options = _with_keywords(RunOptions() if options is None else options, keywords)
    options.check()
    out = stdout_console() if console is None else console
    planned = plan_for(ref, options)
    resolved, setup_hashes, plan = planned.resolved, planned.setup_hashes, planned.plan
    out_dir = (
        default_out_dir(resolved, planned.where) if options.out_dir is None else options.out_dir
    )
    store = RunStore(Path(out_dir).resolve())
    if store.root.exists() and not store.root.is_dir():
        raise MrscoreError(
            problem(store.root, None, None, "is a file, not a folder", "give --out a folder path")
        )
    if store.holds_results() and not options.resuming:
        raise MrscoreError(
            problem(
                store.root,
                None,
                None,
                "already holds the results of a sweep and is never overwritten",
                "add --resume to continue it, or give another --out folder",
            )
        )
    # Validate the executor options before anything is written.
    make_executor(options.executor, workers=options.workers, scheduler=options.scheduler)
    recorded = recorded_options(options, planned)
    try:
        with store.locked():
            if options.resuming:
                plan = merge_with_stored(store, plan, setup_hashes, recorded, extend=options.extend)
            store.prepare()
            cards = load_finished(store, plan) if options.resuming else {}
            write_json_atomic(
                store.plan_path, plan_document(resolved, setup_hashes, plan, recorded)
            )
            sweep = SweepExecution(
                store,
                resolved,
                plan,
                cards,
                options,
                task=simulate_and_score if task is None else task,
            )
            skipped = len(cards)
            if task is None and skipped < len(plan):
                # Said here, once, rather than by each pool worker that compiles.
                from mrscore.sim.kernels import announce_compilation

                announce_compilation()
            try:
                sweep.execute(SweepDisplay(options.progress))
            except BaseException:
                # Also on Ctrl-C or an error the tables hold every finished run; a second
                # failure there (the same full disk) must not hide the first one.
                with contextlib.suppress(OSError):
                    sweep.finish()
                raise
            rows = sweep.finish()
    except OSError as exc:
        # Writing the output folder failed (full disk, read-only or foreign folder): every
        # file is written atomically, so what is there is whole; say so in one line.
        raise write_error(exc, store.root) from None
    print_summary(rows, out)
    report_path = (
        _build_report(
            store.root, ref, run_pages=len(plan) <= RUN_PAGES_MAX_RUNS, figures=options.figures
        )
        if options.report
        else None
    )
    return RunSummary(
        out_dir=store.root,
        planned=len(plan),
        skipped=skipped,
        executed=sweep.executed,
        successes=sum(1 for c in sweep.cards.values() if c.status == "success"),
        failed=tuple(sorted(sweep.crashed)),
        attempts=sweep.attempts,
        rows=tuple(rows),
        plan_path=store.plan_path,
        results_path=store.results_path,
        summary_path=store.summary_path,
        report_path=report_path,
        wall_s=time.perf_counter() - started,
    )


def _with_keywords(options: RunOptions, keywords: dict[str, Any]) -> RunOptions:
    """``options`` with the fields given one by one (the deprecated keywords) replaced."""
    if not keywords:
        return options
    unknown = sorted(set(keywords) - OPTION_NAMES)
    if unknown:
        raise TypeError(f"run() got an unexpected keyword argument {unknown[0]!r}")
    warnings.warn(
        "run(ref, out_dir=..., runs=..., ...) is deprecated: pass the options as one "
        "RunOptions, run(ref, RunOptions(out_dir=..., runs=...))",
        DeprecationWarning,
        stacklevel=3,
    )
    return dataclasses.replace(options, **keywords)


def _build_report(
    results_dir: Path, reference: str, *, run_pages: bool, figures: bool = False
) -> Path | None:
    """Build the HTML report when the report module is installed (with a page per run when
    ``run_pages``, with figures when ``figures``); a failure is a note, not an error (the
    runs and tables are written already)."""
    try:
        from mrscore.report import build_report
    except ImportError:
        return None
    from mrscore.setups.registry import SetupDatabase

    path = Path(reference)
    # A sweep given as a file is not in the reference database: its folder is its registry.
    registry = SetupDatabase(path.resolve().parent) if path.is_file() else None
    try:
        return Path(
            build_report(results_dir, registry=registry, run_pages=run_pages, figures=figures)
        )
    except MrscoreError as exc:
        Console(stderr=True).print(f"report not built: {exc}", markup=False, highlight=False)
        return None
