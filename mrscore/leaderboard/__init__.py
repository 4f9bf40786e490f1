"""Leaderboard submissions: bundles (``manifest.json`` with SHA-256 hashes, raw logs, claimed
scores), their safe opening and verification, and the static leaderboard site."""

from mrscore.leaderboard.archive import BundleLimits, UnsafeBundleError, open_bundle
from mrscore.leaderboard.check import VerifiedBundle, check_bundle, verify_bundle
from mrscore.leaderboard.pack import make_metadata, pack
from mrscore.leaderboard.site import build_site, read_site
from mrscore.spec.bundle import (
    BundleEntry,
    BundleManifest,
    BundleMetadata,
    CheckProblem,
    CheckReport,
)

__all__ = [
    "BundleEntry",
    "BundleLimits",
    "BundleManifest",
    "BundleMetadata",
    "CheckProblem",
    "CheckReport",
    "UnsafeBundleError",
    "VerifiedBundle",
    "build_site",
    "check_bundle",
    "make_metadata",
    "open_bundle",
    "pack",
    "read_site",
    "verify_bundle",
]
