"""Disk space of a RunLog per run, layout 2 (the previous writer) against layout 3.

Simulates a sample of the paper's sweep in this process — each terrain of
``paper2015/{loop,cross,zigzag,maze}-n{N}-v1`` at a few fleet sizes, both mergers, the
protocol's first seed — writes every run in both layouts, checks that layout 3 reads back with
the same content and the same ScoreCard, and prints kB per run and file. The sweep's average
is estimated as ``bench_sim.py`` estimates its time: per terrain and merger, sizes interpolated
linearly in the fleet size between the sampled ones over the sweep's 1..30 robots::

    python benchmarks/bench_storage.py [--sizes 1,10,30] [--terrains loop,cross,zigzag,maze]

With ``--sweep DIR`` (the folder of a finished ``mrscore run``) it measures instead of
estimating: every run's RunLog in ``DIR/runs`` as it is stored, and rewritten in the current
layout into a temporary folder, and prints the average kB per run and file over all of them::

    python benchmarks/bench_storage.py --sweep sweeps/ideal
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
        if _part(f.name) in out:  # a sweep's run folder holds its scorecard too
            out[_part(f.name)] += f.stat().st_size / 1024
    return out


def measure_sweep(sweep: Path) -> int:
    """Every RunLog of a finished sweep, as stored and rewritten in the current layout."""
    runs = sorted(p for p in (sweep / "runs").iterdir() if (p / "runlog.json").is_file())
    if not runs:
        print(f"{sweep}/runs: holds no RunLog; give the folder of a finished mrscore run",
              file=sys.stderr)
        return 2
    stored = dict.fromkeys(PARTS, 0.0)
    current = dict.fromkeys(PARTS, 0.0)
    layouts: dict[int, int] = {}
    work = Path(tempfile.mkdtemp(prefix="mrscore-storage-"))
    t0 = time.perf_counter()
    try:
        for k, run in enumerate(runs, start=1):
            log = read_runlog(run)
            layouts[log.meta.layout_version] = layouts.get(log.meta.layout_version, 0) + 1
            for p, kb in sizes_kb(run).items():
                stored[p] += kb
            new = write_runlog(log, work / "run")
            for p, kb in sizes_kb(new).items():
                current[p] += kb
            shutil.rmtree(new)
            if k % 100 == 0:
                print(f"  {k}/{len(runs)} runs ({time.perf_counter() - t0:.0f} s)", flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    n = len(runs)
    print(f"{sweep}: {n} runs (stored in layout " + ", ".join(
        f"{lay}: {c}" for lay, c in sorted(layouts.items())) + "), average kB per run:")
    for name, sums in (("as stored", stored), ("rewritten", current)):
        cells = ", ".join(f"{p} {sums[p] / n:.1f}" for p in PARTS)
        print(f"  {name}: {sum(sums.values()) / n:.1f} ({cells})")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1,10,30")
    parser.add_argument("--terrains", default="loop,cross,zigzag,maze")
    parser.add_argument("--mergers", default="greedy,probabilistic")
    parser.add_argument("--sweep", type=Path, default=None)
    args = parser.parse_args()
    if args.sweep is not None:
        return measure_sweep(args.sweep)
    sizes = [int(n) for n in args.sizes.split(",")]
    work = Path(tempfile.mkdtemp(prefix="mrscore-storage-"))
    rows: list[tuple[str, str, int, dict[str, float], dict[str, float], float, float]] = []
    print(f"{'setup':<26}{'merger':<14}" + "".join(f"{p:>20}" for p in (*PARTS, "total"))
          + "   write s (2 -> 3)")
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
                    old = write_runlog(log, work / f"{terrain}{n}{merger}-2", layout=2)
                    w1 = time.perf_counter() - t
                    t = time.perf_counter()
                    new = write_runlog(log, work / f"{terrain}{n}{merger}-3")
                    w2 = time.perf_counter() - t
                    back = score_run(read_runlog(new), setup).model_dump(exclude={"software"})
                    if back != card:
                        print(f"{setup.id} {merger}: layout 3 scores differently", file=sys.stderr)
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
    est = {2: dict.fromkeys(PARTS, 0.0), 3: dict.fromkeys(PARTS, 0.0)}
    groups = {(t, m) for t, m, *_ in rows}
    for terrain, merger in sorted(groups):
        mine = sorted((r for r in rows if (r[0], r[1]) == (terrain, merger)), key=lambda r: r[2])
        ns = [r[2] for r in mine]
        for layout, k in ((2, 3), (3, 4)):
            for p in PARTS:
                curve = np.interp(SWEEP_SIZES, ns, [r[k][p] for r in mine])
                est[layout][p] += float(curve.mean()) / len(groups)
    print()
    print("the paper's sweep, estimated average per run (kB):")
    for layout in (2, 3):
        cells = ", ".join(f"{p} {est[layout][p]:.0f}" for p in PARTS)
        print(f"  layout {layout}: {sum(est[layout].values()):.0f} ({cells})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
