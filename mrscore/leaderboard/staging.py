"""Writing a bundle: a fresh staging folder, the run files copied in, the manifest hashing
every file, and the finished bundle moved into place as a folder, a ``.zip`` or a ``.tar.gz``
in one step (nothing is left half-written). Used by both ways of packing
(:mod:`mrscore.leaderboard.pack`, :mod:`mrscore.leaderboard.foreign`)."""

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
    "staged_bundle",
    "write_manifest",
]
