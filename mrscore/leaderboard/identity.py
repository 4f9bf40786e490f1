"""The rules that make every run of a bundle one run of the protocol, counted once: a simulated
run is run ``i`` of its setup's protocol with the protocol's seed ``i`` (no picking the best of
many seeds), and no run is another one again (the same seed and run index, or, where noise or
real robots make every run unique, the same data files or trajectories)."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from mrscore.errors import problem
from mrscore.leaderboard.archive import MANIFEST_FILE
from mrscore.leaderboard.findings import Findings
from mrscore.spec.bundle import BundleEntry, BundleManifest
from mrscore.spec.setup import Setup

if TYPE_CHECKING:
    from mrscore.runlog.model import RunLog
    from mrscore.spec.runlog import RunMeta


def check_protocol_seed(entry: BundleEntry, meta: RunMeta, setup: Setup,
                        min_runs: int | None, found: Findings) -> None:
    """A simulated run must be one of the protocol's runs: run index ``i`` below the number
    of runs asked for, made with ``protocol.seed_for(i)``; otherwise a submitter could run many
    seeds and keep the best."""
    assert entry.runlog is not None
    path = f"{entry.runlog}/runlog.json"
    runs = max(setup.protocol.runs, min_runs or 0)
    index, seed = meta.run_index, meta.seed
    if meta.status == "foreign":
        # Converted logs would dodge both the seed rule and the re-reading of the raw files.
        found.add("seed_mismatch", entry.runlog, problem(
            path, "status", meta.status, "is a RunLog converted from foreign logs, which has "
            "no seed", "bundle the raw logs instead (a runs file for 'mrscore leaderboard "
            "pack')"))
        return
    if index is None or not 0 <= index < runs:
        found.add("seed_mismatch", entry.runlog, problem(
            path, "run_index", index,
            f"is not one of the {runs} runs of the protocol of {entry.setup_id} "
            f"(0 to {runs - 1})", "submit the protocol's runs ('mrscore run' without --runs "
            "or --seed)"))
        return
    expected = setup.protocol.seed_for(index)
    if seed != expected:
        found.add("seed_mismatch", entry.runlog, problem(
            path, "seed", seed,
            f"is not the protocol's seed {expected} of run {index} of {entry.setup_id}",
            "rerun with the setup's seeds ('mrscore run' without --seed)"))


def _trajectory_digest(runlog: RunLog) -> str | None:
    """SHA-256 of every trajectory array of a run (robots and pose sources in sorted order);
    None when the run has no trajectory."""
    import numpy as np

    h = hashlib.sha256()
    n = 0
    for robot in sorted(runlog.trajectories):
        for source in sorted(runlog.trajectories[robot]):
            t = runlog.trajectories[robot][source]
            h.update(f"{robot}\0{source}\0{len(t)}\0".encode())
            for a in (t.t_s, t.xy_m, t.yaw_rad):
                h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
            n += 1
    return h.hexdigest() if n else None


def _raw_digest(entry: BundleEntry, hashes: dict[str, str], images: Sequence[str]) -> str | None:
    """SHA-256 over the hashes of an entry's raw files: a RunLog's data files (by their path in
    the run folder; ``runlog.json`` left out, as it carries the ids a copy would change), or
    every file of foreign logs and the map ``images`` they name. None when the entry names no
    listed data file."""
    if entry.runlog is not None:
        prefix = entry.runlog + "/"
        items = sorted((p[len(prefix):], d) for p, d in hashes.items()
                       if p.startswith(prefix) and p != prefix + "runlog.json")
    else:
        assert entry.foreign is not None
        rels = [*entry.paths(), *images]
        paths: set[str] = set()
        for rel in rels:
            paths.update(p for p in hashes if p == rel or p.startswith(rel + "/"))
        items = sorted(("", hashes[p]) for p in paths)
    if not items:
        return None
    return hashlib.sha256(json.dumps(items).encode()).hexdigest()


def _seeded_noise(setup: Setup) -> bool:
    """Whether the seed changes a simulated run of ``setup``: its lasers or odometry are noisy.
    (On a noise-free setup a deterministic algorithm repeats itself under every seed.)"""
    return any(
        t.laser.range_noise_std_m > 0
        or t.odometry_noise.position_std_m > 0
        or t.odometry_noise.rotation_std_rad > 0
        for t in setup.robot_types
    )


@dataclass(frozen=True)
class Identity:
    """What tells a run from a copy of another (kept instead of the RunLog, which can be
    large): its seed and run index (simulated runs), and digests of its raw data files and of
    its trajectories (compared where the setup's noise, or real robots, make them unique)."""

    seed: tuple[str, int | None, int | None] | None
    raw: str | None
    trajectories: str | None
    unique_data: bool


def identity_of(entry: BundleEntry, setup: Setup, runlog: RunLog, hashes: dict[str, str],
                images: Sequence[str] = ()) -> Identity:
    """The identity of a rescored run (``hashes``: the manifest's SHA-256 by bundle path;
    ``images``: the bundle paths of the images its foreign maps name)."""
    seed = None
    if entry.runlog is not None:
        seed = (entry.setup_id, runlog.meta.seed, runlog.meta.run_index)
    return Identity(seed=seed, raw=_raw_digest(entry, hashes, images),
                    trajectories=_trajectory_digest(runlog),
                    unique_data=entry.foreign is not None or _seeded_noise(setup))


def refuse_same_runs(manifest: BundleManifest, identities: dict[str, Identity],
                     found: Findings) -> None:
    """Refuse runs that are one run counted twice; copies would otherwise pass as independent
    runs and shrink every interval to nothing. Always refused: the same seed and run index of
    one setup, and foreign logs with the same files or trajectories. Simulated runs with the
    same data files or trajectories are refused where the setup's noise makes every seed give
    another run."""
    seen: dict[tuple[str, object], str] = {}

    def once(key: tuple[str, object], entry: BundleEntry, what: str) -> bool:
        first = seen.setdefault(key, entry.run_id)
        if first == entry.run_id:
            return True
        found.add("duplicate_run", entry.runlog or entry.run_id, problem(
            MANIFEST_FILE, f"entries[{entry.run_id}]", entry.runlog or entry.run_id,
            f"is run {first!r} again ({what})",
            "submit every run once; each must be a run of its own"))
        return False

    for entry in manifest.entries:
        ident = identities.get(entry.run_id)
        if ident is None:
            continue
        if ident.seed is not None:
            setup_id, seed, index = ident.seed
            if not once(("seed", ident.seed), entry,
                        f"seed {seed} and run index {index} of {setup_id}"):
                continue
        if not ident.unique_data:
            continue
        what = ("foreign logs" if entry.foreign is not None
                else f"under another seed of a setup with noise, {entry.setup_id}")
        if ident.raw is not None and not once(("raw", ident.raw), entry,
                                              f"the same data files, {what}"):
            continue
        if ident.trajectories is not None:
            once(("trajectories", ident.trajectories), entry, f"the same trajectories, {what}")



__all__ = ["Identity", "check_protocol_seed", "identity_of", "refuse_same_runs"]
