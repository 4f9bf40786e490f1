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
finished and a resumed sweep runs it again.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from collections.abc import Iterator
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
        killed sweep never leaves a stale lock behind.

        Raises:
            MrscoreError: another process holds the folder.
        """
        self.root.mkdir(parents=True, exist_ok=True)
        path = self.root / LOCK_FILE
        try:
            import fcntl
        except ImportError:  # not POSIX: no advisory locks; run one sweep per folder
            yield
            return
        with open(path, "a+", encoding="utf-8") as fh:
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                fh.seek(0)
                holder = fh.read().strip() or "?"
                raise MrscoreError(
                    problem(
                        self.root,
                        None,
                        None,
                        f"is being written by another mrscore run (pid {holder})",
                        "wait for it to finish, or give another --out folder",
                    )
                ) from None
            fh.seek(0)
            fh.truncate()
            fh.write(f"{os.getpid()}\n")
            fh.flush()
            try:
                yield
            finally:
                fcntl.flock(fh.fileno(), fcntl.LOCK_UN)

    def prepare(self) -> None:
        """Create the folders and remove what an interrupted sweep left half-done."""
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        for leftover in self.runs_dir.iterdir():
            if leftover.name.startswith((_STAGING_PREFIX, _TRASH_PREFIX)):
                shutil.rmtree(leftover, ignore_errors=True)

    def discard(self, staged: Path) -> None:
        """Remove whatever a failed attempt staged."""
        shutil.rmtree(staged, ignore_errors=True)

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
