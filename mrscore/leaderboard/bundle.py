"""Leaderboard submission bundles, by the names they have always been imported by.

A bundle is a folder, a ``.zip`` or a ``.tar.gz`` holding ``manifest.json`` (kind ``bundle``,
spec version 1) and the raw data of every run: a RunLog folder, or foreign logs with the
adapter profile that reads them. The manifest lists a SHA-256 for every other file and, per
run, the claimed scores. ``check_bundle`` trusts none of it: it re-hashes every file, checks
the setups against the reference database and recomputes every score from the raw logs.

The parts live in modules of their own: the models in :mod:`mrscore.spec.bundle`,
packing in :mod:`mrscore.leaderboard.pack`, the check in :mod:`mrscore.leaderboard.check`
(with :mod:`mrscore.leaderboard.identity` and :mod:`mrscore.leaderboard.rescore`), the safe
opening of archives in :mod:`mrscore.leaderboard.archive`.
"""

from __future__ import annotations

from mrscore.leaderboard.archive import file_sha256
from mrscore.leaderboard.check import VerifiedBundle, check_bundle, verify_bundle
from mrscore.leaderboard.pack import (
    check_new_bundle,
    claims_of,
    finish_bundle,
    make_metadata,
    pack,
    staged_bundle,
    write_manifest,
)
from mrscore.leaderboard.rescore import SCORE_ABS_TOL, SCORE_REL_TOL, ingest_foreign
from mrscore.spec.bundle import (
    BundleEntry,
    BundleFile,
    BundleManifest,
    BundleMetadata,
    CheckProblem,
    CheckReport,
    ClaimedScore,
    ForeignLogs,
    ForeignMap,
    ForeignTrajectory,
    RelPath,
    RunId,
    Sha256,
    Text,
)

__all__ = [
    "SCORE_ABS_TOL",
    "SCORE_REL_TOL",
    "BundleEntry",
    "BundleFile",
    "BundleManifest",
    "BundleMetadata",
    "CheckProblem",
    "CheckReport",
    "ClaimedScore",
    "ForeignLogs",
    "ForeignMap",
    "ForeignTrajectory",
    "RelPath",
    "RunId",
    "Sha256",
    "Text",
    "VerifiedBundle",
    "check_bundle",
    "check_new_bundle",
    "claims_of",
    "file_sha256",
    "finish_bundle",
    "ingest_foreign",
    "make_metadata",
    "pack",
    "staged_bundle",
    "verify_bundle",
    "write_manifest",
]
