"""Atomic writing of files and directories: a reader (or a crash) sees the old content or the
new, never half of it.

Files are written to a hidden temporary sibling, fsynced and renamed over the target with
:func:`os.replace` (one rename within one directory is atomic on POSIX and Windows); the
parent directory is then fsynced where the platform allows it, so that the rename itself
survives a power cut.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path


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
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(name)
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
            aside = Path(
                tempfile.mkdtemp(prefix=f".{final.name}.", suffix=".old", dir=final.parent)
            )
            os.rmdir(aside)
        else:
            shutil.rmtree(aside, ignore_errors=True)
        os.replace(final, aside)
        old = aside
    os.replace(staged, final)
    fsync_dir(final.parent)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
