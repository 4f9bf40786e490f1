"""Which navigation factor produces which trend: the paper2015 setups with the testbed's factors
switched on one at a time (docs/reproduction.md, "Ablation").

For every variant (``ideal``: none; one factor each; ``testbed``: all of them, as
``paper2015-testbed``) runs the reference explorer with the greedy merger (``--mergers``) on a
subset of the paper's sweep (``--terrains``, ``--sizes``, ``--runs`` seeds from the protocol),
scores every run as ``mrscore run`` does and prints, per variant and terrain, Spearman's rho
between fleet size and exploration time and cost, the fleet size of minimum median time and
cost, and the median time at every fleet size and the median map quality of every merger.

Usage: ``python benchmarks/ablation.py [--terrains loop,maze] [--sizes 1,4,11,20,30] [--runs 3]
[--workers 2] [--variants ideal,testbed] [--mergers greedy,probabilistic]``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Mapping
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

#: The testbed's factors (paper2015-testbed/sweep-v1), grouped as they act.
FACTORS: Mapping[str, Mapping[str, Any]] = {
    "peers as obstacles": {"peers_as_obstacles": True, "obstacle_range_m": 2.5},
    "inflation 0.55 m": {"inflation_radius_m": 0.55},
    "acceleration limits": {"max_linear_accel_m_s2": 2.5, "max_angular_accel_rad_s2": 3.2},
    "progress timeout 3 s": {"progress_timeout_s": 3.0},
    "scan-matching drift": {"localization": "scan_matching"},
}


def variants() -> dict[str, dict[str, Any] | None]:
    out: dict[str, dict[str, Any] | None] = {"ideal": None}
    for name, fields in FACTORS.items():
        out[name] = dict(fields)
    out["testbed"] = {k: v for fields in FACTORS.values() for k, v in fields.items()}
    return out


def _run(job: tuple[str, str, int, int, dict[str, Any] | None, str]) -> tuple[Any, ...]:
    from mrscore.scoring.score import score_run
    from mrscore.setups.registry import default_registry
    from mrscore.sim import simulate
    from mrscore.spec.setup import Navigation

    variant, terrain, n, run_index, nav, merger = job
    setup = default_registry().get(f"paper2015/{terrain}-n{n}-v1")
    if nav is not None:
        fields = dict(nav)
        update: dict[str, Any] = {"localization": fields.pop("localization", "perfect")}
        if fields:
            update["navigation"] = Navigation(**fields)
        robot = setup.robot_types[0].model_copy(update=update)
        setup = setup.model_copy(update={"robot_types": (robot,)})
    seeds = setup.protocol.seeds or [2015]
    t0 = time.process_time()
    log = simulate(setup, merger=merger, seed=seeds[run_index], run_index=run_index)
    card = score_run(log, setup)
    cpu = time.process_time() - t0
    values = {
        k: card.metrics[k].value for k in ("exploration_time", "exploration_cost", "map_quality")
    }
    return variant, terrain, n, run_index, card.status, values, cpu, merger


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--terrains", default="loop,maze")
    parser.add_argument("--sizes", default="1,4,11,20,30")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--variants", default=None, help="comma list; default all")
    parser.add_argument("--mergers", default="greedy", help="comma list of mergers")
    args = parser.parse_args()
    from scipy import stats

    chosen = variants()
    if args.variants:
        chosen = {k: v for k, v in chosen.items() if k in args.variants.split(",")}
    terrains = args.terrains.split(",")
    sizes = [int(s) for s in args.sizes.split(",")]
    mergers = args.mergers.split(",")
    jobs = [
        (v, t, n, r, nav, m)
        for v, nav in chosen.items()
        for t in terrains
        for n in sizes
        for r in range(args.runs)
        for m in mergers
    ]
    results: list[tuple[Any, ...]] = []
    wall = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        for k, res in enumerate(pool.map(_run, jobs), 1):
            results.append(res)
            print(f"\r{k}/{len(jobs)} runs", end="", flush=True)
    print(f"\n{len(jobs)} runs in {time.perf_counter() - wall:.0f} s")
    cpu = {v: sum(r[6] for r in results if r[0] == v) for v in chosen}
    print("| variant | terrain | ok | ρ(n, time) | ρ(n, cost) | best n (time) | best n (cost) |")
    print("|---|---|---|---|---|---|---|")
    for v in chosen:
        for t in terrains:
            rows = [r for r in results if r[0] == v and r[1] == t]
            ok = [r for r in rows if r[4] == "success"]
            line = [v, t, f"{len(ok)}/{len(rows)}"]
            for metric in ("exploration_time", "exploration_cost"):
                pts = [(r[2], r[5][metric]) for r in ok if r[5][metric] is not None]
                rho = stats.spearmanr(*zip(*pts, strict=True)).statistic if len(pts) > 2 else np.nan
                line.append(f"{rho:+.2f}")
            for metric in ("exploration_time", "exploration_cost"):
                med = {
                    n: np.median([r[5][metric] for r in ok if r[2] == n])
                    for n in sizes
                    if any(r[2] == n for r in ok)
                }
                line.append(str(min(med, key=med.__getitem__)) if med else "-")
            print("| " + " | ".join(line) + " |")
    print()
    print("| variant | terrain | " + " | ".join(f"n={n}" for n in sizes) + " |")
    print("|---|---|" + "---|" * len(sizes))
    for v in chosen:
        for t in terrains:
            cells = []
            for n in sizes:
                times = [
                    r[5]["exploration_time"]
                    for r in results
                    if r[0] == v and r[1] == t and r[2] == n and r[4] == "success"
                ]
                cells.append(f"{np.median(times):.0f}" if times else "failed")
            print(f"| {v} | {t} | " + " | ".join(cells) + " |")
    print()
    print("| variant | terrain | " + " | ".join(f"quality {m}" for m in mergers) + " |")
    print("|---|---|" + "---|" * len(mergers))
    for v in chosen:
        for t in terrains:
            cells = []
            for m in mergers:
                q = [
                    r[5]["map_quality"]
                    for r in results
                    if r[0] == v and r[1] == t and r[7] == m and r[4] == "success"
                    and r[5]["map_quality"] is not None
                ]  # fmt: skip
                cells.append(f"{np.median(q):.4f}" if q else "-")
            print(f"| {v} | {t} | " + " | ".join(cells) + " |")
    print("CPU seconds per variant: " + ", ".join(f"{v} {c:.0f}" for v, c in cpu.items()))


if __name__ == "__main__":
    main()
