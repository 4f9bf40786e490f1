"""Packing a submission bundle: the RunLogs of a ``mrscore run`` output folder (or, through
:mod:`mrscore.leaderboard.foreign`, the foreign logs a runs file lists) copied into a fresh
bundle with their claimed scores and a manifest hashing every file; written as a folder, a
``.zip`` or a ``.tar.gz`` in one step (nothing is left half-written)."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import stat
import tarfile
import tempfile
import zipfile
from collections.abc import Iterator, Sequence
from pathlib import Path

from mrscore import __version__
from mrscore._atomic import atomic_file
from mrscore.errors import BundleError, problem
from mrscore.leaderboard.archive import MANIFEST_FILE, file_sha256, is_archive, scan_folder
from mrscore.spec.bundle import BundleEntry, BundleFile, BundleManifest, BundleMetadata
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


def copy_folder(src: Path, dest: Path, fix: str, skip: frozenset[str] = frozenset()) -> None:
    """Copy folder ``src`` to ``dest``: regular files and folders only (a link could reach
    anywhere; a pipe would never end), leaving out the files of ``src`` itself named in
    ``skip``.

    Raises:
        BundleError: a link (``fix`` says what to do instead) or a special file.
    """
    for dirpath, dirnames, filenames in os.walk(src, followlinks=False):
        dirnames.sort()
        for name in sorted(dirnames) + sorted(filenames):
            p = Path(dirpath) / name
            mode = p.lstat().st_mode
            if stat.S_ISLNK(mode):
                raise BundleError(problem(p, None, None, "is a symbolic link", fix))
            if not (stat.S_ISDIR(mode) or stat.S_ISREG(mode)):
                raise BundleError(problem(p, None, None, "is not a regular file or folder",
                                          "remove it before packing"))
            if stat.S_ISDIR(mode) or (Path(dirpath) == src and name in skip):
                continue
            target = dest / p.relative_to(src)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(p, target)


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
            copy_folder(run_dir, root / "runs" / card.run_id,
                        "replace it by the file before packing", skip=_NOT_RUNLOG)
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
