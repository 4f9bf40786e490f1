"""Rescoring a bundle's runs: the raw data of an entry (a RunLog folder, or foreign logs read
again through the adapters, as ``mrscore score`` reads them) scored afresh with ``score_run``,
and the scores claimed in the manifest compared with the recomputed ones."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

from mrscore.errors import MrscoreError, problem
from mrscore.leaderboard.archive import MANIFEST_FILE
from mrscore.leaderboard.findings import Findings
from mrscore.spec.bundle import BundleEntry, ForeignLogs, is_profile_path
from mrscore.spec.scorecard import ScoreCard
from mrscore.spec.setup import Setup

if TYPE_CHECKING:
    from mrscore.adapters.profile import AdapterProfile
    from mrscore.runlog.model import RunLog

#: Claimed and recomputed scores must agree within this relative tolerance.
SCORE_REL_TOL = 1e-9
#: ... or within this absolute one (for scores that are exactly zero).
SCORE_ABS_TOL = 1e-12


def same_score(a: float | None, b: float | None) -> bool:
    """Whether a claimed and a recomputed value agree: within the tolerances above; ``None``
    (undefined) equals only ``None`` and NaN only NaN."""
    if a is None or b is None:
        return a is None and b is None
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return math.isclose(a, b, rel_tol=SCORE_REL_TOL, abs_tol=SCORE_ABS_TOL)


def load_bundle_profile(profile: str, root: Path) -> AdapterProfile:
    """The adapter profile an entry names: a profile file of the bundle under ``root``, or a
    shipped profile, by name only (a name never reaches a file of the current folder).

    Raises:
        MrscoreError: the profile cannot be read, or the name is no shipped profile (one line).
    """
    from mrscore.adapters.profile import load_profile, profile_names
    from mrscore.errors import AdapterError
    from mrscore.resources import data_dir

    if is_profile_path(profile):
        return load_profile(root / profile)
    if profile in profile_names():
        return load_profile(data_dir("adapters") / f"{profile}.yaml")
    msg = (f"profile = {profile!r}: is not a shipped profile; use one of "
           f"{', '.join(profile_names())}, or a profile file in the bundle")
    raise AdapterError(msg)


def ingest_foreign(foreign: ForeignLogs, root: Path, setup: Setup) -> RunLog:
    """The RunLog of foreign logs stored under ``root``, read as ``mrscore score`` reads them
    (:func:`mrscore.adapters.ingest.ingest` with the entry's options and the profile of
    :func:`load_bundle_profile`).

    Raises:
        MrscoreError: the logs or the profile cannot be read (one line).
    """
    from mrscore.adapters.ingest import IngestOptions, ingest

    profile = None if foreign.profile is None else load_bundle_profile(foreign.profile, root)
    return ingest(
        setup,
        maps=[(robot, root / p) for robot, p in foreign.map_files()],
        trajectories=[(t.robot, root / t.path) for t in foreign.trajectories],
        bags=[root / b for b in foreign.bags],
        profile=profile,
        options=IngestOptions(
            align=foreign.align,
            clock=foreign.clock,
            trajectory_format=foreign.trajectory_format,
            trajectory_source=foreign.pose_source,
            allow_unsorted=foreign.allow_unsorted,
            kitti_rate_hz=foreign.kitti_rate_hz,
        ),
    )


def _read_raw(entry: BundleEntry, root: Path, setup: Setup) -> RunLog:
    if entry.runlog is not None:
        from mrscore.runlog.io import read_runlog

        return read_runlog(root / entry.runlog)
    assert entry.foreign is not None
    return ingest_foreign(entry.foreign, root, setup)


def rescore_entry(
    entry: BundleEntry, root: Path, setup: Setup, found: Findings
) -> tuple[RunLog, ScoreCard] | None:
    """The RunLog read from the entry's raw data and its recomputed ScoreCard (None, with
    the findings, when they cannot be read or scored); the claims are compared
    (:func:`compare_claims`)."""
    from mrscore.scoring.score import score_run

    where = entry.runlog or entry.run_id
    try:
        runlog = _read_raw(entry, root, setup)
    except MrscoreError as exc:
        found.add_error("raw_data_invalid", where, exc, root)
        return None
    except Exception as exc:  # untrusted bytes: any reader failure is the bundle's problem
        found.add("raw_data_invalid", where, problem(
            where, None, None, f"cannot be read ({type(exc).__name__}: {exc})",
            "repack the bundle from the original run"))
        return None
    if entry.runlog is not None and runlog.meta.setup_id != entry.setup_id:
        found.add("run_mismatch", where, problem(
            f"{where}/runlog.json", "setup_id", runlog.meta.setup_id,
            f"differs from the manifest's {entry.setup_id!r}", "repack the bundle"))
        return None
    try:
        card: ScoreCard = score_run(runlog, setup)
    except MrscoreError as exc:
        found.add_error("scoring_failed", where, exc, root)
        return None
    except Exception as exc:  # same reason as above: the raw data are untrusted
        found.add("scoring_failed", where, problem(
            where, None, None, f"cannot be scored ({type(exc).__name__}: {exc})",
            "check the raw logs with 'mrscore validate'"))
        return None
    compare_claims(entry, card, found)
    return runlog, card


def compare_claims(entry: BundleEntry, card: ScoreCard, found: Findings) -> None:
    """Report every claim of ``entry`` (status, and per metric its definition version and
    value) that the recomputed ``card`` does not bear out."""
    where = entry.runlog or entry.run_id
    if card.status != entry.status:
        found.add("status_mismatch", where, problem(
            MANIFEST_FILE, f"entries[{entry.run_id}].status", entry.status,
            f"but the recomputed status is {card.status!r}", "repack the bundle"))
    for name, claim in sorted(entry.claimed.items()):
        got = card.metrics.get(name)
        field_name = f"entries[{entry.run_id}].claimed.{name}"
        if got is None:
            found.add("score_missing", where, problem(
                MANIFEST_FILE, field_name, claim.value,
                "is not a metric the scorer computes (retired or renamed since the claim was "
                "made, or unknown)", "claim only metrics of this mrscore version"))
        elif got.version != claim.version:
            older = claim.version < got.version
            why = "was computed under an older definition; " if older else ""
            found.add("metric_version_mismatch", where, problem(
                MANIFEST_FILE, f"{field_name}.version", claim.version,
                f"{why}this mrscore computes version {got.version}",
                "rescore the run with the current mrscore and repack"))
        elif not same_score(claim.value, got.value):
            found.add("score_mismatch", where, problem(
                MANIFEST_FILE, f"{field_name}.value", claim.value,
                f"differs from the value recomputed from the raw logs, {got.value!r}",
                "claim the scores 'mrscore score' computes"))


__all__ = [
    "SCORE_ABS_TOL",
    "SCORE_REL_TOL",
    "compare_claims",
    "ingest_foreign",
    "load_bundle_profile",
    "rescore_entry",
    "same_score",
]
