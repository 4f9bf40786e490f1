"""Tiny setups and sweeps written into a temporary folder, and picklable tasks for the runner
tests (module level, so that spawned worker processes can import them)."""

from __future__ import annotations

import os
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import pytest
import yaml

from mrscore.runner.task import ProgressFn, RunJob
from mrscore.spec.scorecard import MetricValue, ScoreCard
from mrscore.spec.setup import Setup

#: An 8 m x 5 m room, half split by a wall (metres).
ROOM_GEOMETRY: dict[str, Any] = {
    "kind": "geometry",
    "spec_version": 1,
    "extent": {"x_min_m": 0.0, "y_min_m": 0.0, "x_max_m": 8.0, "y_max_m": 5.0},
    "obstacles": [
        {"id": "south", "role": "wall", "polygon": [[0, 0], [8, 0], [8, 0.2], [0, 0.2]]},
        {"id": "north", "role": "wall", "polygon": [[0, 4.8], [8, 4.8], [8, 5], [0, 5]]},
        {"id": "west", "role": "wall", "polygon": [[0, 0.2], [0.2, 0.2], [0.2, 4.8], [0, 4.8]]},
        {"id": "east", "role": "wall", "polygon": [[7.8, 0.2], [8, 0.2], [8, 4.8], [7.8, 4.8]]},
        {"id": "middle", "role": "wall", "polygon": [[4, 0.2], [4.2, 0.2], [4.2, 2.5], [4, 2.5]]},
    ],
}


def setup_body(timeout_s: float = 60.0, robots: int = 1) -> dict[str, Any]:
    """A setup body (no kind/id) of the tiny room: a fast short-range robot, short timeout."""
    return {
        "robot_types": [
            {
                "name": "bot",
                "locomotion": {
                    "max_linear_speed_m_s": 1.0,
                    "max_angular_speed_rad_s": 3.0,
                    "footprint_radius_m": 0.15,
                },
                "laser": {
                    "beams": 60,
                    "field_of_view_deg": 360,
                    "max_range_m": 4.0,
                    "rate_hz": 5.0,
                    "range_noise_std_m": 0.01,
                },
                "odometry_noise": {"position_std_m": 0.01, "rotation_std_rad": 0.01},
            }
        ],
        "fleet": {
            "groups": [{"robot_type": "bot", "count": robots}],
            "start": {"kind": "line", "first": {"x_m": 1.0, "y_m": 4.0}, "step_y_m": -0.8},
            "communication": {"model": "unlimited"},
        },
        "environment": {
            "extent": dict(ROOM_GEOMETRY["extent"]),
            "ground_truth": {"kind": "geometry", "file": "room.geometry.yaml"},
        },
        "protocol": {
            "target_explored_fraction": 0.8,
            "timeout_s": timeout_s,
            "runs": 1,
            "sampling_rate_hz": 2.0,
            "scoring_resolution_m": 0.1,
        },
    }


def write_geometry(folder: Path) -> Path:
    """Write the room's geometry file into ``folder``."""
    path = folder / "room.geometry.yaml"
    path.write_text(yaml.safe_dump(ROOM_GEOMETRY))
    return path


def write_setup(folder: Path, setup_id: str = "test/room-v1", **kwargs: Any) -> Path:
    """Write a setup file of the tiny room (and its geometry) into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    write_geometry(folder)
    body = {"kind": "setup", "spec_version": 1, "id": setup_id, **setup_body(**kwargs)}
    path = folder / "room.setup.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    return path


def write_sweep(
    folder: Path,
    sizes: tuple[int, ...] = (1, 2),
    *,
    explorers: tuple[str, ...] = ("nearest_frontier",),
    mergers: tuple[str, ...] = ("greedy",),
    timeout_s: float = 60.0,
) -> Path:
    """Write a sweep over fleet sizes of the tiny room into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    write_geometry(folder)
    body = {
        "kind": "sweep",
        "spec_version": 1,
        "id": "test/room-sweep-v1",
        "id_template": "test/room-n{n}-v1",
        "base": setup_body(timeout_s=timeout_s),
        "axes": [{"name": "n", "path": "fleet.groups.0.count", "values": list(sizes)}],
        "algorithms": {"explorers": list(explorers), "mergers": list(mergers)},
    }
    path = folder / "room.sweep.yaml"
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    return path


def tiny_setup(
    setup_id: str = "test/room-v1", runs: int = 1, seeds: list[int] | None = None
) -> Setup:
    """The tiny room as a Setup object (no file; for planning only)."""
    body = setup_body()
    body["protocol"]["runs"] = runs
    if seeds is not None:
        body["protocol"]["seeds"] = seeds
    return Setup.model_validate({"id": setup_id, **body})


# --------------------------------------------------------------------------- waiting

T = TypeVar("T")

#: How long a wait may take before the test fails as hung. A safety net only: every wait
#: returns as soon as its event happens, so a slow machine makes a test slower, never red.
HANG_S = 600.0

#: How often a waited-for condition is looked at.
POLL_S = 0.01


def wait_for(
    event: Callable[[], T],
    what: str,
    *,
    proc: subprocess.Popen[Any] | None = None,
    hang_s: float = HANG_S,
) -> T:
    """The first true value of ``event()``, looked at every :data:`POLL_S` until it comes.

    With ``proc``, fail at once (with its stderr) when the process ends first; fail after
    ``hang_s`` as a hang.
    """
    start = time.monotonic()
    while True:
        value = event()
        if value:
            return value
        if proc is not None:
            try:
                proc.wait(timeout=POLL_S)  # the poll interval, cut short if the process ends
            except subprocess.TimeoutExpired:
                pass
            else:
                err = proc.stderr.read() if proc.stderr else ""
                pytest.fail(f"the process exited ({proc.returncode}) before {what}: {err!r}")
        else:
            time.sleep(POLL_S)
        if time.monotonic() - start > hang_s:
            pytest.fail(f"{what} did not happen within {hang_s:.0f} s: hung")


# --------------------------------------------------------------------------- tasks


def _card(job: RunJob, value: float) -> ScoreCard:
    spec = job.spec
    return ScoreCard(
        run_id=spec.run_id,
        setup_id=spec.setup_id,
        setup_hash=spec.setup_hash,
        algorithm={"explorer": spec.explorer, "merger": spec.merger},
        seed=spec.seed,
        run_index=spec.run_index,
        status="success",
        metrics={
            "exploration_time": MetricValue(
                name="exploration_time", version=1, value=value, unit="s"
            )
        },
    )


def seed_task(job: RunJob, progress: ProgressFn | None = None) -> ScoreCard:
    """Scores computed from the seed alone (no simulation); reports progress; records the pid."""
    if progress is not None:
        progress(0.5)
        progress(1.0)
    job.staging_dir.mkdir(parents=True)
    (job.staging_dir / "pid.txt").write_text(str(os.getpid()))
    return _card(job, float(job.spec.seed) * 1.5)


def meeting_seed_task(job: RunJob, progress: ProgressFn | None = None) -> ScoreCard:
    """Like :func:`seed_task`, but a job starts its work only once two jobs have started
    (each leaves a mark beside its staging folder): two workers of a pool are then busy at
    the same time, whatever the speed of the machine."""
    marks = job.staging_dir.parent
    marks.mkdir(parents=True, exist_ok=True)
    (marks / f"started-{job.spec.run_id}").touch()
    wait_for(lambda: len(list(marks.glob("started-*"))) >= 2, "a second job starting")
    return seed_task(job, progress)


def failing_task(job: RunJob, progress: ProgressFn | None = None) -> ScoreCard:
    """Always raises, after staging a partial file (which the runner must discard)."""
    job.staging_dir.mkdir(parents=True)
    (job.staging_dir / "partial.bin").write_bytes(b"x")
    msg = f"boom in {job.spec.run_id} attempt {job.attempt}"
    raise RuntimeError(msg)


def flaky_task(job: RunJob, progress: ProgressFn | None = None) -> ScoreCard:
    """Raises on the first attempt, succeeds on the next."""
    if job.attempt == 1:
        msg = "transient failure"
        raise OSError(msg)
    return seed_task(job, progress)


def dying_task(job: RunJob, progress: ProgressFn | None = None) -> ScoreCard:
    """Kills its own worker process on the first attempt (as a crash in native code would)."""
    if job.attempt == 1:
        os._exit(3)
    return seed_task(job, progress)


def always_dying_task(job: RunJob, progress: ProgressFn | None = None) -> ScoreCard:
    """Kills its worker process on every attempt."""
    os._exit(4)
