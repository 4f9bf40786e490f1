"""Atomic writing of files and directories: a reader (or a crash) sees the old content or the
new, never half of it.

Files are written to a hidden temporary sibling, fsynced and renamed over the target with
:func:`os.replace` (one rename within one directory is atomic on POSIX and Windows); the
parent directory is then fsynced where the platform allows it, so that the rename itself
survives a power cut.

Temporary files and folders are created with the modes any new file or folder gets (0666
and 0777 less the process's umask), not the private 0600 and 0700 of :mod:`tempfile`: the
rename keeps the temporary's mode, so the result is what a plain ``open`` would have made.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
from collections.abc import Iterator
from pathlib import Path

#: Names tried for a temporary before giving up (each is 64 random bits: a clash is a
#: leftover of the same name, or a directory that refuses new entries).
_ATTEMPTS = 100


def _fresh_name(parent: Path, prefix: str, suffix: str) -> Path:
    return parent / f"{prefix}{secrets.token_hex(8)}{suffix}"


def temporary_file(parent: Path, *, prefix: str, suffix: str = ".tmp") -> Path:
    """Create a new empty file in ``parent`` with a random name and the mode of any new file
    (0666 less the umask), and return its path.

    Raises:
        OSError: ``parent`` does not exist or refuses new files.
    """
    for _ in range(_ATTEMPTS):
        path = _fresh_name(parent, prefix, suffix)
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return path
    raise FileExistsError(f"{parent}: no free temporary name after {_ATTEMPTS} tries")


def temporary_dir(parent: Path, *, prefix: str, suffix: str = ".tmp") -> Path:
    """Create a new empty folder in ``parent`` with a random name and the mode of any new
    folder (0777 less the umask), and return its path.

    Raises:
        OSError: ``parent`` does not exist or refuses new folders.
    """
    for _ in range(_ATTEMPTS):
        path = _fresh_name(parent, prefix, suffix)
        try:
            os.mkdir(path, 0o777)
        except FileExistsError:
            continue
        return path
    raise FileExistsError(f"{parent}: no free temporary name after {_ATTEMPTS} tries")


def fsync_dir(directory: Path) -> None:
    """Flush a directory entry (a rename) to disk where the platform allows it; an
    :class:`OSError` (a platform that cannot open or sync a directory) is ignored."""
    with contextlib.suppress(OSError):
        fsync_file(directory)


def fsync_file(path: Path) -> None:
    """Flush the content of the file (or directory entry) at ``path`` to disk.

    Raises:
        OSError: the file cannot be opened or synced.
    """
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_file(path: Path) -> Iterator[Path]:
    """Yield a temporary sibling of ``path`` to write; on a clean exit it is fsynced and
    renamed over ``path``, on an exception it is removed and ``path`` is left as it was.

    For writers that want a file name rather than bytes (pyarrow, zipfile, tarfile). The
    parent directories of ``path`` are created.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_file(path.parent, prefix=f".{path.name}.")
    try:
        yield tmp
        fsync_file(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    fsync_dir(path.parent)


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_file`)."""
    with atomic_file(path) as tmp:
        tmp.write_bytes(data)


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` as UTF-8 to ``path`` atomically (see :func:`atomic_file`); line ends
    are written as given, never translated."""
    atomic_write_bytes(path, text.encode("utf-8"))


def replace_directory(staged: Path, final: Path, *, aside: Path | None = None) -> None:
    """Move the complete directory ``staged`` to ``final``, replacing any directory there.

    A directory cannot be replaced in one rename: an existing ``final`` is first renamed to
    ``aside`` (default: a fresh hidden sibling of ``final``), so that at every instant the
    name ``final`` points at a complete directory or at nothing; ``aside`` is removed at the
    end. ``staged`` and ``final`` must be on the same file system.
    """
    old: Path | None = None
    if final.exists():
        if aside is None:
            aside = temporary_dir(final.parent, prefix=f".{final.name}.", suffix=".old")
            os.rmdir(aside)
        else:
            shutil.rmtree(aside, ignore_errors=True)
        os.replace(final, aside)
        old = aside
    os.replace(staged, final)
    fsync_dir(final.parent)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def unwritable_reason(folder: Path) -> str | None:
    """Why files cannot be created in ``folder`` (or in the folders that would be made for
    it), or None when they can: the nearest existing folder on the way must let this
    process add entries. Permissions are asked of the system (``os.access``), so a
    read-only file system and missing write permission are both found."""
    probe = Path(folder)
    while not probe.exists():
        if probe.parent == probe:
            return "no part of the path exists"
        probe = probe.parent
    if not probe.is_dir():
        return f"{probe} is a file, not a folder"
    if not os.access(probe, os.W_OK | os.X_OK):
        where = "it" if probe == Path(folder) else str(probe)
        return f"{where} cannot be written (no write permission, or a read-only file system)"
    return None
