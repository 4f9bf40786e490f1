"""Map scoring speed: a 4000 x 4000 ground-truth grid and explored maps of that size.

Prints wall-clock figures (best of ``--repeat``) for each stage of scoring a run:

* the explorable region E (8-connected labelling, shared with the simulator);
* resampling one map onto G on each path (same frame, sub-cell offset, rotated);
* preparing the metric inputs for one merged map with first-known times plus N robot maps
  (resampling, K ∩ E counts, crossing times, overlap, the end map's outside cells);
* evaluating every registered metric on them (map error, tolerance, per class, curve);
* the exploration cost over 1,000,000 poses;
* writing and lazily reading back a RunLog holding those maps;
* ``score_run`` end to end on a setup whose ground truth is that terrain as a map_server map
  (first call: hashing, reading and rasterising the ground truth; second call: cached).

Each figure is wall-clock time; CPU time of the process is shown beside it, which is the
better guide on a machine shared with other work.

Run: ``python benchmarks/bench_map_scoring.py [--size 4000] [--robots 2] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from mrscore.maps.regions import explorable_region
from mrscore.maps.resample import resample_to_grid
from mrscore.metrics.catalog import registered_metrics
from mrscore.metrics.inputs import prepare_inputs
from mrscore.metrics.paths import path_length_m
from mrscore.runlog.io import read_runlog, write_runlog
from mrscore.runlog.model import MERGED, InMemoryMaps, MapSnapshot, RunLog
from mrscore.spec.runlog import RunMeta
from mrscore.trajectories.trajectory import Trajectory

_CPU: dict[str, float] = {}


def best_of(repeat: int, fn: Callable[[], Any]) -> tuple[float, Any]:
    """Best wall-clock time of ``repeat`` calls and the last result; the CPU time of the best
    call is left in ``_CPU["last"]``."""
    best, out = math.inf, None
    for _ in range(repeat):
        c = time.process_time()
        t = time.perf_counter()
        out = fn()
        wall = time.perf_counter() - t
        if wall < best:
            best, _CPU["last"] = wall, time.process_time() - c
    return best, out


def cpu() -> str:
    return f"(cpu {_CPU['last'] * 1e3:7.1f} ms)"


def terrain(size: int, rng: np.random.Generator) -> np.ndarray:
    """Rooms of 100 cells with walls 2 cells thick and doors, and scattered blocks."""
    truth = np.full((size, size), FREE, np.int8)
    for k in range(0, size, 100):
        truth[k : k + 2, :] = OCCUPIED
        truth[:, k : k + 2] = OCCUPIED
    for k in range(50, size, 100):
        truth[:, k - 5 : k + 5][truth[:, k - 5 : k + 5] == OCCUPIED] = FREE  # doors in rows
        truth[k - 5 : k + 5, :][truth[k - 5 : k + 5, :] == OCCUPIED] = FREE  # and in columns
    truth[:2, :] = truth[-2:, :] = OCCUPIED
    truth[:, :2] = truth[:, -2:] = OCCUPIED
    blocks = rng.integers(2, size - 4, size=(size // 10, 2))
    for r, c in blocks:
        truth[r : r + 3, c : c + 3] = OCCUPIED
    return truth


def explored(truth: np.ndarray, fraction_rows: float, rng: np.random.Generator) -> np.ndarray:
    """The truth known on the first ``fraction_rows`` of the rows, with 0.1 % errors."""
    m = truth.copy()
    m[int(truth.shape[0] * fraction_rows) :, :] = UNKNOWN
    flip = rng.random(truth.shape) < 0.001
    m[flip & (m == FREE)] = OCCUPIED
    return m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=4000, help="cells per side of G")
    ap.add_argument("--robots", type=int, default=2, help="robot maps besides the merged one")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    n, repeat = args.size, args.repeat
    rng = np.random.default_rng(0)
    res = 0.05
    truth = terrain(n, rng)
    G = OccupancyGrid(truth, res)
    print(
        f"G: {n} x {n} cells at {res} m ({n * res:.0f} m x {n * res:.0f} m), {args.robots} robots"
    )

    t, region = best_of(repeat, lambda: explorable_region(truth, [(n // 2 + 20, n // 2 + 20)]))
    print(
        f"explorable region E:               {t * 1e3:8.1f} ms {cpu()}  |E| = {int(region.sum())}"
    )
    free_region = explorable_region(truth, [(n // 2 + 20, n // 2 + 20)], "free")

    merged = explored(truth, 0.995, rng)
    fk = np.where(merged != UNKNOWN, rng.uniform(0, 1500, size=merged.shape), np.nan)
    fk = fk.astype(np.float32)
    same = OccupancyGrid(merged, res)
    shifted = OccupancyGrid(merged, res, (-0.013, 0.021, 0.0))
    rotated = OccupancyGrid(merged, res, (0.0, 0.0, 0.002))
    for label, g in (("same frame", same), ("sub-cell offset", shifted), ("rotated", rotated)):

        def resample(g: OccupancyGrid = g) -> Any:
            return resample_to_grid(g, G)

        t, _ = best_of(repeat, resample)
        print(f"resample one map, {label:<16} {t * 1e3:8.1f} ms {cpu()}")

    snaps = [MapSnapshot(1500.0, MERGED, same, fk)]
    for i in range(args.robots):
        snaps.append(
            MapSnapshot(
                1500.0, f"robot_{i}", OccupancyGrid(explored(truth, 0.6 + 0.1 * i, rng), res), fk
            )
        )
    maps = InMemoryMaps(snaps)
    steps = 1_000_000
    ts = np.arange(steps, dtype=np.float64) * 0.0015
    xy = np.stack([np.cos(ts) * 50 + 100, np.sin(ts) * 50 + 100], axis=1)
    trajectory = Trajectory(ts, xy, np.zeros(steps))

    def prepare() -> Any:
        return prepare_inputs(
            G,
            region,
            maps,
            {"robot_0": trajectory},
            target_fraction=0.99,
            timeout_s=2000.0,
            sampling_rate_hz=5.0,
            free_region=free_region,
        )

    t_prep, inputs = best_of(repeat, prepare)
    cpu_prep = _CPU["last"]
    print(f"prepare inputs ({len(snaps)} maps):          {t_prep * 1e3:8.1f} ms {cpu()}")

    def evaluate() -> dict[str, Any]:
        out: dict[str, Any] = {}
        for spec in registered_metrics().values():
            out.update(spec.evaluate(inputs))
        return out

    t_eval, values = best_of(1, evaluate)  # cached curve: the first call is the honest one
    print(f"evaluate {len(values)} metric values:        {t_eval * 1e3:8.1f} ms {cpu()}")
    total_cpu = (cpu_prep + _CPU["last"]) * 1e3
    wall_ms = (t_prep + t_eval) * 1e3
    print(f"prepare + metrics:                 {wall_ms:8.1f} ms (cpu {total_cpu:7.1f} ms)")
    print(
        "  map_completeness = {:.4f}, map_quality = {:.4f}, exploration_time = {:.1f} s".format(
            values["map_completeness"].value,
            values["map_quality"].value,
            values["exploration_time"].value,
        )
    )

    t, length = best_of(repeat, lambda: path_length_m(trajectory, 10.0, 1400.0))
    print(f"exploration cost, 1,000,000 poses: {t * 1e3:8.1f} ms {cpu()}  {length:.1f} m")

    meta = RunMeta(run_id="bench", setup_id="bench/rooms-v1", setup_hash="0" * 64)
    runlog = RunLog(meta, {"robot_0": {"ground_truth": trajectory}}, maps)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        t_w, _ = best_of(1, lambda: write_runlog(runlog, out))
        size_mb = sum(p.stat().st_size for p in out.iterdir()) / 1e6
        print(f"write RunLog:                      {t_w * 1e3:8.1f} ms {cpu()}  {size_mb:.1f} MB")
        t_r, back = best_of(1, lambda: read_runlog(out))
        print(f"read RunLog (index + poses):       {t_r * 1e3:8.1f} ms {cpu()}")
        t_s, _ = best_of(1, lambda: back.maps.snapshot(MERGED, 0))
        print(f"load one {n} x {n} snapshot:      {t_s * 1e3:8.1f} ms {cpu()}")
        end_to_end(Path(tmp), truth, res, merged, fk)


def end_to_end(
    folder: Path, truth: np.ndarray, res: float, merged: np.ndarray, fk: np.ndarray
) -> None:
    """score_run on a setup whose ground truth is ``truth`` as a map_server map."""
    import yaml

    from mrscore.adapters.map_server import write_map
    from mrscore.scoring.score import score_run
    from mrscore.spec.hashing import setup_hash
    from mrscore.spec.loader import load_setup

    n = truth.shape[0]
    write_map(OccupancyGrid(truth, res), folder / "rooms.yaml")
    start = (n // 2 + 20.5) * res
    body = {
        "kind": "setup",
        "spec_version": 1,
        "id": "bench/rooms-v1",
        "robot_types": [
            {
                "name": "bot",
                "locomotion": {
                    "max_linear_speed_m_s": 1.0,
                    "max_angular_speed_rad_s": 3.0,
                    "footprint_radius_m": 0.2,
                },
                "laser": {"beams": 180, "field_of_view_deg": 180, "max_range_m": 30, "rate_hz": 5},
            }
        ],
        "fleet": {
            "groups": [{"robot_type": "bot", "count": 1}],
            "start": {"kind": "explicit", "poses": [{"x_m": start, "y_m": start}]},
        },
        "environment": {
            "extent": {"x_min_m": 0, "y_min_m": 0, "x_max_m": n * res, "y_max_m": n * res},
            "ground_truth": {"kind": "occupancy_map", "yaml": "rooms.yaml"},
        },
        "protocol": {"scoring_resolution_m": res},
    }
    (folder / "rooms.setup.yaml").write_text(yaml.safe_dump(body))
    setup = load_setup(folder / "rooms.setup.yaml")
    meta = RunMeta(
        run_id="bench", setup_id=setup.id, setup_hash=setup_hash(setup), robots=("robot_0",)
    )
    ts = np.arange(0, 1500.0, 0.2)
    trajectory = Trajectory(ts, np.stack([start + ts * 0.01, np.full(ts.size, start)], 1), ts * 0)
    maps = InMemoryMaps([MapSnapshot(1500.0, MERGED, OccupancyGrid(merged, res), fk)])
    runlog = RunLog(meta, {"robot_0": {"ground_truth": trajectory}}, maps)
    t1, _ = best_of(1, lambda: score_run(runlog, setup))
    print(f"score_run, first call:             {t1 * 1e3:8.1f} ms {cpu()}")
    t2, card = best_of(2, lambda: score_run(runlog, setup))
    print(f"score_run, ground truth cached:    {t2 * 1e3:8.1f} ms {cpu()}")
    print(f"  map_quality = {card.metrics['map_quality'].value:.4f}")


if __name__ == "__main__":
    main()
