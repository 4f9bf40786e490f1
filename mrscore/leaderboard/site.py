"""The static leaderboard site: verified bundles (and reference baselines) rendered into a
fixed tree of self-contained pages, no server::

    SITE/index.html                  the summary (who is best), rankings per terrain and fleet
                                     size, the paper's figures
    SITE/submissions/<slug>.html     one page per submission
    SITE/data/results.csv            every run × metric row shown on the site
    SITE/data/rankings.csv           the rankings
    SITE/site.json                   what was built from what, and what was refused

Only bundles that pass :func:`mrscore.leaderboard.check.verify_bundle` are shown, with the
scores recomputed by the check (never the claimed ones). Every string from a bundle reaches
the pages through jinja2's autoescaping only.
"""

from __future__ import annotations

import contextlib
import json
import re
import shutil
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mrscore import __version__
from mrscore._atomic import atomic_write_text, replace_directory
from mrscore.errors import BundleError, problem
from mrscore.leaderboard.check import VerifiedBundle, verify_bundle
from mrscore.leaderboard.summary import ALL, summary
from mrscore.report.html import ExportTable, export_table, render_page
from mrscore.report.sweep import (
    FIGURE_METRICS,
    FigureView,
    distinct_series,
    fleet_figures,
    group_runs,
    summarize_group,
    summary_rows,
    unit_of,
)
from mrscore.report.tables import to_csv
from mrscore.spec.bundle import CheckReport

if TYPE_CHECKING:
    from mrscore.setups.registry import SetupDatabase

#: Label prefix of reference baseline rows.
BASELINE_PREFIX = "baseline: "


@dataclass(frozen=True)
class Submission:
    """A verified submission as the site shows it."""

    slug: str
    label: str
    metadata: Mapping[str, Any]
    report: CheckReport
    rows: tuple[dict[str, Any], ...]


@dataclass(frozen=True)
class Refused:
    """A bundle that failed the check, with its problems."""

    bundle: str
    problems: tuple[str, ...]


def slug_of(text: str, index: int) -> str:
    """A file-name-safe, unique slug: ``<index>-<lowercase letters, digits and dashes>``."""
    core = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")[:60] or "submission"
    return f"{index:02d}-{core}"


def _submission_rows(verified: VerifiedBundle, label: str) -> list[dict[str, Any]]:
    from mrscore.scoring.results import scorecards_to_table

    cards = list(verified.cards.values())
    rows: list[dict[str, Any]] = scorecards_to_table(cards, verified.setups).to_pylist()
    for row in rows:
        row["algorithm"] = label
    return rows


def _unique(label: str, taken: set[str]) -> str:
    out, k = label, 2
    while out in taken:
        out, k = f"{label} ({k})", k + 1
    taken.add(out)
    return out


def ranking_rows(
    rows: Sequence[Mapping[str, Any]], confidence: float = 0.95
) -> list[dict[str, object]]:
    """Rankings per terrain, fleet size and figure metric: entries sorted by median (lower is
    better for time and cost, higher for efficiency, completeness and quality); entries
    without a value come last, unranked."""
    out: list[dict[str, object]] = []
    for info in FIGURE_METRICS:
        unit = unit_of(rows, info.name)
        cells: dict[tuple[str, int], list[dict[str, object]]] = {}
        for (terrain, _setup, fleet_size, algorithm), group in group_runs(rows, info.name).items():
            s = summarize_group(group, confidence)
            cells.setdefault((terrain, fleet_size), []).append({
                "terrain": terrain,
                "fleet_size": fleet_size,
                "metric": info.name,
                "rank": None,
                "entry": algorithm,
                "baseline": algorithm.startswith(BASELINE_PREFIX),
                "median": s.median,
                "ci_low": s.ci_low,
                "ci_high": s.ci_high,
                "unit": unit,
                "successes": s.successes,
                "runs": s.runs,
            })
        sign = 1.0 if info.better == "lower" else -1.0
        for key in sorted(cells):
            entries = cells[key]
            valued = sorted((e for e in entries if e["median"] is not None),
                            key=lambda e: (sign * float(e["median"]), str(e["entry"])))  # type: ignore[arg-type]
            rank = 0
            previous: object = object()
            for i, e in enumerate(valued):
                if e["median"] != previous:
                    rank = i + 1
                    previous = e["median"]
                e["rank"] = rank
            out.extend(valued)
            out.extend(e for e in entries if e["median"] is None)
    return out


def _ranking_tables(rankings: Sequence[dict[str, object]]) -> list[tuple[str, list[ExportTable]]]:
    """(terrain, one table per metric) in terrain order."""
    terrains = sorted({str(r["terrain"]) for r in rankings})
    out = []
    for t_index, terrain in enumerate(terrains):
        tables = []
        for info in FIGURE_METRICS:
            rows = [
                {k: v for k, v in r.items() if k not in ("terrain", "metric")}
                for r in rankings if r["terrain"] == terrain and r["metric"] == info.name
            ]
            if rows:
                better = "lower" if info.better == "lower" else "higher"
                tables.append(export_table(
                    f"rank-{t_index}-{info.name}", f"{info.label} ({better} is better)", rows))
        out.append((terrain, tables))
    return out


#: The baselines shipped with mrscore: the reference explorer and mergers on the paper's full
#: sweep of each family, as ``mrscore run`` scored them (docs/reproduction.md).
SHIPPED_BASELINES = ("paper2015/baselines.parquet", "paper2015-testbed/baselines.parquet")


def shipped_baselines() -> list[Path]:
    """The results tables of :data:`SHIPPED_BASELINES` in this installation."""
    from mrscore.resources import data_dir

    root = data_dir("reference_setups")
    return [root / name for name in SHIPPED_BASELINES if (root / name).is_file()]


def build_site(
    bundles: Sequence[Path],
    out_dir: Path,
    *,
    include_baselines: bool = True,
    baselines: Path | Sequence[Path] | None = None,
    registry: SetupDatabase | None = None,
    min_runs: int | None = None,
) -> Path:
    """Check every bundle and render the verified ones into a static site.

    Args:
        bundles: submission bundles (folders, .zip or .tar.gz).
        out_dir: the site folder: new, empty, or a site built before, which the new site
            replaces whole (no page of an earlier build stays).
        include_baselines: show the reference baselines as anchor rows when ``baselines``
            is given.
        baselines: results tables of reference baseline runs (``mrscore run`` output); the
            tables shipped with mrscore (:func:`shipped_baselines`) are one choice.
        registry: the reference database the bundles are checked against.
        min_runs: a stated minimum of runs per setup (default: each setup's protocol).

    Returns:
        The path of ``index.html``. Refused bundles and their problems are listed on the page
        and in ``site.json`` (see :func:`read_site`).

    Raises:
        BundleError: if no bundle passes the check and there are no baselines to show, if
            ``out_dir`` is another kind of folder, or cannot be written (nothing is changed).
    """
    out_dir = Path(out_dir)
    submissions: list[Submission] = []
    refused: list[Refused] = []
    taken: set[str] = set()
    for path in bundles:
        verified = verify_bundle(Path(path), registry=registry, min_runs=min_runs)
        if not verified.report.ok or verified.manifest is None:
            refused.append(Refused(Path(path).name,
                                   tuple(p.message for p in verified.report.problems)))
            continue
        meta = verified.manifest.metadata
        label = _unique(f"{meta.algorithm} {meta.version}", taken)
        submissions.append(Submission(
            slug=slug_of(label, len(submissions) + 1),
            label=label,
            metadata=meta.model_dump(),
            report=verified.report,
            rows=tuple(_submission_rows(verified, label)),
        ))
    baseline_rows: list[dict[str, Any]] = []
    if include_baselines and baselines is not None:
        from mrscore.scoring.results import read_results

        tables = [baselines] if isinstance(baselines, (str, Path)) else list(baselines)
        for table in tables:
            for row in distinct_series(read_results(Path(table)).to_pylist()):
                row["algorithm"] = BASELINE_PREFIX + str(row["algorithm"])
                baseline_rows.append(row)
    if not submissions and not baseline_rows:
        detail = refused[0].problems[0] if refused and refused[0].problems else "no bundle given"
        raise BundleError(problem(
            out_dir, None, None, f"has nothing to show: no bundle passed the check ({detail})",
            "fix the bundles ('mrscore leaderboard check') or give --baselines"))
    rows = [r for s in submissions for r in s.rows] + baseline_rows
    if len({_family(r) for r in rows}) > 1:
        # Two families share terrain names (paper2015/loop, paper2015-testbed/loop) but not
        # setups: each terrain is ranked within its family, and the baselines of each family
        # are entries of their own.
        for r in rows:
            r["terrain"] = f"{_family(r)}/{r['terrain']}"
        for r in baseline_rows:
            r["algorithm"] = f"{r['algorithm']} ({_family(r)})"
    labels = [s.label for s in submissions] + list(dict.fromkeys(
        str(r["algorithm"]) for r in baseline_rows))
    confidence = 0.95
    figures = fleet_figures(rows, confidence, algorithms=labels)
    rankings = ranking_rows(rows, confidence)
    board = summary(rows, labels, confidence)
    # A fresh tree replaces the old one whole: pages of bundles refused now must not stay.
    with _staged_site(out_dir) as staged:
        _write_pages(staged, submissions, refused, figures, rankings, rows, confidence,
                     min_runs, board)
        replace_directory(staged, out_dir)
    return out_dir / "index.html"


def _family(row: Mapping[str, Any]) -> str:
    """The family (namespace) of a results row's setup."""
    return str(row["setup_id"]).split("/", 1)[0]


def _summary_view(board: Mapping[str, Any], slugs: Mapping[str, str]) -> dict[str, Any]:
    """The summary as the index page shows it: the filters' options and one table row per
    entry and filter, only the rows of the unfiltered view shown before the script runs."""
    metrics = [(info.name, info.label, info.better) for info in FIGURE_METRICS]
    rows = []
    for view in board["views"]:
        shown = view["terrain"] == ALL and view["fleet_size"] == ALL
        for r in view["rows"]:
            entry = str(r["entry"])
            rows.append({
                "terrain": view["terrain"],
                "fleet_size": view["fleet_size"],
                "hidden": not shown,
                "place": r["place"],
                "entry": entry,
                "link": f"submissions/{slugs[entry]}.html" if entry in slugs else None,
                "ranks": [r[name] for name, _, _ in metrics],
                "mean_rank": r["mean_rank"],
                "wins": r["wins"],
                "best_overall": r["best_overall"],
                "covered": r["setups_covered"],
                "setups": r["setups"],
                "runs": r["runs"],
            })
    overall = next(v for v in board["views"] if v["terrain"] == ALL and v["fleet_size"] == ALL)
    return {
        "rule": board["rule"],
        # The unfiltered summary as CSV, Markdown and LaTeX, like every table of the site.
        "export": export_table("summary", "Summary over every setup",
                               [{"place": r["place"], **r} for r in overall["rows"]]),
        "metrics": metrics,
        "terrains": board["terrains"],
        "fleet_sizes": board["fleet_sizes"],
        "setups": len(board["setups"]),
        "rows": rows,
    }


def runs_rule(min_runs: int | None) -> str:
    """What the check asked of the number of runs, in words (shown on the site)."""
    if min_runs is None:
        return "at least its protocol's number of runs (protocol.runs) of every setup"
    return (f"at least {min_runs} run{'s' if min_runs != 1 else ''} of every setup (a stated "
            "minimum, not each setup's protocol)")


def _site_problem(path: Path, exc: OSError) -> BundleError:
    return BundleError(problem(exc.filename if exc.filename is not None else path, None, None,
                               f"cannot be written ({exc.strerror})",
                               "build the site into a folder you may write to"))


@contextlib.contextmanager
def _staged_site(out_dir: Path) -> Iterator[Path]:
    """A fresh folder beside ``out_dir`` to build the site in; removed unless it was moved
    into place. ``out_dir`` must be new, empty or a site built before (a site replaces the
    folder whole, so any other folder would be lost) and writable."""
    if out_dir.exists() and not out_dir.is_dir():
        raise BundleError(problem(out_dir, None, None, "is not a folder",
                                  "give the folder of the site"))
    if out_dir.is_dir() and any(out_dir.iterdir()):
        try:
            kind = json.loads((out_dir / "site.json").read_text(encoding="utf-8")).get("kind")
        except (OSError, ValueError, AttributeError):
            kind = None
        if kind != "leaderboard_site":
            raise BundleError(problem(
                out_dir, None, None, "is a folder that is not a leaderboard site (no site.json)",
                "give a new or empty folder, or the folder of a site built before"))
    if out_dir.is_dir():
        # The old site is replaced whole; one that may not be written is left alone.
        try:
            with tempfile.TemporaryFile(dir=out_dir):
                pass
        except OSError as exc:
            raise BundleError(problem(out_dir, None, None, f"cannot be written ({exc.strerror})",
                                      "make the site writable or build a new one")) from None
    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
        work = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", suffix=".new",
                                     dir=out_dir.parent))
    except OSError as exc:
        raise _site_problem(out_dir, exc) from None
    try:
        # A plain mkdir inside the private temporary folder: the published site gets the
        # usual permissions (mkdtemp's are the owner's only, which a web server cannot read).
        staged = work / "site"
        staged.mkdir()
        yield staged
    except OSError as exc:
        raise _site_problem(out_dir, exc) from None
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _write_pages(
    out_dir: Path,
    submissions: Sequence[Submission],
    refused: Sequence[Refused],
    figures: Sequence[FigureView],
    rankings: Sequence[dict[str, object]],
    rows: Sequence[Mapping[str, Any]],
    confidence: float,
    min_runs: int | None,
    board: Mapping[str, Any],
) -> None:
    listing = export_table("submissions", "", [
        {
            "submission": s.label,
            "authors": ", ".join(s.metadata["authors"]),
            "runs": s.report.runs,
            "foreign runs (no seed)": s.report.runs_foreign,
            "setups": len(s.report.setups),
            "hardware": s.metadata.get("hardware"),
        }
        for s in submissions
    ], links=[f"submissions/{s.slug}.html" for s in submissions]) if submissions else None
    index = render_page("site_index.html", {
        "title": "mrscore leaderboard",
        "subtitle": f"{len(submissions)} verified submission{'s' if len(submissions) != 1 else ''}",
        "version": __version__,
        "runs_rule": runs_rule(min_runs),
        "listing": listing,
        "refused": refused,
        "figures": figures,
        "rankings": _ranking_tables(rankings),
        "summary": _summary_view(board, {s.label: s.slug for s in submissions}),
    })
    atomic_write_text(out_dir / "index.html", index)
    for s in submissions:
        page = render_page("site_submission.html", {
            "title": s.label,
            "subtitle": "verified submission",
            "version": __version__,
            "meta": s.metadata,
            "report": s.report,
            "runs_rule": runs_rule(min_runs),
            "summary": export_table("summary", "", summary_rows(s.rows, confidence)),
        })
        atomic_write_text(out_dir / "submissions" / f"{s.slug}.html", page)
    atomic_write_text(out_dir / "data" / "results.csv", to_csv(rows))
    atomic_write_text(out_dir / "data" / "rankings.csv", to_csv(rankings))
    site = {
        "kind": "leaderboard_site",
        "site_version": 1,
        "mrscore": __version__,
        # What the check asked of the run counts: null means each setup's protocol.runs.
        "min_runs": min_runs,
        "runs_rule": runs_rule(min_runs),
        "submissions": [
            {"slug": s.slug, "label": s.label, "page": f"submissions/{s.slug}.html",
             "check": s.report.model_dump()}
            for s in submissions
        ],
        "refused": [{"bundle": r.bundle, "problems": list(r.problems)} for r in refused],
        # Who is best: mean ranks, wins and coverage per filter (see docs/leaderboard.md).
        "summary": board,
    }
    atomic_write_text(out_dir / "site.json", json.dumps(site, indent=2, sort_keys=True) + "\n")


def read_site(out_dir: Path) -> dict[str, Any]:
    """The ``site.json`` of a built site (submissions and refused bundles)."""
    data: dict[str, Any] = json.loads((Path(out_dir) / "site.json").read_text(encoding="utf-8"))
    return data
