"""A ``mrscore run`` killed with SIGKILL leaves no pool worker behind."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import yaml
from runner_helpers import write_sweep


def test_pool_workers_exit_when_the_run_is_killed(tmp_path: Path) -> None:
    sweep_file = write_sweep(tmp_path / "in", timeout_s=90.0)
    doc = yaml.safe_load(sweep_file.read_text())
    doc["base"]["protocol"]["target_explored_fraction"] = 0.999  # runs last to the timeout
    sweep_file.write_text(yaml.safe_dump(doc))
    command = [sys.executable, "-m", "mrscore", "run", str(sweep_file), "--out",
               str(tmp_path / "out"), "--workers", "2", "--no-progress", "--no-report"]
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        parent = psutil.Process(proc.pid)
        deadline = time.monotonic() + 60
        workers: list[psutil.Process] = []
        while len(workers) < 2:
            assert proc.poll() is None, "the run ended before its pool started"
            assert time.monotonic() < deadline, "the pool did not start within 60 s"
            # The pool's two workers (the resource tracker is a child too, without a task).
            workers = [c for c in parent.children() if "spawn_main" in " ".join(c.cmdline())]
            time.sleep(0.05)
        time.sleep(1.0)  # let them pick up runs
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
    gone, alive = psutil.wait_procs(workers, timeout=20)
    assert not alive, f"workers outlived the killed run: {[p.pid for p in alive]}"
    assert len(gone) == 2
