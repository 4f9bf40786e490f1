"""The output folder of ``mrscore run`` and how it is written so that a kill loses nothing.

Layout of ``DIR``::

    plan.json              what was asked: reference, options, setups with their hashes, runs
    runs/<run id>/         the RunLog of the run (runlog.json, *.parquet), then
    runs/<run id>/scorecard.json   written last: the run's completion marker
    runs/<run id>/error.json       every failed attempt (type, message, traceback)
    results.parquet        rebuilt from the scorecards on disk (long form, one row per metric)
    summary.csv            one row per setup × algorithm

Every file is written to a temporary sibling, flushed to disk and renamed into place, so a
reader (or a resumed sweep) sees either the old file or the new one, never half of one. A
run's directory is assembled in ``runs/.staging-<run id>-a<attempt>-<token>`` and renamed
into place; its scorecard is written afterwards, so a run without ``scorecard.json`` is not
finished and a resumed sweep runs it again. What a killed attempt leaves in ``runs/`` (staging
folders, a RunLog writer's ``..staging-*.tmp`` beside them, ``.trash-*`` folders) is removed
when the next sweep opens the folder. While a sweep writes the folder it holds ``DIR/.lock``,
removed when the sweep ends.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import shutil
from collections.abc import Iterator
from glob import escape as glob_escape
from pathlib import Path
from typing import Any

from mrscore._atomic import atomic_write_bytes, replace_directory
from mrscore.errors import MrscoreError, problem

PLAN_FILE = "plan.json"
RUNS_DIR = "runs"
RESULTS_FILE = "results.parquet"
SUMMARY_FILE = "summary.csv"
SCORECARD_FILE = "scorecard.json"
ERROR_FILE = "error.json"
LOCK_FILE = ".lock"
_STAGING_PREFIX = ".staging-"
_TRASH_PREFIX = ".trash-"
#: What is left in ``runs/`` by an attempt or a replacement that did not finish: staging and
#: trash folders, and the hidden temporary siblings that atomic writers make beside them.
_LEFTOVER_PREFIXES = (_STAGING_PREFIX, _TRASH_PREFIX, f".{_STAGING_PREFIX}", f".{_TRASH_PREFIX}")

#: ``errno`` values of a file system that takes no more data: the disk (or the quota) is full,
#: or it is mounted read-only.
FULL_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EROFS})

#: Version of ``plan.json``.
PLAN_VERSION = 1


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` as indented JSON to ``path`` atomically."""
    atomic_write_bytes(path, (json.dumps(data, indent=2, sort_keys=False) + "\n").encode())


def read_json(path: Path) -> Any:
    """The JSON content of ``path``.

    Raises:
        MrscoreError: the file is not valid JSON (one line naming it).
    """
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise MrscoreError(
            problem(path, None, None, f"cannot be read as JSON ({exc})", "delete it or restore it")
        ) from None


class ResumableError(MrscoreError):
    """The sweep stopped because its output folder could not take what it wrote; the runs
    finished so far are kept and a resumed sweep continues once the cause is fixed.

    Attributes:
        head: ``file: what went wrong``.
        fix: what to do before continuing (``free some space``).
    """

    def __init__(self, head: str, fix: str) -> None:
        self.head = head
        self.fix = fix
        super().__init__(f"{head}; {fix}, then continue with --resume (finished runs are kept)")


def write_error(exc: OSError, folder: Path) -> MrscoreError:
    """The one-line error for ``exc``, raised while writing the output folder ``folder``.

    A full or read-only file system is resumable (:class:`ResumableError`); a folder that
    cannot be written for lack of permission asks for another ``--out``.
    """
    code = exc.errno
    reason = os.strerror(code) if code is not None else (exc.strerror or str(exc))
    if code in FULL_ERRNOS:
        fix = (
            "mount it read-write or give another --out"
            if code == errno.EROFS
            else "free some space on it (or give another --out)"
        )
        return ResumableError(problem(folder, None, None, f"cannot be written ({reason})"), fix)
    where = _denied_path(exc, folder)
    if code in (errno.EACCES, errno.EPERM):
        return MrscoreError(
            problem(
                where,
                None,
                None,
                f"cannot be written ({reason})",
                "give --out a folder you can write, or change its permissions",
            )
        )
    return MrscoreError(
        problem(
            where, None, None, f"cannot be written ({reason})", "check the folder given to --out"
        )
    )


def _denied_path(exc: OSError, folder: Path) -> Path:
    """What to name for a refused write: the file when it exists, else the nearest folder
    above it that exists (the one a new file or folder could not be created in)."""
    path = Path(exc.filename) if isinstance(exc.filename, str) and exc.filename else folder
    while not path.exists() and path.parent != path:
        path = path.parent
    return path


class RunStore:
    """The output folder ``root`` of one sweep (see the module docstring for the layout)."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        self.runs_dir = self.root / RUNS_DIR

    @property
    def plan_path(self) -> Path:
        return self.root / PLAN_FILE

    @property
    def results_path(self) -> Path:
        return self.root / RESULTS_FILE

    @property
    def summary_path(self) -> Path:
        return self.root / SUMMARY_FILE

    def run_dir(self, run_id: str) -> Path:
        """The final directory of run ``run_id``."""
        return self.runs_dir / run_id

    def scorecard_path(self, run_id: str) -> Path:
        return self.run_dir(run_id) / SCORECARD_FILE

    def error_path(self, run_id: str) -> Path:
        return self.run_dir(run_id) / ERROR_FILE

    def staging_dir(self, run_id: str, attempt: int, token: str) -> Path:
        """Where attempt ``attempt`` of ``run_id`` writes its RunLog before it is moved.

        ``token`` is unique per invocation: a worker orphaned by a killed earlier invocation
        may still be writing its own staging directory.
        """
        return self.runs_dir / f"{_STAGING_PREFIX}{run_id}-a{attempt}-{token}"

    def holds_results(self) -> bool:
        """True when the folder already holds a plan, runs or results of a sweep."""
        if self.plan_path.exists() or self.results_path.exists():
            return True
        return self.runs_dir.is_dir() and any(
            not p.name.startswith(".") for p in self.runs_dir.iterdir()
        )

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Hold ``DIR/.lock`` for the duration: two sweeps writing one folder would mix runs.

        The lock is an advisory ``flock``, released by the kernel when the process dies, so a
        killed sweep never leaves a stale lock behind (at most an unlocked ``.lock`` file,
        which the next sweep takes over). On the way out the file is removed: a finished
        sweep leaves only its results in the folder.

        Raises:
            MrscoreError: another process holds the folder.
            OSError: the folder or its lock file cannot be created.
        """
        self.root.mkdir(parents=True, exist_ok=True)
        path = self.root / LOCK_FILE
        try:
            import fcntl
        except ImportError:  # not POSIX: no advisory locks; run one sweep per folder
            yield
            return
        while True:
            fh = open(path, "a+", encoding="utf-8")  # noqa: SIM115 (closed below)
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                fh.seek(0)
                holder = fh.read().strip() or "?"
                fh.close()
                raise MrscoreError(
                    problem(
                        self.root,
                        None,
                        None,
                        f"is being written by another mrscore run (pid {holder})",
                        "wait for it to finish, or give another --out folder",
                    )
                ) from None
            # A sweep that finished between our open and our flock removed the file we hold:
            # a lock on it excludes nobody, so take the lock again on the current name.
            if _same_file(fh.fileno(), path):
                break
            fh.close()
        try:
            fh.seek(0)
            fh.truncate()
            fh.write(f"{os.getpid()}\n")
            fh.flush()
            yield
        finally:
            # Removed while still held, so that no other sweep can lock the name in between.
            with contextlib.suppress(OSError):
                path.unlink()
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
            fh.close()

    def prepare(self) -> None:
        """Create the folders and remove what an interrupted sweep left half-done: staging
        folders of runs (``runs/.staging-*``, and the temporary folders a RunLog writer
        makes beside them, ``runs/..staging-*.tmp``) and trash folders of replaced runs."""
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        for leftover in self.runs_dir.iterdir():
            if _is_leftover(leftover.name):
                _remove(leftover)

    def leftovers(self) -> list[Path]:
        """What an interrupted sweep left half-done in ``runs/`` (see :meth:`prepare`)."""
        if not self.runs_dir.is_dir():
            return []
        return sorted(p for p in self.runs_dir.iterdir() if _is_leftover(p.name))

    def discard(self, staged: Path) -> None:
        """Remove whatever a failed attempt staged: its staging folder and the temporary
        folders and files a writer made beside it (``.<staging name>.*.tmp``)."""
        _remove(staged)
        for sibling in staged.parent.glob(f".{glob_escape(staged.name)}.*.tmp"):
            _remove(sibling)

    def is_finished(self, run_id: str) -> bool:
        """True when the run's completion marker (its scorecard) exists."""
        return self.scorecard_path(run_id).is_file()

    def install(self, run_id: str, staged: Path) -> Path:
        """Move the RunLog staged in ``staged`` into ``runs/<run_id>/`` and return that path.

        The error record of earlier failed attempts is carried over. The previous directory
        (never a finished run: those are skipped) goes through a trash name so that the final
        name is taken by one rename.
        """
        final = self.run_dir(run_id)
        if not staged.is_dir():
            # The task wrote no RunLog (a scoring-only task); the run is its scorecard alone.
            staged.mkdir(parents=True)
        if final.exists():
            earlier = final / ERROR_FILE
            if earlier.is_file():
                shutil.copy2(earlier, staged / ERROR_FILE)
        # The trash name is one that opening the store sweeps away if a kill leaves it.
        replace_directory(staged, final, aside=self.runs_dir / f"{_TRASH_PREFIX}{staged.name}")
        return final

    def record_failure(self, run_id: str, run: dict[str, Any], attempt: dict[str, Any]) -> None:
        """Append one failed attempt to ``runs/<run_id>/error.json`` (atomically).

        ``run`` describes the run (plan entry), ``attempt`` the failure (number, error type,
        message, traceback text, wall time).
        """
        path = self.error_path(run_id)
        record: dict[str, Any] = {"run": run, "attempts": []}
        if path.is_file():
            old = read_json(path)
            if isinstance(old, dict) and isinstance(old.get("attempts"), list):
                record["attempts"] = old["attempts"]
        record["attempts"].append(attempt)
        write_json_atomic(path, record)

    def failures(self, run_id: str) -> list[dict[str, Any]]:
        """The failed attempts recorded for ``run_id`` (oldest first; empty if none)."""
        path = self.error_path(run_id)
        if not path.is_file():
            return []
        data = read_json(path)
        attempts = data.get("attempts", []) if isinstance(data, dict) else []
        return [a for a in attempts if isinstance(a, dict)]


def _is_leftover(name: str) -> bool:
    return name.startswith(_LEFTOVER_PREFIXES)


def _remove(path: Path) -> None:
    """Remove a folder or a file, whichever ``path`` is; what cannot be removed stays."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(OSError):
            path.unlink()


def _same_file(fd: int, path: Path) -> bool:
    """True when the open file ``fd`` is the file that ``path`` names now."""
    try:
        named = path.stat()
    except FileNotFoundError:
        return False
    held = os.fstat(fd)
    return (held.st_dev, held.st_ino) == (named.st_dev, named.st_ino)
