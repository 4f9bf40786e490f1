"""``build_report``: a self-contained ``report.html`` for one run, a sweep or a results table."""

from __future__ import annotations

import errno
import os
import re
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from mrscore import __version__
from mrscore._atomic import atomic_write_text
from mrscore.errors import MrscoreError, ReportError, problem
from mrscore.maps.grid import OccupancyGrid
from mrscore.metrics.catalog import outdated_note
from mrscore.report.figures import MapPanel, clip_curve, figure_to_svg, maps_figure, svg_data_uri
from mrscore.report.html import ExportTable, FigureView, export_table, render_page
from mrscore.report.run import NO_FIGURES_NOTE, RunView, final_map_layers, run_view
from mrscore.report.sweep import (
    FIGURE_METRICS,
    algorithms_of,
    coverage_figures,
    distance_figure_view,
    distinct_series,
    distribution_figures,
    fleet_figures,
    significance_rows,
    summary_rows,
)
from mrscore.runlog.model import RunLog
from mrscore.spec.scorecard import PAPER_METRICS, ScoreCard
from mrscore.spec.setup import Setup

if TYPE_CHECKING:
    from mrscore.setups.registry import SetupDatabase

InputKind = Literal["run", "sweep", "table"]

#: File names inside run and sweep directories written by ``mrscore run``.
RUNLOG_FILE = "runlog.json"
SCORECARD_FILE = "scorecard.json"
RESULTS_FILE = "results.parquet"
RUNS_DIR = "runs"
REPORT_FILE = "report.html"


@dataclass(frozen=True)
class SweepView:
    """Everything the sweep part of a page shows."""

    figures: tuple[FigureView, ...]
    coverage: tuple[FigureView, ...]
    summary: ExportTable
    significance: ExportTable | None
    runs: ExportTable
    method: str
    test_note: str
    #: The results hold one setup: ``figures`` are distributions over runs, not fleet sizes.
    single_setup: bool = False
    #: Per-robot distance bars (one setup only).
    distances: FigureView | None = None
    #: The final maps of the algorithms side by side (one setup, run folders at hand).
    maps: FigureView | None = None
    #: Said where the figures would be when there are none.
    figures_note: str | None = None


def detect_input(results: Path) -> InputKind:
    """What ``results`` is: a run directory, a sweep directory or a results table file.

    Raises:
        ReportError: if it is none of them.
    """
    if results.is_file():
        if results.suffix == ".parquet":
            return "table"
        raise ReportError(problem(results, None, None, "is not a results table",
                                  "give a results .parquet file, a run or a sweep directory"))
    if results.is_dir():
        if (results / RUNLOG_FILE).is_file() or (results / SCORECARD_FILE).is_file():
            return "run"
        if (results / RESULTS_FILE).is_file():
            return "sweep"
        raise ReportError(problem(
            results, None, None,
            f"holds neither {RESULTS_FILE} (a sweep) nor {RUNLOG_FILE}/{SCORECARD_FILE} (a run)",
            "point at the output directory of 'mrscore run' or at one of its runs/<id> folders",
        ))
    raise ReportError(problem(results, None, None, "does not exist",
                              "give an existing run directory, sweep directory or results file"))


def reference_setup(setup_id: str, registry: SetupDatabase | None = None) -> Setup | None:
    """The setup ``setup_id`` from ``registry`` (default: the reference database), or ``None``
    if it is not there."""
    from mrscore.setups.registry import default_registry

    try:
        return (registry if registry is not None else default_registry()).get(setup_id)
    except MrscoreError:
        return None


def ground_truth_grid(setup: Setup) -> OccupancyGrid | None:
    """The setup's ground-truth grid at its scoring resolution, or ``None`` if it cannot be
    loaded here."""
    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.maps.ground_truth import scoring_doors

    try:
        gt = load_ground_truth(setup)
        return gt.grid(setup.protocol.scoring_resolution_m, scoring_doors(setup, gt))
    except MrscoreError:
        return None


def _read_card(run_dir: Path) -> ScoreCard | None:
    from mrscore.scoring.score import read_scorecard

    path = run_dir / SCORECARD_FILE
    return read_scorecard(path) if path.is_file() else None


def run_section(
    run_dir: Path,
    key: str = "run",
    registry: SetupDatabase | None = None,
    *,
    figures: bool = True,
) -> RunView:
    """The run section of the run stored in ``run_dir`` (RunLog and/or ``scorecard.json``),
    with its figures unless ``figures`` is false.

    Without a scorecard the run is scored against its reference setup.

    Raises:
        ReportError: if the run has no scorecard and cannot be scored.
    """
    from mrscore.runlog.io import read_runlog

    card = _read_card(run_dir)
    has_log = (run_dir / RUNLOG_FILE).is_file() and (figures or card is None)
    runlog: RunLog | None = read_runlog(run_dir) if has_log else None
    setup_id = card.setup_id if card is not None else runlog.meta.setup_id  # type: ignore[union-attr]
    setup = reference_setup(setup_id, registry)
    if card is None:
        if setup is None or runlog is None:
            raise ReportError(problem(
                run_dir / SCORECARD_FILE, None, None,
                f"is missing and setup {setup_id!r} is not in the reference database",
                "score the run first with 'mrscore score' and write its scorecard",
            ))
        from mrscore.scoring.score import score_run

        card = score_run(runlog, setup)
    if not figures:
        return run_view(card, setup=setup, key=key, figures=False)
    grid = ground_truth_grid(setup) if setup is not None else None
    return run_view(card, runlog=runlog, setup=setup, ground_truth=grid, key=key)


def _runs_rows(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, object]]:
    by_run: dict[str, dict[str, object]] = {}
    for row in rows:
        run = by_run.setdefault(str(row["run_id"]), {
            "run_id": row["run_id"],
            "terrain": row["terrain"],
            "fleet_size": row["fleet_size"],
            "algorithm": row["algorithm"],
            "seed": row["seed"],
            "status": row["status"],
            **{m: None for m in PAPER_METRICS},
        })
        if row["metric"] in PAPER_METRICS:
            run[str(row["metric"])] = row["value"]
    return sorted(by_run.values(), key=lambda r: (str(r["terrain"]), int(r["fleet_size"]),  # type: ignore[call-overload]
                                                  str(r["algorithm"]), str(r["run_id"])))


def _protocol(
    rows: Sequence[Mapping[str, Any]], registry: SetupDatabase | None
) -> tuple[float, float | None, float | None]:
    """Confidence level, target fraction and timeout of the table's setups (first found)."""
    for setup_id in dict.fromkeys(str(r["setup_id"]) for r in rows):
        setup = reference_setup(setup_id, registry)
        if setup is not None:
            p = setup.protocol
            return p.confidence_level, p.target_explored_fraction, p.timeout_s
    return 0.95, None, None


@contextmanager
def _progress(enabled: bool, total: int, what: str) -> Iterator[Any]:
    from rich.console import Console

    console = Console(stderr=True)
    # Only on a terminal: in a pipe or a log the bar would leave blank lines around messages.
    if not enabled or not console.is_terminal:
        yield lambda _label: None
        return
    from rich.progress import Progress

    with Progress(console=console, transient=True) as bar:
        task = bar.add_task(what, total=total)

        def step(label: str) -> None:
            bar.update(task, advance=1, description=f"{what}: {label}")

        yield step


def _representative_runs(
    rows: Sequence[Mapping[str, Any]], algorithms: Sequence[str]
) -> dict[str, str]:
    """Algorithm → the run id of its median run by map quality (the lower middle one of an
    even count; the first run when no run has a map quality)."""
    out: dict[str, str] = {}
    for algo in algorithms:
        mine = [r for r in rows if str(r["algorithm"]) == algo]
        quality = sorted(
            ((float(r["value"]), str(r["run_id"])) for r in mine
             if r["metric"] == "map_quality" and r["value"] is not None),
        )
        if quality:
            out[algo] = quality[(len(quality) - 1) // 2][1]
        elif mine:
            out[algo] = min(str(r["run_id"]) for r in mine)
    return out


def maps_section(
    rows: Sequence[Mapping[str, Any]],
    run_dirs: Mapping[str, Path],
    algorithms: Sequence[str],
    registry: SetupDatabase | None = None,
) -> FigureView | None:
    """The final maps of one setup's algorithms side by side, one run each (its median run
    by map quality), error cells in red; ``None`` without the ground truth or the RunLogs."""
    from mrscore.runlog.io import read_runlog

    setup = reference_setup(str(rows[0]["setup_id"]), registry)
    grid = ground_truth_grid(setup) if setup is not None else None
    if grid is None:
        return None
    panels: list[MapPanel] = []
    chosen: list[str] = []
    for algo, run_id in _representative_runs(rows, algorithms).items():
        run_dir = run_dirs.get(run_id)
        if run_dir is None or not (run_dir / RUNLOG_FILE).is_file():
            continue
        layers = final_map_layers(read_runlog(run_dir), grid)
        if layers is None:
            continue
        panels.append(MapPanel(algo, layers.classes, layers.errors, layers.trajectories))
        chosen.append(f"{algo}: {run_id}")
    if not panels:
        return None
    return FigureView(
        key="fig-maps",
        uri=svg_data_uri(figure_to_svg(maps_figure(grid, panels))),
        alt="final maps of the algorithms side by side, error cells in red",
        caption=(
            "Final maps of one run per algorithm, its median run by map quality ("
            + "; ".join(chosen)
            + "), over the ground truth: ground truth in grey, explored free in light blue, "
            "explored occupied in dark blue, map-error cells in red (counted in each panel's "
            "title); lines are the robots' trajectories, dots their start poses."
        ),
    )


def sweep_section(
    rows: Sequence[Mapping[str, Any]],
    *,
    runs_dir: Path | Sequence[Path] | None = None,
    progress: bool = False,
    alpha: float = 0.05,
    series_name: str = "algorithm",
    registry: SetupDatabase | None = None,
    run_links: Mapping[str, str] | None = None,
    figures: bool = True,
) -> SweepView:
    """The sweep part of a report from results-table rows (and the run folders for the
    coverage curves and final maps, when ``runs_dir`` names one or several ``runs/`` folders).
    ``run_links`` maps run ids to the relative URLs of their run pages, linked from the runs
    table.

    Rows of one setup make a single-setup view: each metric's distribution over the runs per
    algorithm instead of the fleet-size figures, per-robot distance bars and the final maps
    side by side. Without ``figures`` none is drawn (and matplotlib is not imported)."""
    confidence, target, timeout = _protocol(rows, registry)
    algos = algorithms_of(rows)
    single = len({str(r["setup_id"]) for r in rows}) == 1
    if runs_dir is None:
        folders: list[Path] = []
    elif isinstance(runs_dir, Path):
        folders = [runs_dir]
    else:
        folders = list(runs_dir)
    run_dirs = sorted((p for f in folders for p in f.iterdir() if p.is_dir()),
                      key=lambda p: (p.name, str(p)))
    info = {str(r["run_id"]): (str(r["terrain"]), str(r["algorithm"]), int(r["fleet_size"]))
            for r in rows}
    sizes: dict[str, set[int]] = {}
    for terrain, _algo, n in info.values():
        sizes.setdefault(terrain, set()).add(n)
    curves: list[tuple[str, str, Sequence[tuple[float, float]]]] = []
    found: dict[str, Path] = {}
    total = len(FIGURE_METRICS) + len(run_dirs)
    drawn: list[FigureView] = []
    with _progress(progress, total, "rendering report") as step:
        if not figures:
            pass
        elif single:
            drawn = distribution_figures(rows, algorithms=algos, step=step)
        else:
            drawn = fleet_figures(rows, confidence, algorithms=algos, step=step)
        for run_dir in run_dirs:
            step(run_dir.name)
            card = _read_card(run_dir)
            if card is None or card.run_id not in info:
                continue
            found[card.run_id] = run_dir
            if card.coverage_curve and figures:
                terrain, algorithm, n = info[card.run_id]
                label = algorithm if len(sizes[terrain]) == 1 else f"{algorithm}, {n} robots"
                end = card.run_end.t_end_s - card.run_end.t0_s if card.run_end else None
                curves.append((terrain, label, clip_curve(card.coverage_curve, end)))
    coverage = coverage_figures(
        curves,
        target_fraction=target,
        timeout_s=timeout,
        terrain_order=list(dict.fromkeys(str(r["terrain"]) for r in rows)),
    )
    distances = distance_figure_view(rows, algorithms=algos) if single and figures else None
    maps = maps_section(rows, found, algos, registry) if single and found and figures else None
    sig = significance_rows(rows, alpha=alpha) if len(algos) > 1 else []
    runs_rows = _runs_rows(rows)
    if single:
        method = (
            f"One box per {series_name} over the runs of the setup: the box spans the "
            "quartiles, the line inside it is the median, each dot is one run. Failed runs "
            "stay in the sample at their value censored at the timeout (hollow dots); they "
            "are never dropped. The summary table gives each median with its "
            f"distribution-free {confidence:g} confidence interval."
        )
    else:
        method = (
            f"One series per {series_name}, one panel per terrain. Each point is the median over "
            f"the runs of one setup; error bars are the distribution-free {confidence:g} "
            "confidence interval of the median (order statistics), whose achieved level is in "
            "the summary table. Failed runs stay in the sample at their value censored at the "
            "timeout; they are never dropped."
        )
    return SweepView(
        figures=tuple(drawn),
        coverage=tuple(coverage),
        summary=export_table("summary", "", summary_rows(rows, confidence)),
        significance=export_table("significance", "", sig) if sig else None,
        runs=export_table("runs", "", runs_rows, links=[
            (run_links or {}).get(str(r["run_id"])) for r in runs_rows
        ]),
        method=method,
        test_note=(
            f"Each pair of {series_name}s on each setup and metric is compared with a two-sided "
            f"Mann–Whitney U test at the {alpha:g} level; 'significant' means p < {alpha:g}. "
            "Small samples (5 runs) cannot reach very small p-values."
        ),
        single_setup=single,
        distances=distances,
        maps=maps,
        figures_note=None if figures else NO_FIGURES_NOTE,
    )


def _page_name(run_id: str) -> str:
    # Run ids come from files; keep only characters that are safe in a file name and a URL.
    return re.sub(r"[^A-Za-z0-9_.\-]", "_", run_id).lstrip(".") or "run"


def write_run_pages(
    runs_dir: Path,
    out_dir: Path,
    *,
    progress: bool = False,
    registry: SetupDatabase | None = None,
    figures: bool = True,
) -> dict[str, str]:
    """Write ``out_dir/runs/<run id>.html`` for every scored run folder under ``runs_dir``
    (with its figures unless ``figures`` is false).

    Returns:
        Run id → the page's URL relative to ``out_dir``.
    """
    run_dirs = sorted(p for p in runs_dir.iterdir() if (p / SCORECARD_FILE).is_file())
    links: dict[str, str] = {}
    with _progress(progress, len(run_dirs), "rendering run pages") as step:
        for run_dir in run_dirs:
            step(run_dir.name)
            view = run_section(run_dir, registry=registry, figures=figures)
            rel = f"{RUNS_DIR}/{_page_name(view.run_id)}.html"
            atomic_write_text(out_dir / rel, render_page("report.html", {
                "title": f"mrscore report: run {view.run_id}",
                "subtitle": f"{view.setup_id} · {view.algorithm}",
                "version": __version__,
                "source": run_dir.name,
                "facts": [],
                "sweep": None,
                "runs": [view],
                "back": f"../{REPORT_FILE}",
            }))
            links[view.run_id] = rel
    return links


def _nearest_existing(path: Path) -> Path:
    while not path.exists() and path.parent != path:
        path = path.parent
    return path


def _write_error(exc: OSError, out_dir: Path) -> ReportError:
    """The one-line error for ``exc``, raised while writing the report into ``out_dir``."""
    code = exc.errno
    reason = os.strerror(code) if code is not None else (exc.strerror or str(exc))
    if code in (errno.ENOSPC, errno.EDQUOT):
        fix = "free some space on it, or give another --out folder"
    else:
        fix = "give --out a folder you can write"
    where = Path(exc.filename) if isinstance(exc.filename, str) and exc.filename else out_dir
    return ReportError(problem(_nearest_existing(where), None, None,
                               f"cannot be written ({reason})", fix))


def check_writable(out_dir: Path) -> None:
    """Refuse, before any rendering, an output folder that cannot be written: the folder,
    or where it does not exist yet the nearest folder above it, must take a new file.

    Raises:
        ReportError: the folder is read-only, on a full or read-only file system, or a file.
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise ReportError(problem(out_dir, None, None, "is a file, not a folder",
                                  "give --out a folder"))
    try:
        with tempfile.TemporaryFile(dir=_nearest_existing(out_dir.absolute())) as probe:
            probe.write(b"x")
            probe.flush()
            os.fsync(probe.fileno())
    except OSError as exc:
        raise _write_error(exc, out_dir) from None


def build_report(
    results: Path | Sequence[Path],
    out_dir: Path | None = None,
    *,
    progress: bool = False,
    registry: SetupDatabase | None = None,
    run_pages: bool = False,
    figures: bool = True,
) -> Path:
    """Write a self-contained ``report.html`` and return its path.

    Args:
        results: a run directory (``runs/<id>`` of ``mrscore run``: RunLog and scorecard), a
            sweep directory (``runs/`` and ``results.parquet``) or a results table file; or
            several sweep directories and results tables, whose results are reported as one.
        out_dir: where to write ``report.html`` (default: the run or sweep directory, or the
            folder of the results file; required with several results).
        progress: show a progress bar on stderr while rendering.
        registry: where the runs' setups are looked up (default: the reference database).
        run_pages: for a sweep, also write one page per run (final map, trajectories,
            coverage, metrics) as ``runs/<run id>.html`` beside the report, linked from its
            runs table.
        figures: draw the figures (matplotlib); without, the pages hold the tables and say
            how to draw them (what ``mrscore run`` writes unless given ``--figures``).

    Raises:
        ReportError: if ``results`` is not one of the three inputs or holds no results,
            several results include a run folder or share a run, several results have no
            ``out_dir``, or the output folder cannot be written (checked before rendering; a
            write that fails later leaves the previous report as it was).
    """
    sources = [Path(results)] if isinstance(results, (str, Path)) else [Path(r) for r in results]
    if not sources:
        raise ReportError("no results given; name a run folder, a sweep folder or a results file")
    kinds = [detect_input(r) for r in sources]
    if len(sources) > 1:
        for src, kind in zip(sources, kinds, strict=True):
            if kind == "run":
                raise ReportError(problem(
                    src, None, None, "is a run folder, which is reported alone",
                    "combine sweep folders or results tables, or report this run by itself",
                ))
        if out_dir is None:
            raise ReportError(problem(
                sources[0], None, None, f"is one of {len(sources)} results reported together",
                "give --out the folder to write the combined report into",
            ))
    if out_dir is None:
        out_dir = sources[0] if sources[0].is_dir() else sources[0].parent
    check_writable(Path(out_dir))
    try:
        return _build(sources, kinds, Path(out_dir), progress, registry, run_pages, figures)
    except OSError as exc:
        raise _write_error(exc, Path(out_dir)) from None


def _table_path(results: Path, kind: InputKind) -> Path:
    return results if kind == "table" else results / RESULTS_FILE


def _combined_rows(sources: Sequence[Path], kinds: Sequence[InputKind]) -> list[dict[str, Any]]:
    """The rows of every results table, refusing a run that two of them hold."""
    from mrscore.scoring.results import read_results

    rows: list[dict[str, Any]] = []
    owner: dict[str, Path] = {}
    for src, kind in zip(sources, kinds, strict=True):
        path = _table_path(src, kind)
        mine = read_results(path).to_pylist()
        for run_id in dict.fromkeys(str(r["run_id"]) for r in mine):
            if run_id in owner:
                raise ReportError(problem(
                    path, None, None, f"holds run {run_id!r}, which {owner[run_id]} holds too",
                    "report each run once: leave out one of the two results",
                ))
            owner[run_id] = path
        rows.extend(mine)
    return rows


def _outdated_rows_note(rows: Sequence[Mapping[str, Any]]) -> str | None:
    """One sentence when results-table rows hold values of an older metric definition."""
    from mrscore.metrics.catalog import registered_metrics

    current = {name: spec.version for name, spec in registered_metrics().items()}
    def outdated(row: Mapping[str, Any]) -> bool:
        name = re.split(r"[/@]", str(row["metric"]))[0]  # robot_distance/r1, map_quality@0.4m
        return name not in current or current[name] > int(row["metric_version"])

    old = [r for r in rows if outdated(r)]
    if not old:
        return None
    n_runs = len({r["run_id"] for r in old})
    return (
        f"{len(old)} values of {n_runs} runs were computed under an older metric definition; "
        "rescore the runs (mrscore score --runlog) before comparing them with current results"
    )


def _build(
    sources: Sequence[Path],
    kinds: Sequence[InputKind],
    out_dir: Path,
    progress: bool,
    registry: SetupDatabase | None,
    run_pages: bool,
    figures: bool = True,
) -> Path:
    runs: list[RunView] = []
    sweep: SweepView | None = None
    facts: list[tuple[str, str]] = []
    results = sources[0]
    if kinds[0] == "run":
        run = run_section(results, registry=registry, figures=figures)
        runs.append(run)
        title = f"mrscore report: run {run.run_id}"
        subtitle = f"{run.setup_id} · {run.algorithm}"
        card = _read_card(results)
        note = None if card is None else outdated_note(card)
        if note is not None:
            facts.append(("older definitions", note))
    else:
        rows = distinct_series(_combined_rows(sources, kinds))
        if not rows:
            raise ReportError(problem(_table_path(results, kinds[0]), None, None,
                                      "holds no results",
                                      "run at least one run before reporting"))
        runs_dirs = [src / RUNS_DIR for src, kind in zip(sources, kinds, strict=True)
                     if kind == "sweep" and (src / RUNS_DIR).is_dir()]
        links: dict[str, str] = {}
        if run_pages:
            for runs_dir in runs_dirs:
                links.update(write_run_pages(runs_dir, out_dir, progress=progress,
                                             registry=registry, figures=figures))
        sweep = sweep_section(rows, runs_dir=runs_dirs or None, progress=progress,
                              registry=registry, run_links=links, figures=figures)
        n_runs = len({r["run_id"] for r in rows})
        sweep_ids = sorted({str(r["sweep_id"]) for r in rows if r["sweep_id"]})
        setup_ids = sorted({str(r["setup_id"]) for r in rows})
        facts = [
            ("sweep", ", ".join(sweep_ids) or "(none)"),
            ("setups", setup_ids[0] if len(setup_ids) == 1 else str(len(setup_ids))),
            ("runs", str(n_runs)),
            ("failed runs", str(len({r["run_id"] for r in rows if r["status"] != "success"}))),
            ("algorithms", ", ".join(algorithms_of(rows))),
            ("terrains", ", ".join(sorted({str(r["terrain"]) for r in rows}))),
        ]
        if len(sources) > 1:
            facts.insert(0, ("results combined", str(len(sources))))
        note = _outdated_rows_note(rows)
        if note is not None:
            facts.append(("older definitions", note))
        names = [src.name if kind == "sweep" else _table_path(src, kind).name
                 for src, kind in zip(sources, kinds, strict=True)]
        title = "mrscore report: " + (", ".join(sweep_ids) or ", ".join(names))
        subtitle = f"{n_runs} runs" + (f" of setup {setup_ids[0]}" if len(setup_ids) == 1 else "")
    html = render_page("report.html", {
        "title": title,
        "subtitle": subtitle,
        "version": __version__,
        "source": ", ".join(src.name for src in sources),
        "facts": facts,
        "sweep": sweep,
        "runs": runs,
        "back": None,
    })
    out = out_dir / REPORT_FILE
    atomic_write_text(out, html)
    return out

