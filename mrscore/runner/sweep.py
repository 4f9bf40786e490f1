"""Run a setup or a sweep: plan the runs, execute them, keep every finished one, summarise.

:func:`run` is what ``mrscore run`` calls. It is safe to interrupt at any moment: each run is
written atomically when it finishes (see :mod:`mrscore.runner.store`), and ``resume=True``
picks up where the interrupted invocation stopped without redoing a finished run.
"""

from __future__ import annotations

import contextlib
import dataclasses
import secrets
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from mrscore.errors import MrscoreError, problem
from mrscore.runner.executors import Executor, make_executor
from mrscore.runner.plan import (
    DEFAULT_EXPLORERS,
    DEFAULT_MERGERS,
    RunSpec,
    Where,
    build_plan,
    parse_where,
    safe_name,
    select_setups,
    where_text,
)
from mrscore.runner.results import crashed_scorecard, write_tables
from mrscore.runner.store import (
    FULL_ERRNOS,
    PLAN_VERSION,
    RunStore,
    read_json,
    write_error,
    write_json_atomic,
)
from mrscore.runner.summary import SummaryRow, print_summary
from mrscore.runner.task import Outcome, RunJob, Task, simulate_and_score
from mrscore.scoring.scorecard import ScoreCard
from mrscore.spec.setup import Setup

if TYPE_CHECKING:
    from mrscore.sim import LaserBackend

#: Rebuild results.parquet after a completed run at most this often (seconds); always at the end.
RESULTS_EVERY_S = 2.0

#: The report links one page per run (final map, trajectories, coverage) up to this many runs;
#: beyond, rendering every run would take longer than the sweep is worth browsing run by run.
RUN_PAGES_MAX_RUNS = 24

#: The simulator's laser backends (``mrscore.sim.simulate(laser_backend=...)``): one caster,
#: so that a setup and seed give one run (``mrscore.sim.options``).
LASER_BACKENDS: tuple[str, ...] = ("pybullet",)


@dataclass(frozen=True)
class ResolvedReference:
    """What a reference (setup id, sweep id or file) stands for.

    Attributes:
        reference: the reference as given.
        setups: the concrete setups, in sweep order.
        sweep_id: the sweep's id when the reference is a sweep.
        explorers, mergers: the sweep's ``algorithms`` lists, when it has them.
    """

    reference: str
    setups: list[Setup]
    sweep_id: str | None = None
    explorers: tuple[str, ...] | None = None
    mergers: tuple[str, ...] | None = None


def resolve_reference(ref: str) -> ResolvedReference:
    """Resolve ``ref``: a path to a setup or sweep file, else an id of the reference database.

    Raises:
        MrscoreError: no such file or id, or the file is not a valid setup or sweep.
    """
    path = Path(ref)
    looks_like_file = path.suffix.lower() in (".yaml", ".yml", ".json") or path.exists()
    if looks_like_file:
        if not path.is_file():
            raise MrscoreError(
                problem(
                    path,
                    None,
                    None,
                    "no such setup or sweep file",
                    "give a setup id, a sweep id, or the path of a setup or sweep file",
                )
            )
        from mrscore.spec.loader import load_setup_or_sweep
        from mrscore.spec.sweep import expand

        doc = load_setup_or_sweep(path)
        if isinstance(doc, Setup):
            setup = doc if doc.base_dir is not None else doc.with_base_dir(path.parent)
            return ResolvedReference(reference=ref, setups=[setup])
        return _from_sweep(ref, doc, expand(doc, path.parent))

    from mrscore.setups.registry import default_registry

    registry = default_registry()
    resolved = registry.resolve(ref)
    if isinstance(resolved, Setup):
        return ResolvedReference(reference=ref, setups=[resolved])
    return _from_sweep(ref, registry.sweep(ref), list(resolved))


def default_out_dir(resolved: ResolvedReference, where: Where | None = None) -> Path:
    """``mrscore-out/<id>``: the sweep's id, or the setup's, made file-system safe.

    With ``--where`` filters the name also holds them (``..__n-1..4__terrain-maze``), so that
    each subset of a sweep gets its own folder and resuming it finds that folder again.
    """
    if resolved.sweep_id is not None:
        name = resolved.sweep_id
    elif len(resolved.setups) == 1:
        name = resolved.setups[0].id
    else:
        name = resolved.reference
    for axis, terms in (where or {}).items():
        name += f"__{axis}-{'_'.join(terms)}"
    return Path("mrscore-out") / safe_name(name)


def _from_sweep(ref: str, sweep: Any, setups: list[Setup]) -> ResolvedReference:
    algorithms = getattr(sweep, "algorithms", None)
    explorers = getattr(algorithms, "explorers", None) if algorithms is not None else None
    mergers = getattr(algorithms, "mergers", None) if algorithms is not None else None
    return ResolvedReference(
        reference=ref,
        setups=setups,
        sweep_id=str(sweep.id),
        explorers=tuple(explorers) if explorers else None,
        mergers=tuple(mergers) if mergers else None,
    )


def _known_algorithms() -> tuple[list[str] | None, list[str] | None]:
    try:
        from mrscore.sim import explorers, mergers
    except ImportError:
        return None, None
    return list(explorers()), list(mergers())


def _setup_hash(setup: Setup) -> str:
    from mrscore.spec.hashing import setup_hash

    return setup_hash(setup)


def check_laser_backend(laser_backend: str) -> None:
    """Refuse a laser backend that the simulator does not have.

    Raises:
        MrscoreError: ``laser_backend`` is not one of :data:`LASER_BACKENDS`.
    """
    if laser_backend == "compiled":
        raise MrscoreError(
            problem(
                None,
                "--laser",
                laser_backend,
                "the compiled caster is a test oracle, not a caster of runs: one setup and seed "
                "give one run, cast with pybullet's ray tests",
                "use --laser pybullet or leave the option out",
            )
        )
    if laser_backend not in LASER_BACKENDS:
        raise MrscoreError(
            problem(
                None,
                "--laser",
                laser_backend,
                "unknown laser backend",
                f"use one of {', '.join(LASER_BACKENDS)}",
            )
        )


@dataclass(frozen=True)
class PlannedSweep:
    """The runs an invocation asks for, before anything runs.

    Attributes:
        resolved: the reference, its setups narrowed to those the ``where`` filters select.
        setup_hashes: setup id → ``setup_hash`` of each selected setup.
        plan: the run matrix over the selected setups.
        where: the parsed ``--where`` filters (empty: every setup).
        explorers, mergers: the algorithm names the plan uses.
    """

    resolved: ResolvedReference
    setup_hashes: dict[str, str]
    plan: list[RunSpec]
    where: Where
    explorers: list[str]
    mergers: list[str]


def plan_sweep(
    ref: str,
    *,
    explorers: Sequence[str] | None = None,
    mergers: Sequence[str] | None = None,
    runs: int | None = None,
    seed: int | None = None,
    where: Sequence[str] | None = None,
) -> PlannedSweep:
    """Resolve ``ref``, keep the setups that the ``where`` filters select, and plan the runs.

    Nothing is written. The arguments are those of :func:`run`; ``where`` holds
    ``AXIS=VALUES`` texts (see :func:`mrscore.runner.plan.parse_where`).

    Raises:
        MrscoreError: unknown reference or algorithm, a bad or empty filter, bad options.
    """
    filters = parse_where(where or ())
    resolved = resolve_reference(ref)
    resolved = dataclasses.replace(resolved, setups=select_setups(resolved.setups, filters))
    known_explorers, known_mergers = _known_algorithms()
    explorer_names = list(explorers or resolved.explorers or DEFAULT_EXPLORERS)
    merger_names = list(mergers or resolved.mergers or DEFAULT_MERGERS)
    setup_hashes = {s.id: _setup_hash(s) for s in resolved.setups}
    plan = build_plan(
        resolved.setups,
        [setup_hashes[s.id] for s in resolved.setups],
        explorers=explorer_names,
        mergers=merger_names,
        runs=runs,
        seed=seed,
        known_explorers=known_explorers,
        known_mergers=known_mergers,
    )
    return PlannedSweep(
        resolved=resolved,
        setup_hashes=setup_hashes,
        plan=plan,
        where=filters,
        explorers=explorer_names,
        mergers=merger_names,
    )


@dataclass(frozen=True)
class RunSummary:
    """What :func:`run` did.

    Attributes:
        out_dir: the output folder.
        planned: runs in the plan.
        skipped: runs already finished on disk (resume), not run again.
        executed: runs finished by this invocation.
        successes: finished runs (all of the plan) whose status is success.
        failed: ids of runs whose every attempt raised (recorded in their error.json).
        attempts: attempts made by this invocation (retries included).
        rows: the summary table, one row per setup × algorithm.
        plan_path, results_path, summary_path: the files written.
        report_path: the HTML report, when the report module is installed.
        wall_s: wall-clock seconds of the invocation.
    """

    out_dir: Path
    planned: int
    skipped: int
    executed: int
    successes: int
    failed: tuple[str, ...]
    attempts: int
    rows: tuple[SummaryRow, ...]
    plan_path: Path
    results_path: Path
    summary_path: Path
    report_path: Path | None = None
    wall_s: float = 0.0


def _plan_document(
    resolved: ResolvedReference,
    hashes: dict[str, str],
    plan: Sequence[RunSpec],
    options: dict[str, Any],
) -> dict[str, Any]:
    return {
        "kind": "run_plan",
        "plan_version": PLAN_VERSION,
        "reference": resolved.reference,
        "sweep_id": resolved.sweep_id,
        "options": options,
        "setups": [
            {"id": s.id, "hash": hashes[s.id], "labels": dict(s.labels)} for s in resolved.setups
        ],
        "runs": [spec.to_json() for spec in plan],
    }


def _merge_with_stored(
    store: RunStore,
    plan: list[RunSpec],
    hashes: dict[str, str],
    options: dict[str, Any],
    *,
    extend: bool = False,
) -> list[RunSpec]:
    """The stored plan's runs followed by the new ones; refuses a changed setup, seed,
    ``--where`` subset or laser backend, and without ``extend`` any other plan (more or
    fewer runs per setup, other explorers or mergers)."""
    if not store.plan_path.is_file():
        return plan
    doc = read_json(store.plan_path)
    fix = "run it into a new --out folder"
    try:
        stored_setups = {str(s["id"]): str(s["hash"]) for s in doc["setups"]}
        stored_runs = [RunSpec.from_json(r) for r in doc["runs"]]
        stored_options = doc.get("options") or {}
        # Plans written before these options existed ran every setup with pybullet beams.
        stored_where = {
            str(k): tuple(str(t) for t in v) for k, v in (stored_options.get("where") or {}).items()
        }
        stored_laser = str(stored_options.get("laser_backend") or LASER_BACKENDS[0])
    except (AttributeError, KeyError, TypeError, ValueError):
        raise MrscoreError(
            problem(store.plan_path, None, None, "is not a plan written by mrscore run", fix)
        ) from None
    where = {str(k): tuple(v) for k, v in options["where"].items()}
    laser = str(options["laser_backend"])
    if stored_where != where:
        raise MrscoreError(
            problem(
                store.plan_path,
                "options.where",
                where_text(stored_where) or "(none)",
                "these runs were made for this subset of setups, now "
                + (where_text(where) or "(none)"),
                f"resume with the same --where, or {fix}",
            )
        )
    if stored_laser == "compiled":
        raise MrscoreError(
            problem(
                store.plan_path,
                "options.laser_backend",
                stored_laser,
                "these runs were cast with the compiled laser, which no run uses any more (it "
                "gave other runs than pybullet's for the same seeds)",
                f"results of two casters must not mix; {fix}",
            )
        )
    if stored_laser != laser:
        raise MrscoreError(
            problem(
                store.plan_path,
                "options.laser_backend",
                stored_laser,
                f"these runs were simulated with this laser backend, now {laser}",
                f"results of two backends must not mix; resume with --laser {stored_laser}, "
                f"or {fix}",
            )
        )
    for setup_id, stored_hash in stored_setups.items():
        if setup_id not in hashes:
            raise MrscoreError(
                problem(
                    store.plan_path,
                    "setups",
                    setup_id,
                    "this folder holds runs of a setup that the reference does not contain",
                    f"resume with the reference it was started with, or {fix}",
                )
            )
        if hashes[setup_id] != stored_hash:
            raise MrscoreError(
                problem(
                    store.plan_path,
                    f"setup {setup_id} hash",
                    stored_hash[:12],
                    f"the setup changed since these runs were made (now {hashes[setup_id][:12]})",
                    f"results of different setups must not mix; {fix}",
                )
            )
    if not extend and {s.run_id for s in stored_runs} != {s.run_id for s in plan}:
        raise MrscoreError(_plan_changed(store.plan_path, stored_runs, plan))
    merged = {spec.run_id: spec for spec in stored_runs}
    for spec in plan:
        old = merged.get(spec.run_id)
        if old is not None and old.seed != spec.seed:
            raise MrscoreError(
                problem(
                    store.plan_path,
                    f"run {spec.run_id} seed",
                    old.seed,
                    f"was planned with this seed, now {spec.seed}",
                    f"resume with the same --seed, or {fix}",
                )
            )
        merged.setdefault(spec.run_id, spec)
    return list(merged.values())


def _plan_changed(plan_path: Path, stored: Sequence[RunSpec], now: Sequence[RunSpec]) -> str:
    """Why the plan of a resumed invocation is not the folder's, as a one-line message."""
    grow = "add --extend to add them to the folder's plan (finished runs are kept)"
    for field, flag in (("explorer", "--explorer"), ("merger", "--merger")):
        before = list(dict.fromkeys(getattr(s, field) for s in stored))
        after = list(dict.fromkeys(getattr(s, field) for s in now))
        if set(before) != set(after):
            same = " ".join(f"{flag} {name}" for name in before)
            return problem(
                plan_path,
                f"{field}s",
                ", ".join(before),
                f"these runs were planned for these {field}s, now {', '.join(after)}",
                f"resume with {same}, or {grow}",
            )

    def counts(specs: Sequence[RunSpec]) -> list[int]:
        """The distinct numbers of runs per setup and algorithm (one unless setups differ)."""
        per: dict[tuple[str, str, str], int] = {}
        for s in specs:
            key = (s.setup_id, s.explorer, s.merger)
            per[key] = per.get(key, 0) + 1
        return sorted(set(per.values()))

    before_n, after_n = counts(stored), counts(now)
    if before_n != after_n:
        same = f"with --runs {before_n[0]}" if len(before_n) == 1 else "without --runs"
        before_text = "/".join(map(str, before_n))
        after_text = "/".join(map(str, after_n))
        more = (
            f"add --extend to grow the folder's plan to {after_text} runs "
            "(finished runs are kept)"
        )
        return problem(
            plan_path,
            "runs per setup and algorithm",
            before_n[0] if len(before_n) == 1 else before_text,
            f"these runs were planned with {before_text} runs of each setup and algorithm, "
            f"now {after_text}",
            f"resume {same}, or {more}"
            if max(after_n) > max(before_n)
            else f"resume {same} (a folder's plan never shrinks), or run into a new --out folder",
        )
    new = sorted({s.run_id for s in now} - {s.run_id for s in stored})
    gone = sorted({s.run_id for s in stored} - {s.run_id for s in now})
    first = new[0] if new else gone[0]
    return problem(
        plan_path,
        "runs",
        len(stored),
        f"this folder's plan has {len(stored)} runs, this one {len(now)} "
        f"({first} {'is new' if new else 'is missing'})",
        f"resume with the options it was started with, or {grow}",
    )


def _load_finished(store: RunStore, plan: Sequence[RunSpec]) -> dict[str, ScoreCard]:
    from mrscore.scoring.score import read_scorecard

    cards: dict[str, ScoreCard] = {}
    for spec in plan:
        path = store.scorecard_path(spec.run_id)
        if not path.is_file():
            continue
        card = read_scorecard(path)
        if card.setup_hash != spec.setup_hash:
            raise MrscoreError(
                problem(
                    path,
                    "setup_hash",
                    card.setup_hash[:12],
                    f"this run was scored against another version of {spec.setup_id} "
                    f"(now {spec.setup_hash[:12]})",
                    "run it into a new --out folder",
                )
            )
        cards[spec.run_id] = card
    return cards


class _Display:
    """The progress bar over runs, plus one line for the run executing in this process."""

    def __init__(self, enabled: bool, total: int, done: int, console: Console) -> None:
        self.enabled = enabled
        self._progress = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[status]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=console,
            disable=not enabled,
            transient=False,
        )
        self._runs: TaskID = self._progress.add_task("runs", total=total, completed=done, status="")
        self._current: TaskID | None = None
        self._current_id: str | None = None
        self._last_fraction = -1.0

    def __enter__(self) -> _Display:
        self._progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._progress.stop()

    def runs_done(self, done: int, successes: int, failed: int, retrying: int) -> None:
        status = f"{successes} ok, {failed} failed" + (f", {retrying} retrying" if retrying else "")
        self._progress.update(self._runs, completed=done, status=status)

    def run_progress(self, run_id: str, fraction: float) -> None:
        """Simulated fraction of the run executing in this process (throttled)."""
        if not self.enabled:
            return
        current = self._current
        if current is None or run_id != self._current_id:
            if current is not None:
                self._progress.remove_task(current)
            current = self._progress.add_task(f"  {run_id}", total=1.0, status="sim time")
            self._current = current
            self._current_id = run_id
            self._last_fraction = -1.0
        if fraction - self._last_fraction >= 0.01 or fraction >= 1.0:
            self._last_fraction = fraction
            self._progress.update(current, completed=min(max(fraction, 0.0), 1.0))

    def run_finished(self) -> None:
        if self._current is not None:
            self._progress.remove_task(self._current)
            self._current = None
            self._current_id = None


def run(
    ref: str,
    *,
    out_dir: Path | None = None,
    explorers: Sequence[str] | None = None,
    mergers: Sequence[str] | None = None,
    runs: int | None = None,
    seed: int | None = None,
    executor: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    retries: int = 2,
    progress: bool = True,
    task: Task | None = None,
    max_wall_s: float | None = None,
    report: bool = True,
    console: Console | None = None,
    where: Sequence[str] | None = None,
    laser_backend: str = "pybullet",
    extend: bool = False,
) -> RunSummary:
    """Run the setup or sweep ``ref`` and write its runs, results and summary into ``out_dir``.

    Args:
        ref: a setup id, a sweep id, or the path of a setup or sweep file.
        out_dir: the output folder (layout in :mod:`mrscore.runner.store`); default
            ``mrscore-out/<sanitised id>`` (see :func:`default_out_dir`).
        explorers, mergers: algorithm names; default the sweep's ``algorithms``, else the
            paper's (nearest_frontier, greedy).
        runs: runs per setup and algorithm (default: each setup's ``protocol.runs``).
        seed: base seed; run ``i`` gets ``seed + i`` (default: the setup's protocol seeds).
        executor: ``local`` (process pool; in this process with one worker) or ``dask``.
        workers: parallel runs (default: one per CPU).
        scheduler: address of a Dask scheduler (``dask`` only; default a local cluster).
        resume: continue the sweep already in ``out_dir``: finished runs are kept as they
            are, the others run. The plan must be the one the folder was started with (same
            runs per setup, explorers and mergers) unless ``extend``.
        extend: like ``resume``, and the plan may grow: more runs, more explorers or mergers
            are added to the folder's plan (whose runs all stay in it).
        retries: how many times a run that raised is tried again (so at most
            ``retries + 1`` attempts per invocation).
        progress: show a progress bar on stderr.
        task: what runs one job (default: simulate with :func:`mrscore.sim.simulate`, then
            score); must be picklable for worker processes.
        max_wall_s: wall-clock budget per simulation in seconds (default unbounded).
        report: build the HTML report at the end when the report module is available; with
            at most :data:`RUN_PAGES_MAX_RUNS` runs it also links a page per run.
        console: where the summary table goes (default stdout).
        where: ``AXIS=VALUES`` filters on the setups' labels (see
            :func:`mrscore.runner.plan.parse_where`); only the selected setups run. Recorded
            in ``plan.json``; a resume must give the same filters.
        laser_backend: ``"pybullet"`` (the one caster; ``"compiled"`` is refused), passed to
            :func:`mrscore.sim.simulate`; recorded in ``plan.json`` (a resume must use the
            same) and by the simulator in every RunLog.

    Returns:
        What was done and the paths written.

    Raises:
        MrscoreError: unknown reference or algorithm, bad options or filters, ``out_dir``
            already holding results without ``resume``, a resumed folder whose setups,
            seeds, filters or laser backend changed or whose plan changed without
            ``extend``, or an output folder that cannot be written (one line each; a full
            disk stops the sweep with a :class:`~mrscore.runner.store.ResumableError`, the
            finished runs kept).
    """
    started = time.perf_counter()
    if retries < 0:
        raise MrscoreError(
            problem(None, "--retries", retries, "must be 0 or more", "give --retries 0 or more")
        )
    check_laser_backend(laser_backend)
    resume = resume or extend
    out = stdout_console() if console is None else console
    planned = plan_sweep(
        ref, explorers=explorers, mergers=mergers, runs=runs, seed=seed, where=where
    )
    resolved, setup_hashes, plan = planned.resolved, planned.setup_hashes, planned.plan
    store = RunStore(
        Path(default_out_dir(resolved, planned.where) if out_dir is None else out_dir).resolve()
    )
    if store.root.exists() and not store.root.is_dir():
        raise MrscoreError(
            problem(store.root, None, None, "is a file, not a folder", "give --out a folder path")
        )
    if store.holds_results() and not resume:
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
    make_executor(executor, workers=workers, scheduler=scheduler)
    options: dict[str, Any] = {
        "explorers": planned.explorers,
        "mergers": planned.mergers,
        "runs": runs,
        "seed": seed,
        "executor": executor,
        "workers": workers,
        "scheduler": scheduler,
        "retries": retries,
        "max_wall_s": max_wall_s,
        "where": {axis: list(terms) for axis, terms in planned.where.items()},
        "laser_backend": laser_backend,
    }
    try:
        with store.locked():
            if resume:
                plan = _merge_with_stored(store, plan, setup_hashes, options, extend=extend)
            store.prepare()
            cards = _load_finished(store, plan) if resume else {}
            write_json_atomic(
                store.plan_path, _plan_document(resolved, setup_hashes, plan, options)
            )
            sweep = _Sweep(
                store,
                resolved,
                plan,
                cards,
                task=simulate_and_score if task is None else task,
                retries=retries,
                max_wall_s=max_wall_s,
                laser_backend=cast("LaserBackend", laser_backend),
            )
            skipped = len(cards)
            try:
                sweep.execute(executor, workers, scheduler, progress)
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
        _build_report(store.root, ref, run_pages=len(plan) <= RUN_PAGES_MAX_RUNS)
        if report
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


class _Sweep:
    """The execution of one plan: submits the unfinished runs, keeps each finished one,
    retries failed attempts, and rebuilds the tables."""

    def __init__(
        self,
        store: RunStore,
        resolved: ResolvedReference,
        plan: list[RunSpec],
        cards: dict[str, ScoreCard],
        *,
        task: Task,
        retries: int,
        max_wall_s: float | None,
        laser_backend: LaserBackend = "pybullet",
    ) -> None:
        self.store = store
        self.resolved = resolved
        self.plan = plan
        self.cards = cards
        self.crashed: dict[str, ScoreCard] = {}
        self.task = task
        self.retries = retries
        self.max_wall_s = max_wall_s
        self.laser_backend: LaserBackend = laser_backend
        self.setups = {s.id: s for s in resolved.setups}
        self.token = secrets.token_hex(3)
        self.attempts = 0
        self.executed = 0
        self._retrying: set[str] = set()

    def _job(self, spec: RunSpec, attempt: int) -> RunJob:
        return RunJob(
            spec=spec,
            setup=self.setups[spec.setup_id],
            staging_dir=self.store.staging_dir(spec.run_id, attempt, self.token),
            attempt=attempt,
            max_wall_s=self.max_wall_s,
            laser_backend=self.laser_backend,
        )

    def rebuild(self) -> list[SummaryRow]:
        """Rewrite results.parquet and summary.csv from the runs finished so far."""
        return write_tables(
            self.store,
            self.plan,
            self.setups,
            {**self.crashed, **self.cards},
            sweep_id=self.resolved.sweep_id,
        )

    def execute(
        self, executor: str, workers: int | None, scheduler: str | None, progress: bool
    ) -> None:
        """Run every unfinished run of the plan (and the retries of those that fail)."""
        todo = [spec for spec in self.plan if spec.run_id not in self.cards]
        err = Console(stderr=True)
        if progress and len(todo) < len(self.plan):
            err.print(
                f"resuming: {len(self.plan) - len(todo)} of {len(self.plan)} runs already "
                f"finished, {len(todo)} to run"
            )
        if not todo:
            return
        display = _Display(progress, len(self.plan), len(self.plan) - len(todo), err)
        pool = make_executor(
            executor, workers=workers, scheduler=scheduler, progress=display.run_progress
        )
        last_write = time.perf_counter()
        with display, pool:
            if progress:
                err.print(f"running {len(todo)} runs {pool.describe()}")
            for spec in todo:
                pool.submit(self.task, self._job(spec, 1))
                self.attempts += 1
            for outcome in pool.as_completed():
                display.run_finished()
                self._take(outcome, pool)
                display.runs_done(
                    len(self.cards) + len(self.crashed),
                    sum(1 for c in self.cards.values() if c.status == "success"),
                    len(self.crashed),
                    len(self._retrying),
                )
                if time.perf_counter() - last_write >= RESULTS_EVERY_S:
                    self.rebuild()
                    last_write = time.perf_counter()

    def _take(self, outcome: Outcome, pool: Executor) -> None:
        spec = outcome.job.spec
        self._retrying.discard(spec.run_id)
        if outcome.card is not None:
            _finish(self.store, outcome)
            self.cards[spec.run_id] = outcome.card
            self.executed += 1
            return
        error = outcome.error
        if error is not None and error.errno in FULL_ERRNOS:
            # Not the run's fault and no retry can succeed: stop; a resume runs it again.
            self.store.discard(outcome.job.staging_dir)
            raise OSError(error.errno, error.message)
        _record(self.store, outcome)
        if outcome.job.attempt <= self.retries:
            self._retrying.add(spec.run_id)
            pool.submit(self.task, self._job(spec, outcome.job.attempt + 1))
            self.attempts += 1
        else:
            self.crashed[spec.run_id] = crashed_scorecard(
                spec, self.store.failures(spec.run_id), self.setups[spec.setup_id]
            )

    def finish(self) -> list[SummaryRow]:
        """Count runs that crashed in an earlier invocation and were not retried, then
        rebuild the tables one last time."""
        for spec in self.plan:
            if spec.run_id not in self.cards and spec.run_id not in self.crashed:
                failures = self.store.failures(spec.run_id)
                if failures:
                    self.crashed[spec.run_id] = crashed_scorecard(
                        spec, failures, self.setups[spec.setup_id]
                    )
        return self.rebuild()


def stdout_console() -> Console:
    """stdout; wide when it is a file or a pipe, so the summary table is not squeezed."""
    console = Console()
    return console if console.is_terminal else Console(width=160)


def _finish(store: RunStore, outcome: Outcome) -> None:
    """Move the run into place and write its scorecard: the run is finished after this."""
    from mrscore.scoring.score import write_scorecard

    assert outcome.card is not None
    job = outcome.job
    final = store.install(job.spec.run_id, job.staging_dir)
    write_scorecard(outcome.card, final / "scorecard.json")


def _record(store: RunStore, outcome: Outcome) -> None:
    """Keep the failed attempt's error; drop whatever it staged."""
    assert outcome.error is not None
    job = outcome.job
    store.discard(job.staging_dir)
    store.record_failure(
        job.spec.run_id,
        job.spec.to_json(),
        {
            "attempt": job.attempt,
            "type": outcome.error.type,
            "message": outcome.error.message,
            "traceback": outcome.error.traceback,
            "wall_s": round(outcome.wall_s, 3),
            "finished_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        },
    )


def _build_report(results_dir: Path, reference: str, *, run_pages: bool) -> Path | None:
    """Build the HTML report when the report module is installed (with a page per run when
    ``run_pages``); a failure is a note, not an error (the runs and tables are written
    already)."""
    try:
        from mrscore.report import build_report
    except ImportError:
        return None
    from mrscore.setups.registry import Registry

    path = Path(reference)
    # A sweep given as a file is not in the reference database: its folder is its registry.
    registry = Registry(path.resolve().parent) if path.is_file() else None
    try:
        return Path(build_report(results_dir, registry=registry, run_pages=run_pages))
    except MrscoreError as exc:
        Console(stderr=True).print(f"report not built: {exc}", markup=False, highlight=False)
        return None
