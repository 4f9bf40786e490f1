"""Leaderboard submission bundles: the manifest model, ``pack`` and ``check_bundle``.

A bundle is a folder, a ``.zip`` or a ``.tar.gz`` holding ``manifest.json`` (kind ``bundle``,
spec version 1) and the raw data of every run: a RunLog folder, or foreign logs with the
adapter profile that reads them. The manifest lists a SHA-256 for every other file and, per
run, the claimed scores. ``check_bundle`` trusts none of it: it re-hashes every file, checks
the setups against the reference database and recomputes every score from the raw logs.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import posixpath
import re
import shutil
import tarfile
import tempfile
import zipfile
from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Literal

from pydantic import BaseModel, Field, field_validator, model_validator

from mrscore import __version__
from mrscore._atomic import atomic_file
from mrscore.errors import BundleError, MrscoreError, problem
from mrscore.leaderboard.archive import (
    DEFAULT_LIMITS,
    MANIFEST_FILE,
    BundleLimits,
    UnsafeBundleError,
    is_archive,
    open_bundle,
    safe_member_path,
    scan_folder,
)
from mrscore.scoring.scorecard import ScoreCard
from mrscore.spec.base import SpecModel
from mrscore.spec.setup import SETUP_ID_PATTERN, Setup

if TYPE_CHECKING:
    from mrscore.runlog.model import RunLog, RunMeta
    from mrscore.setups.registry import Registry

#: Claimed and recomputed scores must agree within this relative tolerance.
SCORE_REL_TOL = 1e-9
#: ... or within this absolute one (for scores that are exactly zero).
SCORE_ABS_TOL = 1e-12

#: Files of a ``mrscore run`` run folder that are not part of its RunLog.
_NOT_RUNLOG = frozenset({"scorecard.json", "error.json"})

Text = Annotated[str, Field(min_length=1, max_length=200)]
Sha256 = Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]
RelPath = Annotated[str, Field(min_length=1, max_length=1000)]
RunId = Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.\-]*$", max_length=200)]


class BundleMetadata(SpecModel):
    """Who submits what: shown on the leaderboard (always as escaped text)."""

    algorithm: Text
    version: Annotated[str, Field(min_length=1, max_length=100)]
    authors: tuple[Text, ...] = Field(min_length=1, max_length=100)
    link: Annotated[str, Field(max_length=500)] | None = None
    hardware: Annotated[str, Field(max_length=1000)] | None = None
    description: Annotated[str, Field(max_length=10_000)] | None = None

    @field_validator("link")
    @classmethod
    def _http_link(cls, value: str | None) -> str | None:
        # Only web links: a javascript: or data: URL in an href would run or show content.
        if value is not None and not re.match(r"^https?://[^\s\"'<>]+$", value):
            msg = f"link = {value!r} is not an http(s) URL; give a web address or leave it out"
            raise ValueError(msg)
        return value


class ForeignTrajectory(SpecModel):
    """A trajectory file of one robot (``robot`` ``None``: named inside the file)."""

    robot: Annotated[str, Field(max_length=100)] | None = None
    path: RelPath


class ForeignMap(SpecModel):
    """A map_server map of one robot (``robot`` ``None``: the merged map of the fleet)."""

    robot: Annotated[str, Field(max_length=100)] | None = None
    path: RelPath


class ForeignLogs(SpecModel):
    """Logs of another stack, the adapter profile that reads them and the options of
    ``mrscore score`` they are read with (the same defaults)."""

    profile: RelPath | None = None
    maps: tuple[RelPath | ForeignMap, ...] = ()
    trajectories: tuple[ForeignTrajectory, ...] = ()
    bags: tuple[RelPath, ...] = ()
    align: Literal["none", "auto"] | tuple[float, float, float] = "none"
    clock: Literal["header", "record"] | None = None
    trajectory_format: Literal["auto", "tum", "kitti", "euroc", "csv", "parquet"] = "auto"
    pose_source: Literal["ground_truth", "estimate"] | None = None
    kitti_rate_hz: Annotated[float, Field(gt=0)] | None = None
    allow_unsorted: bool = False

    def map_files(self) -> list[tuple[str | None, str]]:
        """(robot or None for the merged map, bundle path) of every map."""
        return [(None, m) if isinstance(m, str) else (m.robot, m.path) for m in self.maps]


class ClaimedScore(SpecModel):
    """A claimed metric value with the metric's definition version and unit."""

    value: float | None
    version: Annotated[int, Field(ge=1)]
    unit: Annotated[str, Field(max_length=50)]


class BundleEntry(SpecModel):
    """One run: its setup, its raw data (exactly one of ``runlog`` and ``foreign``) and the
    scores claimed for it."""

    run_id: RunId
    setup_id: Annotated[str, Field(pattern=SETUP_ID_PATTERN, max_length=128)]
    setup_hash: Sha256
    status: Literal["success", "failed"]
    runlog: RelPath | None = None
    foreign: ForeignLogs | None = None
    claimed: dict[str, ClaimedScore] = Field(min_length=1)

    @model_validator(mode="after")
    def _one_source(self) -> BundleEntry:
        if (self.runlog is None) == (self.foreign is None):
            msg = (
                f"run {self.run_id!r} must give exactly one of runlog (a RunLog folder) and "
                "foreign (logs with an adapter profile)"
            )
            raise ValueError(msg)
        return self

    def paths(self) -> list[str]:
        """Every bundle path this entry refers to (the RunLog folder counts as one)."""
        if self.runlog is not None:
            return [self.runlog]
        assert self.foreign is not None
        out = [p for _, p in self.foreign.map_files()]
        out += [t.path for t in self.foreign.trajectories]
        out += list(self.foreign.bags)
        if self.foreign.profile is not None and _is_profile_path(self.foreign.profile):
            out.append(self.foreign.profile)
        return out


class BundleFile(SpecModel):
    """A file of the bundle (other than the manifest) with its size and SHA-256."""

    path: RelPath
    sha256: Sha256
    size_bytes: Annotated[int, Field(ge=0)]


class BundleManifest(SpecModel):
    """``manifest.json`` of a submission bundle (spec v1)."""

    kind: Literal["bundle"] = "bundle"
    spec_version: Literal[1] = 1
    metadata: BundleMetadata
    entries: tuple[BundleEntry, ...] = Field(min_length=1)
    files: tuple[BundleFile, ...] = ()
    software: dict[str, str] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _unique(self) -> BundleManifest:
        runs = Counter(e.run_id for e in self.entries)
        dup = sorted(r for r, n in runs.items() if n > 1)
        if dup:
            msg = f"entries repeat run ids {dup}; give every run its own id"
            raise ValueError(msg)
        paths = Counter(f.path for f in self.files)
        dup = sorted(p for p, n in paths.items() if n > 1)
        if dup:
            msg = f"files lists {dup} more than once; list every file once"
            raise ValueError(msg)
        return self


class CheckProblem(BaseModel):
    """One finding of a check: a stable ``code``, the bundle ``file`` it is about, the
    one-line ``message``."""

    code: str
    file: str
    message: str


class CheckReport(BaseModel):
    """The machine-readable result of :func:`check_bundle`."""

    ok: bool
    bundle: str
    algorithm: str | None = None
    version: str | None = None
    runs: int = 0
    runs_rescored: int = 0
    runs_foreign: int = 0
    setups: dict[str, int] = Field(default_factory=dict)
    problems: list[CheckProblem] = Field(default_factory=list)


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


def _is_profile_path(profile: str) -> bool:
    return "/" in profile or profile.endswith((".yaml", ".yml", ".json"))


def file_sha256(path: Path) -> str:
    """Hex SHA-256 of a file's bytes, read afresh (never cached: bundles are untrusted)."""
    with path.open("rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()


# --------------------------------------------------------------------------- pack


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


def _copy_run(run_dir: Path, dest: Path) -> None:
    for src in sorted(run_dir.rglob("*")):
        rel = src.relative_to(run_dir)
        if src.is_symlink():
            raise BundleError(problem(src, None, None, "is a symbolic link",
                                      "replace it by the file before packing"))
        if src.is_dir() or (len(rel.parts) == 1 and rel.name in _NOT_RUNLOG):
            continue
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, target)


def _files_of(root: Path) -> tuple[BundleFile, ...]:
    out = []
    for rel in scan_folder(root):
        if rel == MANIFEST_FILE:
            continue
        p = root / rel
        out.append(BundleFile(path=rel, sha256=file_sha256(p), size_bytes=p.stat().st_size))
    return tuple(out)


def write_manifest(manifest: BundleManifest, root: Path) -> Path:
    """Write ``manifest.json`` into ``root`` (sorted keys, indented) and return its path."""
    path = root / MANIFEST_FILE
    # None stays: an undefined claimed score is null, not absent.
    data = manifest.model_dump(mode="json")
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    return path


def _archive(folder: Path, out: Path) -> None:
    files = sorted(p for p in folder.rglob("*") if p.is_file())
    with atomic_file(out) as tmp:
        _write_archive(folder, files, tmp, zip_format=out.name.lower().endswith(".zip"))


def _write_archive(folder: Path, files: list[Path], tmp: Path, *, zip_format: bool) -> None:
    if zip_format:
        with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            for p in files:
                info = zipfile.ZipInfo(p.relative_to(folder).as_posix(), (1980, 1, 1, 0, 0, 0))
                info.external_attr = 0o100644 << 16
                info.compress_type = zipfile.ZIP_DEFLATED
                with p.open("rb") as src, zf.open(info, "w") as dst:
                    shutil.copyfileobj(src, dst)
    else:
        with tarfile.open(tmp, "w:gz", format=tarfile.PAX_FORMAT) as tf:
            for p in files:
                ti = tf.gettarinfo(str(p), arcname=p.relative_to(folder).as_posix())
                ti.uid = ti.gid = 0
                ti.uname = ti.gname = ""
                ti.mtime = 0
                ti.mode = 0o644
                with p.open("rb") as src:
                    tf.addfile(ti, src)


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
            _copy_run(run_dir, root / "runs" / card.run_id)
            entries.append(entry)
        finish_bundle(root, out, metadata, entries)
    return out


def claims_of(card: ScoreCard) -> dict[str, dict[str, object]]:
    """The claimed scores of a run: every metric of its ScoreCard."""
    return {name: {"value": mv.value, "version": mv.version, "unit": mv.unit}
            for name, mv in sorted(card.metrics.items())}


def check_new_bundle(out: Path) -> None:
    """Refuse to pack over an existing file or folder."""
    if out.exists():
        raise BundleError(problem(out, None, None, "already exists",
                                  "choose a new bundle name or remove the old one"))


@contextlib.contextmanager
def staged_bundle(out: Path) -> Iterator[Path]:
    """A fresh, empty bundle root beside ``out`` (so that the final rename never crosses file
    systems), removed afterwards; nothing is left at ``out`` unless :func:`finish_bundle`
    completed. A file system error (a read-only folder, a full disk) becomes one line."""
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        work = Path(tempfile.mkdtemp(prefix=".mrscore-pack-", dir=out.parent))
    except OSError as exc:
        raise BundleError(problem(out, None, None, f"cannot be written ({exc.strerror})",
                                  "write the bundle into a folder you may write to")) from None
    try:
        root = work / "bundle"
        root.mkdir()
        yield root
    except OSError as exc:
        where = exc.filename if exc.filename is not None else out
        raise BundleError(problem(where, None, None, f"cannot be read or written "
                                  f"({exc.strerror})", "check the path and its permissions")
                          ) from None
    finally:
        shutil.rmtree(work, ignore_errors=True)


def finish_bundle(root: Path, out: Path, metadata: BundleMetadata,
                  entries: Sequence[BundleEntry]) -> None:
    """List and hash every file under ``root``, write the manifest and move the bundle to
    ``out`` (a folder, or an archive by its name) in one step."""
    manifest = BundleManifest(
        metadata=metadata,
        entries=tuple(entries),
        files=_files_of(root),
        software={"mrscore": __version__},
    )
    write_manifest(manifest, root)
    if is_archive(out):
        _archive(root, out)
    else:
        os.replace(root, out)


# --------------------------------------------------------------------------- check


class _Findings:
    def __init__(self, bundle: Path) -> None:
        self.bundle = bundle
        self.items: list[CheckProblem] = []

    def add(self, code: str, file: str, message: str) -> None:
        self.items.append(CheckProblem(code=code, file=file, message=message))


def _load_manifest(root: Path, found: _Findings) -> BundleManifest | None:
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


def _normal(rel: str) -> str | None:
    try:
        p = safe_member_path(rel, Path("."))
    except UnsafeBundleError:
        return None
    return None if str(p) == "." or p.as_posix() != rel else rel


def _check_files(root: Path, manifest: BundleManifest, found: _Findings) -> set[str]:
    """Hash every file; return the listed files that are intact."""
    present = {p for p in scan_folder(root) if p != MANIFEST_FILE}
    intact: set[str] = set()
    listed: set[str] = set()
    for f in manifest.files:
        if _normal(f.path) is None:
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
                  found: _Findings) -> bool:
    ok = True
    for rel in entry.paths():
        if _normal(rel) is None:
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


def _inside(rel: str) -> str | None:
    """``rel`` normalised, or None when it is absolute or climbs out of the bundle."""
    if rel.startswith("/") or "\\" in rel or "\x00" in rel:
        return None
    norm = posixpath.normpath(rel)
    return None if norm == ".." or norm.startswith("../") else norm


def _referenced(path: str, field_name: str, ref: object, listed: set[str],
                found: _Findings) -> bool:
    """A file named inside a foreign log must be a listed file of the bundle."""
    target = _inside(posixpath.join(posixpath.dirname(path), ref)) if isinstance(ref, str) else None
    if target is None or target not in listed:
        found.add("unsafe_reference", path, problem(
            path, field_name, ref, "names a file that is not one of the bundle's listed files",
            "store the file in the bundle and name it by a relative path"))
        return False
    return True


def _foreign_references(entry: BundleEntry, root: Path, listed: set[str],
                        found: _Findings) -> bool:
    """Foreign logs name other files inside themselves (a map YAML its image, a ROS 2 bag's
    metadata its storage files); the readers would follow those names anywhere, so every one
    must stay inside the bundle before a reader sees it."""
    from mrscore.spec.loader import read_mapping

    assert entry.foreign is not None
    ok = True
    for _, m in entry.foreign.map_files():
        try:
            doc = read_mapping(root / m)
        except MrscoreError as exc:
            found.add("raw_data_invalid", m, str(exc).replace(str(root) + os.sep, ""))
            ok = False
            continue
        ok &= _referenced(m, "image", doc.get("image"), listed, found)
    for b in entry.foreign.bags:
        meta_path = root / b / "metadata.yaml"
        if not meta_path.is_file():
            continue
        try:
            doc = read_mapping(meta_path)
        except MrscoreError as exc:
            found.add("raw_data_invalid", b, str(exc).replace(str(root) + os.sep, ""))
            ok = False
            continue
        info = doc.get("rosbag2_bagfile_information")
        info = info if isinstance(info, dict) else {}
        names = list(info.get("relative_file_paths") or [])
        names += [f.get("path") for f in info.get("files") or [] if isinstance(f, dict)]
        bag_meta = f"{b}/metadata.yaml"
        for name in names:
            ok &= _referenced(bag_meta, "relative_file_paths", name, listed, found)
    return ok


def _same(a: float | None, b: float | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return math.isclose(a, b, rel_tol=SCORE_REL_TOL, abs_tol=SCORE_ABS_TOL)


def _read_raw(entry: BundleEntry, root: Path, setup: Setup) -> RunLog:
    if entry.runlog is not None:
        from mrscore.runlog.io import read_runlog

        return read_runlog(root / entry.runlog)
    assert entry.foreign is not None
    return ingest_foreign(entry.foreign, root, setup)


def ingest_foreign(foreign: ForeignLogs, root: Path, setup: Setup) -> RunLog:
    """The RunLog of foreign logs stored under ``root``, read as ``mrscore score`` reads them
    (:func:`mrscore.adapters.ingest.ingest` with the entry's options). A profile is either a
    file of the bundle or a shipped profile, by name only: a name never reaches a file of the
    current folder.

    Raises:
        MrscoreError: the logs or the profile cannot be read (one line).
    """
    from mrscore.adapters.ingest import IngestOptions, ingest
    from mrscore.adapters.profile import load_profile, profile_names
    from mrscore.errors import AdapterError
    from mrscore.resources import data_dir

    profile = None
    if foreign.profile is not None:
        if _is_profile_path(foreign.profile):
            profile = load_profile(root / foreign.profile)
        elif foreign.profile in profile_names():
            profile = load_profile(data_dir("adapters") / f"{foreign.profile}.yaml")
        else:
            msg = (f"profile = {foreign.profile!r}: is not a shipped profile; use one of "
                   f"{', '.join(profile_names())}, or a profile file in the bundle")
            raise AdapterError(msg)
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


def _rescore(
    entry: BundleEntry, root: Path, setup: Setup, found: _Findings
) -> tuple[RunLog, ScoreCard] | None:
    """The RunLog read from the entry's raw data and its recomputed ScoreCard (None, with
    the findings, when they cannot be read or scored); the claims are compared."""
    from mrscore.scoring.score import score_run

    where = entry.runlog or entry.run_id
    try:
        runlog = _read_raw(entry, root, setup)
    except MrscoreError as exc:
        found.add("raw_data_invalid", where, str(exc).replace(str(root) + os.sep, ""))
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
        found.add("scoring_failed", where, str(exc).replace(str(root) + os.sep, ""))
        return None
    except Exception as exc:  # same reason as above: the raw data are untrusted
        found.add("scoring_failed", where, problem(
            where, None, None, f"cannot be scored ({type(exc).__name__}: {exc})",
            "check the raw logs with 'mrscore validate'"))
        return None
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
        elif not _same(claim.value, got.value):
            found.add("score_mismatch", where, problem(
                MANIFEST_FILE, f"{field_name}.value", claim.value,
                f"differs from the value recomputed from the raw logs, {got.value!r}",
                "claim the scores 'mrscore score' computes"))
    return runlog, card


def _seed_of_protocol(entry: BundleEntry, meta: RunMeta, setup: Setup, min_runs: int | None,
                      found: _Findings) -> None:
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


def _raw_digest(entry: BundleEntry, root: Path, hashes: dict[str, str]) -> str | None:
    """SHA-256 over the hashes of an entry's raw files: a RunLog's data files (by their path in
    the run folder; ``runlog.json`` left out, as it carries the ids a copy would change), or
    every file of foreign logs and the map images they name. None when the entry names no
    listed data file."""
    if entry.runlog is not None:
        prefix = entry.runlog + "/"
        items = sorted((p[len(prefix):], d) for p, d in hashes.items()
                       if p.startswith(prefix) and p != prefix + "runlog.json")
    else:
        assert entry.foreign is not None
        rels = [*entry.paths(), *_map_images(entry.foreign, root)]
        paths: set[str] = set()
        for rel in rels:
            paths.update(p for p in hashes if p == rel or p.startswith(rel + "/"))
        items = sorted(("", hashes[p]) for p in paths)
    if not items:
        return None
    return hashlib.sha256(json.dumps(items).encode()).hexdigest()


def _map_images(foreign: ForeignLogs, root: Path) -> list[str]:
    """The bundle paths of the images the map YAMLs name (unreadable ones are left out: the
    reference check reports them)."""
    from mrscore.spec.loader import read_mapping

    out = []
    for _, m in foreign.map_files():
        try:
            image = read_mapping(root / m).get("image")
        except MrscoreError:
            continue
        target = _inside(posixpath.join(posixpath.dirname(m), image)) if isinstance(
            image, str) else None
        if target is not None:
            out.append(target)
    return out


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
class _Identity:
    """What tells a run from a copy of another (kept instead of the RunLog, which can be
    large): its seed and run index (simulated runs), and digests of its raw data files and of
    its trajectories (compared where the setup's noise, or real robots, make them unique)."""

    seed: tuple[str, int | None, int | None] | None
    raw: str | None
    trajectories: str | None
    unique_data: bool


def _identity(entry: BundleEntry, root: Path, setup: Setup, runlog: RunLog,
              hashes: dict[str, str]) -> _Identity:
    seed = None
    if entry.runlog is not None:
        seed = (entry.setup_id, runlog.meta.seed, runlog.meta.run_index)
    return _Identity(seed=seed, raw=_raw_digest(entry, root, hashes),
                     trajectories=_trajectory_digest(runlog),
                     unique_data=entry.foreign is not None or _seeded_noise(setup))


def _same_runs(manifest: BundleManifest, identities: dict[str, _Identity],
               found: _Findings) -> None:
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


def verify_bundle(
    path: Path,
    *,
    registry: Registry | None = None,
    min_runs: int | None = None,
    limits: BundleLimits = DEFAULT_LIMITS,
) -> VerifiedBundle:
    """Check bundle ``path`` and keep what a leaderboard needs (see :func:`check_bundle`)."""
    path = Path(path)
    found = _Findings(path)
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


def _check_contents(
    root: Path,
    manifest: BundleManifest,
    found: _Findings,
    result: VerifiedBundle,
    registry: Registry | None,
    min_runs: int | None,
) -> None:
    from mrscore.setups.registry import default_registry
    from mrscore.spec.hashing import setup_hash

    reg = registry if registry is not None else default_registry()
    intact = _check_files(root, manifest, found)
    listed = {f.path for f in manifest.files}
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
    hashes = {sid: setup_hash(s) for sid, s in setups.items() if s is not None}
    counts = Counter(e.setup_id for e in manifest.entries)
    identities: dict[str, _Identity] = {}
    file_hashes = {f.path: f.sha256 for f in manifest.files}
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
        if entry.foreign is not None and not _foreign_references(entry, root, listed, found):
            continue
        rescored = _rescore(entry, root, setup, found)
        if rescored is None:
            continue
        runlog, result.cards[entry.run_id] = rescored
        if entry.runlog is not None:
            _seed_of_protocol(entry, runlog.meta, setup, min_runs, found)
        identities[entry.run_id] = _identity(entry, root, setup, runlog, file_hashes)
    _same_runs(manifest, identities, found)


def check_bundle(
    path: Path,
    *,
    registry: Registry | None = None,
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

