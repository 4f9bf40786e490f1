"""A ``mrscore run`` killed with SIGKILL leaves no pool worker behind."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import psutil
import yaml
from runner_helpers import HANG_S, wait_for, write_sweep


def _pool_workers(parent: psutil.Process) -> list[psutil.Process]:
    """The pool's worker processes (the resource tracker is a child too, without a task)."""
    return [c for c in parent.children() if "spawn_main" in " ".join(c.cmdline())]


def _simulating(worker: psutil.Process) -> bool:
    """True once the worker runs a simulation: the simulator's pybullet is loaded in a worker
    only by the task that simulates."""
    try:
        return any("pybullet" in m.path for m in worker.memory_maps())
    except psutil.Error:
        return False


def test_pool_workers_exit_when_the_run_is_killed(tmp_path: Path) -> None:
    sweep_file = write_sweep(tmp_path / "in", timeout_s=90.0)
    doc = yaml.safe_load(sweep_file.read_text())
    doc["base"]["protocol"]["target_explored_fraction"] = 0.999  # runs last to the timeout
    sweep_file.write_text(yaml.safe_dump(doc))
    command = [sys.executable, "-m", "mrscore", "run", str(sweep_file), "--out",
               str(tmp_path / "out"), "--workers", "2", "--no-progress", "--no-report"]
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        parent = psutil.Process(proc.pid)
        workers = wait_for(
            lambda: (w := _pool_workers(parent)) and len(w) == 2 and w,
            "the pool's two workers starting",
            proc=proc,
        )
        # Kill while both are in the middle of a run, the case where nothing else ends them.
        wait_for(lambda: all(_simulating(w) for w in workers), "both workers simulating",
                 proc=proc)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
    # Returns as soon as both are gone; the limit only stops a hung test.
    gone, alive = psutil.wait_procs(workers, timeout=HANG_S)
    assert not alive, f"workers outlived the killed run: {[p.pid for p in alive]}"
    assert len(gone) == 2
