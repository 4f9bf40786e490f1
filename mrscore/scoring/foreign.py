"""Score foreign logs end to end: resolve the setup, read the logs into a RunLog, score it,
and optionally write both (what ``mrscore score`` does)."""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mrscore.adapters.ingest import AlignMode, IngestOptions, MapInput, TrajectoryInput, ingest
from mrscore.adapters.poses import AdapterWarning
from mrscore.errors import AdapterError, MrscoreError
from mrscore.runlog.model import RunLog
from mrscore.spec.scorecard import ScoreCard
from mrscore.spec.setup import Setup

if TYPE_CHECKING:
    from mrscore.adapters.profile import AdapterProfile

_ROBOT_PREFIX = re.compile(r"^(?P<robot>[A-Za-z][A-Za-z0-9_\-]*)=(?P<path>.+)$")


@dataclass(frozen=True)
class ForeignScore:
    """A foreign run and its scores; ``out_dir`` is where they were written (or None), and
    ``written`` what was written there."""

    runlog: RunLog
    card: ScoreCard
    out_dir: Path | None = None
    written: tuple[Path, ...] = ()


def split_robot(arg: str) -> tuple[str | None, Path]:
    """``ROBOT=FILE`` -> (robot, path); a bare ``FILE`` -> (None, path)."""
    m = _ROBOT_PREFIX.match(arg)
    if m is not None and not Path(arg).exists():
        return m.group("robot"), Path(m.group("path"))
    return None, Path(arg)


def parse_align(text: str) -> AlignMode:
    """``none``, ``auto`` or ``X,Y,YAW`` (metres, metres, radians).

    Raises:
        AdapterError: anything else.
    """
    if text in ("none", "auto"):
        return text  # type: ignore[return-value]
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise AdapterError(
            f"--align = {text!r}: use none, auto or X,Y,YAW (three numbers: metres, metres, "
            "radians), e.g. --align 1.5,-2,0.1"
        )
    return (values[0], values[1], values[2])


def score_foreign(
    setup: str | Setup,
    *,
    maps: Sequence[MapInput] = (),
    trajectories: Sequence[TrajectoryInput] = (),
    bags: Sequence[Path | str] = (),
    profile: str | Path | AdapterProfile | None = None,
    files_dir: Path | str | None = None,
    runlog_dir: Path | str | None = None,
    options: IngestOptions | None = None,
    out_dir: Path | str | None = None,
    strict: bool = False,
) -> ForeignScore:
    """Read foreign logs (or a native RunLog folder), score them against the setup, and write
    the RunLog and ScoreCard to ``out_dir`` when given.

    Args: as :func:`mrscore.adapters.ingest.ingest` (``options`` too); ``setup`` is a setup, a
    reference id or a setup file; ``profile`` a profile, a shipped profile's name or a profile
    file; ``runlog_dir`` a RunLog folder scored as it is (nothing else may be given then).
    Findings about the logs (pose jumps, poses out of the plane) are
    :class:`~mrscore.adapters.poses.AdapterWarning` warnings; ``strict`` makes
    the first of them an error, raised before anything is written.

    Raises:
        MrscoreError: any input cannot be read or scored (one line); with ``strict``, a
            warning about the logs.
    """
    from mrscore.scoring.score import score_run, write_scorecard

    out = None if out_dir is None else Path(out_dir)
    if out is not None:
        check_out_dir(out, scoring_runlog=None if runlog_dir is None else Path(runlog_dir))
    from mrscore.setups.registry import load_setup

    the_setup = load_setup(setup) if isinstance(setup, str) else setup
    prof: AdapterProfile | None
    if isinstance(profile, str | Path):
        from mrscore.adapters.profile import load_profile

        prof = load_profile(profile)
    else:
        prof = profile  # None, or already a profile
    if runlog_dir is not None and (maps or trajectories or bags or files_dir is not None):
        raise AdapterError(
            "--runlog: a RunLog is scored as it is; do not give maps, trajectories, bags or "
            "a folder with it"
        )
    caught: list[warnings.WarningMessage] = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", AdapterWarning)
            if runlog_dir is not None:
                # The on-disk RunLog (and pyarrow) only when one is read or written.
                from mrscore.runlog.io import read_runlog

                runlog = read_runlog(Path(runlog_dir))
            else:
                runlog = ingest(
                    the_setup,
                    maps=maps,
                    trajectories=trajectories,
                    bags=bags,
                    profile=prof,
                    files_dir=files_dir,
                    options=options,
                )
            card = score_run(runlog, the_setup)
            _warn_about_card(card, None if runlog_dir is None else Path(runlog_dir))
    finally:
        if not strict:  # passed on to the caller as they were raised
            for w in caught:
                warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    found = [w for w in caught if issubclass(w.category, AdapterWarning)]
    if strict and found:
        more = f" (and {len(found) - 1} more warning(s))" if len(found) > 1 else ""
        raise AdapterError(f"{found[0].message}{more}; --strict treats warnings as errors")
    written: tuple[Path, ...] = ()
    if out is not None:
        written = _write_out(out, runlog if runlog_dir is None else None, card, write_scorecard)
    return ForeignScore(runlog=runlog, card=card, out_dir=out, written=written)



#: ``mrscore.score_files``: the public API's name of :func:`score_foreign` (``docs/api.md``).
score_files = score_foreign

def _warn_about_card(card: ScoreCard, runlog_dir: Path | None) -> None:
    """Warnings a user should read beside the scores: what the inputs did not define, a map
    that is probably in the wrong frame, and a stored ScoreCard of the run computed under an
    older metric definition."""
    from mrscore.metrics.catalog import outdated_note

    if card.status == "unknown":
        warnings.warn(
            AdapterWarning(
                "the run has no map: only the exploration cost and the per-robot distances are "
                "scored, every map metric is null; give --map, or a bag with the map topics"
            ),
            stacklevel=2,
        )
    error = card.metrics.get("map_error")
    explored = card.metrics.get("explored_area")
    outside = None if error is None else error.provenance.get("outside_cells")
    if explored is not None and explored.value == 0:
        end = explored.provenance.get("end_map", "the end map")
        message = (
            f"the map ({end}) lies entirely outside the ground truth ({outside} known cells, "
            "every one an error): check its frame and origin, or give --align auto"
            if outside
            else f"the map ({end}) knows no cell of the terrain: check that it is the explored "
            "map and how its cells are read (mode, negate, free_thresh, occupied_thresh)"
        )
        warnings.warn(AdapterWarning(message), stacklevel=2)
    if runlog_dir is None:
        return
    from mrscore.scoring.score import read_scorecard

    for stored in (runlog_dir / "scorecard.json", runlog_dir.parent / "scorecard.json"):
        if not stored.is_file():
            continue
        try:
            note = outdated_note(read_scorecard(stored))
        except MrscoreError:
            continue  # an unreadable old card changes nothing about the new scores
        if note is not None:
            warnings.warn(AdapterWarning(f"{stored}: {note}"), stacklevel=2)
        return


#: What ``score --out DIR`` writes into ``DIR``.
OUT_ENTRIES = ("runlog", "scorecard.json")


def check_out_dir(out: Path, *, scoring_runlog: Path | None = None) -> None:
    """Refuse an ``--out`` folder that holds a scored run already or cannot be written,
    before anything is read or written (a scored run is never overwritten, as ``mrscore
    run`` never overwrites its results). ``scoring_runlog``: the RunLog folder scored as it
    is, which may be ``out/runlog`` itself (only the ScoreCard is written then).

    Raises:
        AdapterError: one line naming the folder and what to do.
    """
    from mrscore._atomic import unwritable_reason

    if out.exists() and not out.is_dir():
        raise AdapterError(f"--out = {str(out)!r}: is a file, not a folder; give a folder path")
    entries = list(OUT_ENTRIES)
    if scoring_runlog is not None and (out / "runlog").resolve() == scoring_runlog.resolve():
        entries.remove("runlog")
    taken = [name for name in entries if (out / name).exists() or (out / name).is_symlink()]
    if taken:
        raise AdapterError(
            f"{out}: already holds {' and '.join(taken)} of a scored run and is never "
            "overwritten; give another --out folder (or remove them first)"
        )
    reason = unwritable_reason(out)
    if reason is not None:
        raise AdapterError(f"{out}: --out folder: {reason}; give a folder you may write to")


def _write_out(
    out: Path, runlog: RunLog | None, card: ScoreCard, write_scorecard: Any
) -> tuple[Path, ...]:
    """Write the RunLog (when given) and the ScoreCard into ``out``, both or neither; returns
    what was written."""
    import shutil

    written: list[Path] = []
    made = not out.exists()
    target = out
    try:
        out.mkdir(parents=True, exist_ok=True)
        if runlog is not None:
            from mrscore.runlog.io import write_runlog

            target = out / "runlog"
            written.append(write_runlog(runlog, target))
        target = out / "scorecard.json"
        written.append(write_scorecard(card, target))
    except BaseException as exc:
        for path in written:
            shutil.rmtree(path, ignore_errors=True)
        if made:
            shutil.rmtree(out, ignore_errors=True)
        if not isinstance(exc, OSError):
            raise
        what = exc.strerror or type(exc).__name__
        raise AdapterError(
            f"{target}: cannot be written ({what}); nothing was written to {out}: give an --out "
            "folder you may write to, on a disk with room"
        ) from None
    return tuple(written)


def summary_json(result: ForeignScore) -> dict[str, Any]:
    """The ``--json`` object: ids, status, every metric's value (null with a reason)."""
    card = result.card
    notes = result.runlog.meta.notes
    return {
        "run_id": card.run_id,
        "setup_id": card.setup_id,
        "setup_hash": card.setup_hash,
        "status": card.status,
        "metrics": {name: mv.value for name, mv in card.metrics.items()},
        "units": {name: mv.unit for name, mv in card.metrics.items()},
        "reasons": {name: mv.reason for name, mv in card.metrics.items() if mv.reason is not None},
        "robots": list(result.runlog.meta.robots),
        "clock": result.runlog.meta.clock,
        "alignment": notes.get("alignment"),
        "map_time_known": notes.get("map_time_known", True),
        "out": None if result.out_dir is None else str(result.out_dir),
    }


__all__ = [
    "ForeignScore",
    "parse_align",
    "score_files",
    "score_foreign",
    "split_robot",
    "summary_json",
]
