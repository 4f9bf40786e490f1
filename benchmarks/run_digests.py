"""Digests of simulated runs and their scores, to check that a change keeps runs bit for bit.

Runs a sample of the reference setups in this process, one run each with the protocol's first
seed, as ``mrscore run`` does (:func:`mrscore.sim.simulate`, then
:func:`mrscore.scoring.score.score_run`), and prints one line per run::

    SETUP EXPLORER-MERGER seed=S runlog=SHA256 card=SHA256 traj=.. maps=.. events=.. meta=..

``runlog`` digests the RunLog's whole content: every trajectory's arrays, every map snapshot
(its grid, resolution, origin and first-known raster), every event and the metadata without
its wall-clock field and its storage layout (``layout_version`` says how a RunLog is stored on
disk, not what it holds). ``card`` digests the ScoreCard's JSON without its volatile fields
(software versions). ``traj``, ``maps``, ``events`` and ``meta`` are the first 12 hex digits of
the digests of those parts alone, so that a change in what is recorded (metadata only) can be
told from a change in the run itself. Two trees give the same lines exactly when their runs
and scores are the same, bit for bit.

Usage: ``python benchmarks/run_digests.py [--quick] [--out FILE]``. ``--quick`` runs fewer
setups and caps every run at :data:`QUICK_SIM_S` simulated seconds (the cap is the protocol's
timeout, so the capped runs end as ``timeout`` and are scored as such). The script runs itself
with ``PYTHONHASHSEED=0``, so that anything ordered by string hashes is ordered alike in both
trees.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import time
from collections.abc import Iterable
from typing import Any

import numpy as np

from mrscore.runlog.model import RunLog
from mrscore.scoring.score import score_run
from mrscore.setups.registry import default_registry
from mrscore.sim import simulate
from mrscore.spec.scorecard import ScoreCard
from mrscore.spec.setup import Setup

#: (setup id, explorer, merger, cap on simulated seconds or None) of the full sample.
FULL: tuple[tuple[str, str, str, float | None], ...] = (
    *(
        (f"paper2015/{terrain}-n4-v1", "nearest_frontier", merger, None)
        for terrain in ("loop", "cross", "zigzag", "maze")
        for merger in ("greedy", "probabilistic")
    ),
    ("comms/maze-line-of-sight-n6-v1", "nearest_frontier", "greedy", 120.0),
    ("dynamic/office-doors-n4-v1", "nearest_frontier", "greedy", 120.0),
    ("dynamic/loop-moving-n4-v1", "nearest_frontier", "probabilistic", 120.0),
    ("hetero/cross-2scout-2mapper-v1", "nearest_frontier", "greedy", 120.0),
    ("office/office-6-s1-n4-v1", "nearest_frontier", "probabilistic", 120.0),
)
#: Cap on the simulated seconds of every ``--quick`` run.
QUICK_SIM_S = 60.0
QUICK: tuple[tuple[str, str, str, float | None], ...] = (
    ("paper2015/loop-n4-v1", "nearest_frontier", "greedy", QUICK_SIM_S),
    ("paper2015/maze-n4-v1", "nearest_frontier", "probabilistic", QUICK_SIM_S),
    ("comms/maze-line-of-sight-n6-v1", "nearest_frontier", "greedy", QUICK_SIM_S),
    ("dynamic/office-doors-n4-v1", "nearest_frontier", "greedy", QUICK_SIM_S),
)

#: RunLog metadata fields that depend on the wall clock, or on how the RunLog is stored.
META_VOLATILE = frozenset({"wall_time_s", "layout_version"})
#: ScoreCard fields that depend on the installed software, not on the run.
CARD_VOLATILE = frozenset({"software"})


def _array(h: Any, a: np.ndarray[Any, Any] | None) -> None:
    """Feed an array's dtype, shape and bytes (or a marker for None) to hash ``h``."""
    if a is None:
        h.update(b"none;")
        return
    a = np.ascontiguousarray(a)
    h.update(f"{a.dtype.str}{a.shape};".encode())
    h.update(a.tobytes())


def _json(h: Any, value: Any) -> None:
    h.update(json.dumps(value, sort_keys=True, separators=(",", ":"), default=repr).encode())


def runlog_parts(log: RunLog) -> dict[str, str]:
    """SHA-256 hex digests of the trajectories, maps, events and metadata of ``log``."""
    traj = hashlib.sha256()
    for robot in sorted(log.trajectories):
        for source in sorted(log.trajectories[robot]):
            tr = log.trajectories[robot][source]
            _json(traj, [robot, source, tr.source])
            for a in (tr.t_s, tr.xy_m, tr.yaw_rad):
                _array(traj, a)
    maps = hashlib.sha256()
    for snap in log.maps:
        _json(maps, [snap.t_s, snap.robot, snap.grid.resolution_m, list(snap.grid.origin)])
        _array(maps, snap.grid.data)
        _array(maps, snap.first_known_s)
    events = hashlib.sha256()
    for ev in log.events:
        _json(events, [ev.t_s, ev.kind, ev.robot, ev.data])
    meta = hashlib.sha256()
    _json(meta, log.meta.model_dump(mode="json", exclude=set(META_VOLATILE)))
    return {
        "traj": traj.hexdigest(),
        "maps": maps.hexdigest(),
        "events": events.hexdigest(),
        "meta": meta.hexdigest(),
    }


def card_digest(card: ScoreCard) -> str:
    """SHA-256 hex digest of the ScoreCard's JSON without :data:`CARD_VOLATILE`."""
    h = hashlib.sha256()
    _json(h, card.model_dump(mode="json", exclude=set(CARD_VOLATILE)))
    return h.hexdigest()


def _setup(setup_id: str, sim_s: float | None) -> Setup:
    setup = default_registry().get(setup_id)
    if sim_s is not None and sim_s < setup.protocol.timeout_s:
        proto = setup.protocol.model_copy(update={"timeout_s": sim_s})
        setup = setup.model_copy(update={"protocol": proto})
    return setup


def digest_lines(sample: Iterable[tuple[str, str, str, float | None]]) -> Iterable[str]:
    """Run every entry of ``sample`` and yield its line."""
    for setup_id, explorer, merger, sim_s in sample:
        setup = _setup(setup_id, sim_s)
        seed = setup.protocol.seed_for(0)
        log = simulate(setup, explorer=explorer, merger=merger, seed=seed, run_index=0)
        card = score_run(log, setup)
        parts = runlog_parts(log)
        whole = hashlib.sha256("".join(parts[k] for k in sorted(parts)).encode()).hexdigest()
        yield (
            f"{setup_id} {explorer}-{merger} seed={seed} runlog={whole} card={card_digest(card)} "
            + " ".join(f"{k}={parts[k][:12]}" for k in ("traj", "maps", "events", "meta"))
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer, shorter runs")
    parser.add_argument("--out", default=None, help="also write the lines to this file")
    args = parser.parse_args(argv)
    if argv is None and os.environ.get("PYTHONHASHSEED") != "0":
        # Set iteration order follows the string hash seed, which Python draws per process;
        # a fixed seed makes two trees' runs comparable even where an order depends on it.
        env = {**os.environ, "PYTHONHASHSEED": "0"}
        os.execve(sys.executable, [sys.executable, *sys.argv], env)
    sample = QUICK if args.quick else FULL
    lines: list[str] = []
    t0 = time.perf_counter()
    for line in digest_lines(sample):
        print(line, flush=True)
        lines.append(line)
    print(f"# {len(lines)} runs in {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    if args.out is not None:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
