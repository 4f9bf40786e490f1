"""Packing a submission bundle: the RunLogs of a ``mrscore run`` output folder (or, through
:mod:`mrscore.leaderboard.foreign`, the foreign logs a runs file lists) copied into a fresh
bundle with their claimed scores and a manifest hashing every file; written as a folder, a
``.zip`` or a ``.tar.gz`` in one step (nothing is left half-written)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from mrscore.errors import BundleError, problem
from mrscore.leaderboard.staging import (
    check_new_bundle,
    claims_of,
    copy_folder,
    finish_bundle,
    staged_bundle,
    write_manifest,
)
from mrscore.spec.bundle import BundleEntry, BundleMetadata
from mrscore.spec.scorecard import ScoreCard

#: Files of a ``mrscore run`` run folder that are not part of its RunLog.
_NOT_RUNLOG = frozenset({"scorecard.json", "error.json"})


def make_metadata(
    algorithm: str,
    version: str,
    authors: str | Sequence[str],
    *,
    link: str | None = None,
    hardware: str | None = None,
    description: str | None = None,
) -> BundleMetadata:
    """Bundle metadata from plain values; ``authors`` may be one comma-separated string.

    Raises:
        DocumentError: a value breaks the metadata's rules (empty name, non-web link, ...).
    """
    from mrscore.spec.loader import validate_as

    names = [a.strip() for a in authors.split(",")] if isinstance(authors, str) else list(authors)
    data: dict[str, object] = {"algorithm": algorithm, "version": version,
                               "authors": [a for a in names if a]}
    for key, value in (("link", link), ("hardware", hardware), ("description", description)):
        if value is not None:
            data[key] = value
    result: BundleMetadata = validate_as(BundleMetadata, data, "metadata")
    return result


def _algorithm_key(card: ScoreCard) -> tuple[str, str]:
    """What tells the algorithms of runs apart: the display name and explorer+merger (runs of
    one simulator may share a name but not their explorer and merger)."""
    from mrscore.scoring.results import algorithm_name

    pair = "+".join(str(v) for v in (card.algorithm.get("explorer"),
                                    card.algorithm.get("merger")) if v)
    name = algorithm_name(card.algorithm)
    return (name, pair or name)


def _run_dirs(source: Path) -> list[Path]:
    if (source / "runlog.json").is_file():
        return [source]
    runs = source / "runs" if (source / "runs").is_dir() else source
    return sorted(p for p in runs.iterdir() if p.is_dir() and (p / "runlog.json").is_file())


def pack(
    runs_dir_or_results: Path,
    out: Path,
    metadata: BundleMetadata,
    *,
    select: str | None = None,
) -> Path:
    """Pack the runs of a ``mrscore run`` output folder, or the foreign logs a runs file lists
    (a ``.yaml``/``.yml``/``.json`` file: see :func:`mrscore.leaderboard.foreign.pack_foreign`),
    into a submission bundle.

    Every run folder with a RunLog and a ``scorecard.json`` becomes an entry: its RunLog files
    are copied to ``runs/<run id>/`` and its scorecard's values become the claimed scores.
    Runs without a scorecard (crashed attempts) are left out; ``check`` then tells whether
    enough runs remain.

    Args:
        runs_dir_or_results: an output folder of ``mrscore run`` (with ``runs/``), its
            ``runs/`` folder, a single run folder, or a runs file of foreign logs.
        out: the bundle to write: a folder, or a file ending in ``.zip`` or ``.tar.gz``.
        metadata: algorithm name, version, authors and the rest.
        select: keep only the runs of this algorithm (its results-table name or its
            ``explorer+merger``); needed when the folder holds several.

    Returns:
        ``out``.

    Raises:
        BundleError: if ``out`` exists, the source holds no scored run (of ``select``), runs
            of several algorithms without ``select``, or a run folder holds a symbolic link.
    """
    from mrscore.scoring.score import read_scorecard
    from mrscore.spec.loader import validate_as

    source = Path(runs_dir_or_results)
    out = Path(out)
    check_new_bundle(out)
    if source.is_file() and source.suffix.lower() in (".yaml", ".yml", ".json"):
        from mrscore.leaderboard.foreign import pack_foreign

        if select is not None:
            raise BundleError(problem(source, "select", select, "applies to the output of "
                                      "'mrscore run' only", "pack one stack's runs file "
                                      "without --select"))
        return pack_foreign(source, out, metadata)
    if not source.is_dir():
        raise BundleError(problem(source, None, None, "is not a folder or a runs file",
                                  "give the output folder of 'mrscore run', or a YAML file "
                                  "listing foreign logs"))
    run_dirs = [d for d in _run_dirs(source) if (d / "scorecard.json").is_file()]
    if not run_dirs:
        raise BundleError(problem(source, None, None, "holds no scored run (runlog.json with "
                                  "scorecard.json)", "give the output folder of 'mrscore run'"))
    cards = {d: read_scorecard(d / "scorecard.json") for d in run_dirs}
    names = {d: _algorithm_key(c) for d, c in cards.items()}
    shown = sorted({" / ".join(dict.fromkeys(k)) for k in names.values()})
    if select is not None:
        run_dirs = [d for d in run_dirs if select in names[d]]
        if not run_dirs:
            raise BundleError(problem(source, "select", select, "matches no run",
                                      f"choose one of {shown}"))
        if len({names[d] for d in run_dirs}) > 1:
            raise BundleError(problem(source, "select", select, "matches several algorithms",
                                      f"choose one of {shown} by its explorer+merger"))
    elif len(set(names.values())) > 1:
        raise BundleError(problem(
            source, None, None, f"holds runs of several algorithms {shown}",
            "pack one algorithm per bundle (select it with --select)"))
    with staged_bundle(out) as root:
        entries = []
        for run_dir in run_dirs:
            card = cards[run_dir]
            run_path = f"runs/{card.run_id}"
            entry = validate_as(BundleEntry, {
                "run_id": card.run_id,
                "setup_id": card.setup_id,
                "setup_hash": card.setup_hash,
                "status": card.status,
                "runlog": run_path,
                "claimed": claims_of(card),
            }, str(run_dir / "scorecard.json"))
            copy_folder(run_dir, root / "runs" / card.run_id,
                        "replace it by the file before packing", skip=_NOT_RUNLOG)
            entries.append(entry)
        finish_bundle(root, out, metadata, entries)
    return out


__all__ = [
    "check_new_bundle",
    "claims_of",
    "copy_folder",
    "finish_bundle",
    "make_metadata",
    "pack",
    "staged_bundle",
    "write_manifest",
]
