"""Disk space of a RunLog per run, layout 1 (the previous writer) against layout 2.

Simulates a sample of the paper's sweep in this process — each terrain of
``paper2015/{loop,cross,zigzag,maze}-n{N}-v1`` at a few fleet sizes, both mergers, the
protocol's first seed — writes every run in both layouts, checks that layout 2 reads back with
the same content and the same ScoreCard, and prints kB per run and file. The sweep's average
is estimated as ``bench_sim.py`` estimates its time: per terrain and merger, sizes interpolated
linearly in the fleet size between the sampled ones over the sweep's 1..30 robots::

    python benchmarks/bench_storage.py [--sizes 1,10,30] [--terrains loop,cross,zigzag,maze]
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mrscore.runlog.io import read_runlog, write_runlog
from mrscore.scoring.score import score_run
from mrscore.setups.registry import default_registry
from mrscore.sim import simulate

PARTS = ("trajectories", "maps", "events", "meta")
SWEEP_SIZES = np.arange(1, 31)


def _part(name: str) -> str:
    return {"runlog.json": "meta", "events.jsonl": "events", "events.jsonl.zst": "events"}.get(
        name, name.split(".")[0]
    )


def sizes_kb(folder: Path) -> dict[str, float]:
    out = dict.fromkeys(PARTS, 0.0)
    for f in folder.iterdir():
        out[_part(f.name)] += f.stat().st_size / 1024
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1,10,30")
    parser.add_argument("--terrains", default="loop,cross,zigzag,maze")
    parser.add_argument("--mergers", default="greedy,probabilistic")
    args = parser.parse_args()
    sizes = [int(n) for n in args.sizes.split(",")]
    work = Path(tempfile.mkdtemp(prefix="mrscore-storage-"))
    rows: list[tuple[str, str, int, dict[str, float], dict[str, float], float, float]] = []
    print(f"{'setup':<26}{'merger':<14}" + "".join(f"{p:>20}" for p in (*PARTS, "total"))
          + "   write s (1 -> 2)")
    try:
        for terrain in args.terrains.split(","):
            for merger in args.mergers.split(","):
                for n in sizes:
                    setup = default_registry().get(f"paper2015/{terrain}-n{n}-v1")
                    seed = setup.protocol.seed_for(0)
                    log = simulate(setup, explorer="nearest_frontier", merger=merger,
                                   seed=seed, run_index=0)
                    card = score_run(log, setup).model_dump(exclude={"software"})
                    t = time.perf_counter()
                    old = write_runlog(log, work / f"{terrain}{n}{merger}-1", layout=1)
                    w1 = time.perf_counter() - t
                    t = time.perf_counter()
                    new = write_runlog(log, work / f"{terrain}{n}{merger}-2")
                    w2 = time.perf_counter() - t
                    back = score_run(read_runlog(new), setup).model_dump(exclude={"software"})
                    if back != card:
                        print(f"{setup.id} {merger}: layout 2 scores differently", file=sys.stderr)
                        return 1
                    a, b = sizes_kb(old), sizes_kb(new)
                    rows.append((terrain, merger, n, a, b, w1, w2))
                    cells = "".join(f"{a[p]:>10.1f} ->{b[p]:>7.1f}" for p in PARTS)
                    cells += f"{sum(a.values()):>10.1f} ->{sum(b.values()):>7.1f}"
                    print(f"{setup.id:<26}{merger:<14}{cells}   {w1:.2f} -> {w2:.2f}",
                          flush=True)
                    shutil.rmtree(old)
                    shutil.rmtree(new)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    # The sweep's average: per terrain and merger, interpolate over 1..30 robots.
    est = {1: dict.fromkeys(PARTS, 0.0), 2: dict.fromkeys(PARTS, 0.0)}
    groups = {(t, m) for t, m, *_ in rows}
    for terrain, merger in sorted(groups):
        mine = sorted((r for r in rows if (r[0], r[1]) == (terrain, merger)), key=lambda r: r[2])
        ns = [r[2] for r in mine]
        for layout, k in ((1, 3), (2, 4)):
            for p in PARTS:
                curve = np.interp(SWEEP_SIZES, ns, [r[k][p] for r in mine])
                est[layout][p] += float(curve.mean()) / len(groups)
    print()
    print("the paper's sweep, estimated average per run (kB):")
    for layout in (1, 2):
        cells = ", ".join(f"{p} {est[layout][p]:.0f}" for p in PARTS)
        print(f"  layout {layout}: {sum(est[layout].values()):.0f} ({cells})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
