"""What-if: the paper's five metrics and the CPU of a sample of its sweep under another rule
for which scans the mapper processes.

The simulator processes a scan after 0.3 m or 0.3 rad of motion
(:data:`mrscore.sim.stages.sensing.MAP_UPDATE_M` and ``MAP_UPDATE_RAD``); gmapping's defaults,
which the authors' testbed ran, are 1.0 m and 0.5 rad. ::

    python benchmarks/map_update_whatif.py [--map-update 1.0,0.5]
        [--terrains loop,cross,zigzag,maze] [--sizes 2,10,30] [--runs 5] [--merger greedy]
        [--workers 2]

Every setup ``paper2015/{terrain}-n{size}-v1`` runs its protocol's first ``--runs`` seeds
twice, once with the simulator's rule and once with ``--map-update`` (the module's constants
set in the worker process before the run: a what-if, not an option of mrscore), and every run
is scored. Printed: per setup, the medians of the five metrics under both rules; per metric,
the median change of the what-if against the same seed's run today with its quartiles and a
Wilcoxon signed-rank test over all the pairs, and the number of setups whose two samples a
Mann-Whitney U test (:func:`mrscore.stats.compare.compare`) tells apart at 0.05; and the CPU
of the simulations under each rule. Prints figures, asserts nothing.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from mrscore.scoring.score import score_run
from mrscore.setups.registry import load_setup
from mrscore.sim import simulate
from mrscore.sim.stages import sensing
from mrscore.spec.scorecard import PAPER_METRICS

Task = tuple[str, int, str, tuple[float, float] | None]

#: The simulator's own rule, kept before any worker changes the module's constants.
TODAY_M, TODAY_RAD = sensing.MAP_UPDATE_M, sensing.MAP_UPDATE_RAD


def run_one(task: Task) -> tuple[Task, float, dict[str, float | None]]:
    """Simulate and score one run; returns its CPU seconds and the five metrics."""
    setup_id, index, merger, rule = task
    sensing.MAP_UPDATE_M, sensing.MAP_UPDATE_RAD = rule or (TODAY_M, TODAY_RAD)
    setup = load_setup(setup_id)
    t0 = time.process_time()
    log = simulate(setup, merger=merger, seed=setup.protocol.seed_for(index), run_index=index)
    cpu = time.process_time() - t0
    card = score_run(log, setup)
    return task, cpu, {m: card.metrics[m].value for m in PAPER_METRICS if m in card.metrics}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map-update", default="1.0,0.5", help="M,RAD of the what-if rule")
    parser.add_argument("--terrains", default="loop,cross,zigzag,maze")
    parser.add_argument("--sizes", default="2,10,30")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--merger", default="greedy")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    metres, radians = (float(v) for v in args.map_update.split(","))
    rule = (metres, radians)
    terrains, sizes = args.terrains.split(","), [int(n) for n in args.sizes.split(",")]
    setups = [f"paper2015/{t}-n{n}-v1" for t in terrains for n in sizes]
    # The largest fleets (the longest runs) first, so that the pool's last minutes are not one
    # run alone.
    tasks: list[Task] = [
        (f"paper2015/{t}-n{n}-v1", i, args.merger, r)
        for n in sorted(sizes, reverse=True)
        for t in terrains
        for i in range(args.runs)
        for r in (None, rule)
    ]
    print(
        f"{len(tasks)} runs: today's rule {TODAY_M} m / {TODAY_RAD} rad against "
        f"{metres} m / {radians} rad, {args.merger} merger",
        flush=True,
    )
    results: dict[Task, tuple[float, dict[str, float | None]]] = {}
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        for done, (task, cpu, metrics) in enumerate(pool.map(run_one, tasks), 1):
            results[task] = (cpu, metrics)
            if done % 10 == 0 or done == len(tasks):
                print(f"  {done}/{len(tasks)} runs", file=sys.stderr, flush=True)

    from scipy import stats

    from mrscore.stats.compare import compare

    def values(setup: str, r: tuple[float, float] | None, metric: str) -> list[float | None]:
        return [results[(setup, i, args.merger, r)][1].get(metric) for i in range(args.runs)]

    short = {m: m.replace("exploration_", "").replace("map_", "") for m in PAPER_METRICS}
    print(f"\nmedians, today -> what-if ({args.runs} runs each)")
    print(f"{'setup':<28}" + "".join(f"{short[m]:>24}" for m in PAPER_METRICS))
    for s in setups:
        cells = []
        for m in PAPER_METRICS:
            a = [v for v in values(s, None, m) if v is not None]
            b = [v for v in values(s, rule, m) if v is not None]
            if a and b:
                cells.append(f"{statistics.median(a):.4g} -> {statistics.median(b):.4g}")
            else:
                cells.append("n/a")
        print(f"{s:<28}" + "".join(f"{c:>24}" for c in cells))

    print("\nper metric, over every pair (same setup and seed):")
    print(
        f"{'metric':<24}{'median change':>14}{'quartiles':>20}{'Wilcoxon p':>12}"
        f"{'setups apart (MWU p<0.05)':>28}"
    )
    for m in PAPER_METRICS:
        rel = []
        for s in setups:
            for x, y in zip(values(s, None, m), values(s, rule, m), strict=True):
                if x is not None and y is not None and x != 0:
                    rel.append(y / x - 1.0)
        apart = sum(compare(values(s, rule, m), values(s, None, m)).significant for s in setups)
        if not rel:
            print(f"{m:<24}{'n/a':>14}")
            continue
        q1, q2, q3 = np.percentile(rel, [25, 50, 75])
        p = stats.wilcoxon(rel).pvalue if any(v != 0 for v in rel) else 1.0
        print(
            f"{m:<24}{q2:>+14.1%}{f'{q1:+.1%} .. {q3:+.1%}':>20}{p:>12.3g}"
            f"{f'{apart} of {len(setups)}':>28}"
        )

    cpu_today = sum(results[t][0] for t in tasks if t[3] is None)
    cpu_whatif = sum(results[t][0] for t in tasks if t[3] is not None)
    print(
        f"\nCPU of the simulations: {cpu_today:.0f} s today, {cpu_whatif:.0f} s with the what-if "
        f"({cpu_whatif / cpu_today:.2f}x)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
