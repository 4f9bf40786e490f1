"""Checking a submission bundle: it opens safely, its manifest follows the format, every file
is there with its size and SHA-256, the files the raw logs name stay inside the bundle, every
setup is a reference setup in its current version with enough runs, and every run, read again
from its raw data and rescored (:mod:`mrscore.leaderboard.rescore`), is one run of the protocol
counted once (:mod:`mrscore.leaderboard.identity`). A check never raises for a bad bundle; it
reports every problem it finds."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from mrscore.errors import BundleError, MrscoreError, problem
from mrscore.leaderboard.archive import (
    DEFAULT_LIMITS,
    MANIFEST_FILE,
    BundleLimits,
    UnsafeBundleError,
    file_sha256,
    open_bundle,
    plain_member_path,
    referenced_path,
    scan_folder,
)
from mrscore.leaderboard.findings import Findings
from mrscore.leaderboard.identity import (
    Identity,
    check_protocol_seed,
    identity_of,
    refuse_same_runs,
)
from mrscore.leaderboard.rescore import rescore_entry
from mrscore.spec.bundle import BundleEntry, BundleManifest, CheckReport
from mrscore.spec.scorecard import ScoreCard
from mrscore.spec.setup import Setup

if TYPE_CHECKING:
    from mrscore.setups.registry import SetupDatabase


@dataclass
class VerifiedBundle:
    """A checked bundle: the report and, when it is ok, what the leaderboard shows.

    Attributes:
        report: the check's report.
        manifest: the manifest (``None`` if it could not be read).
        cards: the recomputed ScoreCards by run id.
        setups: the reference setups by id.
    """

    report: CheckReport
    manifest: BundleManifest | None = None
    cards: dict[str, ScoreCard] = field(default_factory=dict)
    setups: dict[str, Setup] = field(default_factory=dict)


def _load_manifest(root: Path, found: Findings) -> BundleManifest | None:
    from mrscore.spec.loader import load_document
    from mrscore.spec.problems import DocumentError

    path = root / MANIFEST_FILE
    shown = f"{found.bundle.name}/{MANIFEST_FILE}"
    if not path.is_file():
        found.add("manifest_missing", MANIFEST_FILE, problem(
            shown, None, None, "is missing", "pack the bundle with 'mrscore leaderboard pack'"))
        return None
    try:
        doc = load_document(path)
    except DocumentError as exc:
        for p in exc.problems:
            found.add("manifest_invalid", MANIFEST_FILE,
                      p.line().replace(str(path), shown))
        return None
    except MrscoreError as exc:
        found.add("manifest_invalid", MANIFEST_FILE, str(exc).replace(str(path), shown))
        return None
    if not isinstance(doc, BundleManifest):
        found.add("manifest_invalid", MANIFEST_FILE, problem(
            shown, "kind", getattr(doc, "kind", None), "is not a bundle manifest",
            "set kind: bundle"))
        return None
    return doc


def _check_files(root: Path, manifest: BundleManifest, found: Findings) -> set[str]:
    """Hash every file; return the listed files that are intact."""
    present = {p for p in scan_folder(root) if p != MANIFEST_FILE}
    intact: set[str] = set()
    listed: set[str] = set()
    for f in manifest.files:
        if plain_member_path(f.path) is None:
            found.add("unsafe_path", f.path, problem(
                MANIFEST_FILE, "files.path", f.path,
                "is not a plain relative path inside the bundle",
                "list files relative to the bundle root without '..' or './'"))
            continue
        listed.add(f.path)
        if f.path not in present:
            found.add("file_missing", f.path, problem(
                MANIFEST_FILE, "files.path", f.path, "is listed but not in the bundle",
                "add the file or remove it from the manifest"))
            continue
        actual = root / f.path
        size = actual.stat().st_size
        if size != f.size_bytes:
            found.add("size_mismatch", f.path, problem(
                f.path, "size_bytes", size, f"differs from the manifest's {f.size_bytes}",
                "repack the bundle; the file changed after packing"))
            continue
        digest = file_sha256(actual)
        if digest != f.sha256:
            found.add("hash_mismatch", f.path, problem(
                f.path, "sha256", digest, f"differs from the manifest's {f.sha256}",
                "repack the bundle; the file changed after packing"))
            continue
        intact.add(f.path)
    for extra in sorted(present - listed):
        found.add("file_extra", extra, problem(
            extra, None, None, "is in the bundle but not in the manifest",
            "remove it or repack the bundle"))
    return intact


def _entry_intact(entry: BundleEntry, intact: set[str], listed: set[str],
                  found: Findings) -> bool:
    ok = True
    for rel in entry.paths():
        if plain_member_path(rel) is None:
            found.add("unsafe_path", rel, problem(
                MANIFEST_FILE, f"entries[{entry.run_id}]", rel,
                "is not a plain relative path inside the bundle",
                "give paths relative to the bundle root without '..'"))
            ok = False
            continue
        is_bag_folder = (entry.foreign is not None and rel in entry.foreign.bags
                         and rel not in listed)
        if (entry.runlog is not None and rel == entry.runlog) or is_bag_folder:
            inside = {p for p in listed if p.startswith(rel + "/")}
            if is_bag_folder:
                if not inside:
                    found.add("file_missing", rel, problem(
                        MANIFEST_FILE, f"entries[{entry.run_id}].foreign.bags", rel,
                        "is not a file or folder of the bundle", "add the bag to the bundle"))
                    ok = False
                elif not inside <= intact:
                    ok = False
                continue
            if f"{rel}/runlog.json" not in inside:
                found.add("file_missing", rel, problem(
                    MANIFEST_FILE, f"entries[{entry.run_id}].runlog", rel,
                    "is not a RunLog folder of the bundle (no runlog.json listed)",
                    "point at the folder holding runlog.json"))
                ok = False
            elif not inside <= intact:
                ok = False
        elif rel not in listed:
            found.add("file_missing", rel, problem(
                MANIFEST_FILE, f"entries[{entry.run_id}]", rel, "is not a file of the bundle",
                "add it to the bundle and the manifest's files"))
            ok = False
        elif rel not in intact:
            ok = False
    return ok


def _referenced(path: str, field_name: str, ref: object, listed: set[str],
                found: Findings) -> str | None:
    """The bundle path of a file named inside a foreign log, which must be a listed file of
    the bundle (None, with the finding, when it is not)."""
    target = referenced_path(path, ref)
    if target is None or target not in listed:
        found.add("unsafe_reference", path, problem(
            path, field_name, ref, "names a file that is not one of the bundle's listed files",
            "store the file in the bundle and name it by a relative path"))
        return None
    return target


def _foreign_references(entry: BundleEntry, root: Path, listed: set[str],
                        found: Findings) -> list[str] | None:
    """Foreign logs name other files inside themselves (a map YAML its image, a ROS 2 bag's
    metadata its storage files); the readers would follow those names anywhere, so every one
    must stay inside the bundle before a reader sees it. Returns the map images (None when a
    reference fails)."""
    from mrscore.spec.loader import read_mapping

    assert entry.foreign is not None
    ok = True
    images = []
    for _, m in entry.foreign.map_files():
        try:
            doc = read_mapping(root / m)
        except MrscoreError as exc:
            found.add_error("raw_data_invalid", m, exc, root)
            ok = False
            continue
        image = _referenced(m, "image", doc.get("image"), listed, found)
        ok &= image is not None
        if image is not None:
            images.append(image)
    for b in entry.foreign.bags:
        meta_path = root / b / "metadata.yaml"
        if not meta_path.is_file():
            continue
        try:
            doc = read_mapping(meta_path)
        except MrscoreError as exc:
            found.add_error("raw_data_invalid", b, exc, root)
            ok = False
            continue
        info = doc.get("rosbag2_bagfile_information")
        info = info if isinstance(info, dict) else {}
        names = list(info.get("relative_file_paths") or [])
        names += [f.get("path") for f in info.get("files") or [] if isinstance(f, dict)]
        bag_meta = f"{b}/metadata.yaml"
        for name in names:
            ok &= _referenced(bag_meta, "relative_file_paths", name, listed, found) is not None
    return images if ok else None


def verify_bundle(
    path: Path,
    *,
    registry: SetupDatabase | None = None,
    min_runs: int | None = None,
    limits: BundleLimits = DEFAULT_LIMITS,
) -> VerifiedBundle:
    """Check bundle ``path`` and keep what a leaderboard needs (see :func:`check_bundle`)."""
    path = Path(path)
    found = Findings(path)
    result = VerifiedBundle(report=CheckReport(ok=False, bundle=str(path)))
    try:
        with open_bundle(path, limits) as root:
            manifest = _load_manifest(root, found)
            if manifest is not None:
                result.manifest = manifest
                _check_contents(root, manifest, found, result, registry, min_runs)
    except UnsafeBundleError as exc:
        found.add(exc.code, path.name, str(exc))
    except BundleError as exc:
        found.add("not_a_bundle", path.name, str(exc))
    m = result.manifest
    result.report = CheckReport(
        ok=not found.items,
        bundle=str(path),
        algorithm=m.metadata.algorithm if m else None,
        version=m.metadata.version if m else None,
        runs=len(m.entries) if m else 0,
        runs_rescored=len(result.cards),
        runs_foreign=sum(e.foreign is not None for e in m.entries) if m else 0,
        setups=dict(sorted(Counter(e.setup_id for e in m.entries).items())) if m else {},
        problems=found.items,
    )
    if found.items:
        result.cards = {}
    return result


def _reference_setups(manifest: BundleManifest, registry: SetupDatabase | None,
                      found: Findings) -> dict[str, Setup | None]:
    """The reference setup of every setup id of the entries (None: not in the database)."""
    from mrscore.setups.registry import default_registry

    reg = registry if registry is not None else default_registry()
    setups: dict[str, Setup | None] = {}
    for setup_id in dict.fromkeys(e.setup_id for e in manifest.entries):
        try:
            setups[setup_id] = reg.get(setup_id)
        except MrscoreError as exc:
            setups[setup_id] = None
            found.add("unknown_setup", MANIFEST_FILE, problem(
                MANIFEST_FILE, "entries.setup_id", setup_id,
                f"is not in the reference database ({exc})",
                "submit runs of reference setups ('mrscore setups list')"))
    return setups


def _run_counts(manifest: BundleManifest, setups: dict[str, Setup | None],
                min_runs: int | None, found: Findings) -> None:
    """Every reference setup needs ``min_runs`` runs, by default its protocol's."""
    counts = Counter(e.setup_id for e in manifest.entries)
    for setup_id, n in sorted(counts.items()):
        setup = setups.get(setup_id)
        if setup is None:
            continue
        needed = min_runs if min_runs is not None else setup.protocol.runs
        if n < needed:
            found.add("too_few_runs", MANIFEST_FILE, problem(
                MANIFEST_FILE, "entries", setup_id,
                f"has {n} run{'s' if n != 1 else ''}, fewer than the {needed} required",
                f"submit at least {needed} runs of every setup"))


def _check_contents(
    root: Path,
    manifest: BundleManifest,
    found: Findings,
    result: VerifiedBundle,
    registry: SetupDatabase | None,
    min_runs: int | None,
) -> None:
    from mrscore.spec.hashing import setup_hash

    intact = _check_files(root, manifest, found)
    listed = {f.path for f in manifest.files}
    setups = _reference_setups(manifest, registry, found)
    hashes = {sid: setup_hash(s) for sid, s in setups.items() if s is not None}
    _run_counts(manifest, setups, min_runs, found)
    identities: dict[str, Identity] = {}
    file_hashes = {f.path: f.sha256 for f in manifest.files}
    for entry in manifest.entries:
        setup = setups.get(entry.setup_id)
        if setup is None:
            continue
        result.setups[entry.setup_id] = setup
        if entry.setup_hash != hashes[entry.setup_id]:
            found.add("setup_hash_mismatch", MANIFEST_FILE, problem(
                MANIFEST_FILE, f"entries[{entry.run_id}].setup_hash", entry.setup_hash,
                f"differs from the reference setup's {hashes[entry.setup_id]}",
                "rerun on the current version of the setup"))
            continue
        if not _entry_intact(entry, intact, listed, found):
            continue
        images: list[str] = []
        if entry.foreign is not None:
            named = _foreign_references(entry, root, listed, found)
            if named is None:
                continue
            images = named
        rescored = rescore_entry(entry, root, setup, found)
        if rescored is None:
            continue
        runlog, result.cards[entry.run_id] = rescored
        if entry.runlog is not None:
            check_protocol_seed(entry, runlog.meta, setup, min_runs, found)
        identities[entry.run_id] = identity_of(entry, setup, runlog, file_hashes, images)
    refuse_same_runs(manifest, identities, found)


def check_bundle(
    path: Path,
    *,
    registry: SetupDatabase | None = None,
    min_runs: int | None = None,
    limits: BundleLimits = DEFAULT_LIMITS,
) -> CheckReport:
    """Verify a submission bundle; never raises for a bad bundle, reports it.

    Checks, in order: the bundle opens safely (paths, links, sizes: see
    :mod:`mrscore.leaderboard.archive`); the manifest follows spec v1; every file's size and
    SHA-256 match and no file is missing or extra; every setup id is in the reference database
    and every setup hash matches it; every setup has at least ``min_runs`` runs (default: the
    setup's ``protocol.runs``); the scores recomputed from the raw logs with ``score_run``
    equal the claimed ones within a relative 1e-9 (``None`` equals only ``None``); every
    simulated run is run ``i`` of the protocol with seed ``protocol.seed_for(i)`` (foreign
    logs have no seed and are counted in ``runs_foreign``); no run is another counted twice
    (the same seed and run index, or, where noise or real robots make runs unique, the same
    data files or trajectories).

    Args:
        path: a bundle folder, ``.zip`` or ``.tar.gz``.
        registry: the reference database (default: the shipped one).
        min_runs: a stated minimum of runs per setup instead of each setup's protocol.
        limits: size bounds.

    Returns:
        The report: ``ok`` and one problem (code, file, one-line message) per finding.
    """
    return verify_bundle(path, registry=registry, min_runs=min_runs, limits=limits).report



__all__ = ["VerifiedBundle", "check_bundle", "verify_bundle"]
