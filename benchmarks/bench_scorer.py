"""Scorer benchmark: prints figures, asserts nothing.

1. A 1,000,000-pose TUM trajectory, against ``evo_traj tum FILE`` on the same file in the same
   run (when evo is installed), each in a fresh process, several repetitions interleaved
   (median wall time and median CPU time, user + system, since the machine may be shared):

   - ``mrscore score --setup S --map M --trajectory FILE --json`` (a small setup file and its
     map, so the whole scoring run is included: start-up, setup, ground truth, reading, all
     metrics);
   - ``python -c`` reading the file and computing its path length (the exploration cost);
   - with ``--pinned-too`` (and ``taskset`` on the machine), ``mrscore score`` and evo again,
     each pinned to one CPU;
   - warm library calls in this process, with each reader of :mod:`mrscore.adapters._scan`:
     pyarrow's (large regular files) and numpy's ``loadtxt`` (every other file).

   Nothing is cached between the runs but what the operating system caches (the file's
   pages): every run parses the whole file and computes every metric.

2. Ground truth from a 4000 x 4000 map_server map resampled onto the scoring grid
   (``resample_classes``): same lattice, a coarser one, and a rotated map.
3. A ROS 2 mcap bag of large OccupancyGrid messages, several times larger than the memory
   the reader may use: read in a fresh process whose peak resident memory is reported with
   the bag's size.

Usage: ``python benchmarks/bench_scorer.py [--poses N] [--repeat K] [--pinned-too]
[--gt-side N] [--bag-mb MB] [--keep DIR]`` (``--gt-side 0 --bag-mb 0``: the TUM part only)
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np


def write_tum_file(path: Path, n: int) -> None:
    """A TUM file as recorders write it: 6-decimal stamps, 6-decimal poses, a header."""
    rng = np.random.default_rng(7)
    t = 1_305_031_102.175304 + np.arange(n) * 0.01
    steps = rng.normal(scale=0.01, size=(n, 2))
    xy = np.cumsum(steps, axis=0)
    yaw = np.cumsum(rng.normal(scale=0.01, size=n))
    table = np.zeros((n, 8))
    table[:, 0] = t
    table[:, 1:3] = xy
    table[:, 6] = np.sin(yaw / 2)
    table[:, 7] = np.cos(yaw / 2)
    with path.open("w") as fh:
        fh.write("# timestamp tx ty tz qx qy qz qw\n")
        np.savetxt(fh, table, fmt="%.6f")


_SETUP = """kind: setup
spec_version: 1
id: bench/room-v1
robot_types:
  - name: bot
    locomotion: {max_linear_speed_m_s: 1.0, max_angular_speed_rad_s: 1.0, footprint_radius_m: 0.2}
    laser: {beams: 90, field_of_view_deg: 180, max_range_m: 5.0, rate_hz: 5}
fleet:
  groups: [{robot_type: bot, count: 1}]
  start: {kind: explicit, poses: [{x_m: 5.0, y_m: 5.0}]}
environment:
  extent: {x_min_m: 0, y_min_m: 0, x_max_m: 10, y_max_m: 10}
  ground_truth: {kind: occupancy_map, yaml: gt.yaml}
protocol: {scoring_resolution_m: 0.1}
"""


def write_small_setup(folder: Path) -> tuple[Path, Path]:
    """A 10 m x 10 m room (a wall ring, 0.1 m cells) as a setup file and its map."""
    from mrscore.adapters.map_server import write_map
    from mrscore.maps.grid import OccupancyGrid

    room = np.zeros((100, 100), np.int8)
    room[0, :] = room[-1, :] = room[:, 0] = room[:, -1] = 100
    gt = write_map(OccupancyGrid(room, 0.1, (0.0, 0.0, 0.0)), folder / "gt.yaml")
    setup = folder / "room.setup.yaml"
    setup.write_text(_SETUP)
    return setup, Path(gt)


def fresh(cmd: list[str]) -> tuple[float, float, str]:
    """Wall time (s), CPU time (user + system, s) and stdout of one fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, out.stdout


def median_of(samples: list[tuple[float, float, str]]) -> tuple[float, float]:
    return statistics.median(s[0] for s in samples), statistics.median(s[1] for s in samples)


def warm(call: Callable[[], Any], repeat: int) -> float:
    """Median wall time (s) of ``repeat`` calls after one warm-up call."""
    call()
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        call()
        runs.append(time.perf_counter() - t0)
    return statistics.median(runs)


def bench_tum(folder: Path, n: int, repeat: int, pinned_too: bool) -> None:
    from mrscore.adapters import _scan
    from mrscore.adapters.trajectory_files import read_tum
    from mrscore.metrics.paths import path_length_m

    path = folder / "poses.tum"
    t0 = time.perf_counter()
    write_tum_file(path, n)
    size_mb = path.stat().st_size / 1e6
    print(f"TUM file: {n:,} poses, {size_mb:.1f} MB (written in {time.perf_counter() - t0:.1f} s)")
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"CPUs this process may use: {cpus}")
    setup, gt = write_small_setup(folder)

    reader = (
        "from mrscore.adapters.trajectory_files import read_tum\n"
        "from mrscore.metrics.paths import path_length_m\n"
        f"print(path_length_m(read_tum({str(path)!r})))"
    )
    cli = [sys.executable, "-c", "from mrscore.cli import main; main()"]
    cli += ["score", "--setup", str(setup), "--map", str(gt)]
    cli += ["--trajectory", f"robot_0={path}", "--json"]
    evo = shutil.which("evo_traj")
    pin = ["taskset", "-c", "0"] if pinned_too and shutil.which("taskset") else None
    if pinned_too and pin is None:
        print("  taskset not found: no pinned runs")
    runs: dict[str, list[tuple[float, float, str]]] = {
        k: [] for k in ("cli", "reader", "evo", "cli pinned", "evo pinned")
    }
    for _ in range(repeat):  # interleaved, so that all see the same load on the machine
        runs["cli"].append(fresh(cli))
        runs["reader"].append(fresh([sys.executable, "-c", reader]))
        if evo is not None:
            runs["evo"].append(fresh([evo, "tum", str(path)]))
        if pin is not None:
            runs["cli pinned"].append(fresh(pin + cli))
            if evo is not None:
                runs["evo pinned"].append(fresh([*pin, evo, "tum", str(path)]))
    cost_fresh = float(runs["reader"][0][2])

    def read_and_cost() -> float:
        return path_length_m(read_tum(path))

    def with_reader(name: str) -> float:
        """Warm median with one of the readers forced."""
        saved = _scan.ARROW_AFTER_BYTES
        _scan.ARROW_AFTER_BYTES = 0 if name == "pyarrow" else 10**15
        try:
            return warm(read_and_cost, repeat)
        finally:
            _scan.ARROW_AFTER_BYTES = saved

    warm_times = {name: with_reader(name) for name in ("pyarrow", "loadtxt")}
    cost = read_and_cost()

    def row(label: str, wall_cpu: tuple[float, float]) -> None:
        print(f"  {label:<66} {wall_cpu[0]:6.3f} / {wall_cpu[1]:.3f}")

    med = {k: median_of(v) for k, v in runs.items() if v}
    print(f"medians of {repeat} fresh processes (wall s / CPU s):")
    row("mrscore score --setup S --map M --trajectory FILE --json", med["cli"])
    row("python -c 'read_tum + path_length_m'", med["reader"])
    if "evo" in med:
        row("evo_traj tum FILE", med["evo"])
    else:
        print("  evo_traj not installed (pip install evo): no comparison")
    if "cli pinned" in med:
        row("taskset -c 0 mrscore score ... --json", med["cli pinned"])
    if "evo pinned" in med:
        row("taskset -c 0 evo_traj tum FILE", med["evo pinned"])
    print(f"warm library call, read + cost (median of {repeat}):")
    for name, label in (("pyarrow", "pyarrow reader"), ("loadtxt", "loadtxt reader")):
        print(f"  {label + ':':<18}{warm_times[name]:.3f} s")
    print(f"  cost = {cost:.3f} m (fresh process: {cost_fresh:.3f} m)")
    if "evo" not in med:
        return
    evo_med = med["evo"]
    print("ratio evo / mrscore (wall, CPU):")
    pairs = [("fresh mrscore score", "evo", "cli"), ("fresh read + cost", "evo", "reader")]
    pairs += [("pinned mrscore score", "evo pinned", "cli pinned")]
    for label, e, m in pairs:
        if e in med and m in med:
            print(f"  {label:<21} {med[e][0] / med[m][0]:5.1f}x {med[e][1] / med[m][1]:5.1f}x")
    print(f"  {'warm, best reader':<21} {evo_med[0] / min(warm_times.values()):5.1f}x")


def bench_ground_truth(side: int, repeat: int) -> None:
    from mrscore.maps.grid import OccupancyGrid
    from mrscore.maps.ground_truth import resample_classes
    from mrscore.spec.setup import Extent

    rng = np.random.default_rng(11)
    blocks = rng.choice(np.array([-1, 0, 100], np.int8), size=(side // 8, side // 8))
    data = np.repeat(np.repeat(blocks, 8, axis=0), 8, axis=1)
    res = 0.05
    size_m = side * res
    extent = Extent(x_min_m=0.0, y_min_m=0.0, x_max_m=size_m, y_max_m=size_m)
    print(f"ground truth: a {side} x {side} map_server map of {res} m cells")
    cases = [
        ("same lattice", (0.0, 0.0, 0.0), res),
        ("coarser, 0.1 m (2 x 2 sub-samples)", (0.0, 0.0, 0.0), 0.1),
        ("rotated 0.3 rad", (size_m * 0.15, -size_m * 0.15, 0.3), res),
    ]
    for name, origin, target_res in cases:
        source = OccupancyGrid(data, res, origin)
        dt = warm(lambda: resample_classes(source, extent, target_res), repeat)  # noqa: B023
        print(f"  resample_classes, {name}: {dt:.3f} s")


# Peak resident memory of the process itself, MB: VmHWM belongs to the address space and is
# reset by exec (ru_maxrss is inherited from the forking parent on Linux).
_PEAK_MB = (
    "[int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmHWM')][0] / 1024"
)


def write_big_bag(path: Path, target_mb: float, side: int) -> tuple[int, float]:
    """An mcap bag: two robots' maps of side x side cells at 10 Hz, odometry at 50 Hz."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    g = ts.types
    n_maps = max(2, int(target_mb * 1e6 / (side * side)))
    t0_ns = 1_700_000_000 * 10**9

    def header(t_ns: int, frame: str) -> Any:
        return g["std_msgs/msg/Header"](
            stamp=g["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9),
            frame_id=frame,
        )

    def pose(x: float, y: float) -> Any:
        return g["geometry_msgs/msg/Pose"](
            position=g["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
            orientation=g["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        )

    data = np.full((side, side), -1, np.int8)
    vec = g["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {}
        for k in (1, 2):
            conns[("map", k)] = writer.add_connection(
                f"/robot_{k}/map", "nav_msgs/msg/OccupancyGrid", typestore=ts
            )
            conns[("odom", k)] = writer.add_connection(
                f"/robot_{k}/odom", "nav_msgs/msg/Odometry", typestore=ts
            )
        for i in range(n_maps // 2):
            t_ns = t0_ns + i * 100_000_000
            rows = min(side, 1 + i * side // max(1, n_maps // 2))
            data[:rows, :] = 0
            for k in (1, 2):
                info = g["nav_msgs/msg/MapMetaData"](
                    map_load_time=g["builtin_interfaces/msg/Time"](sec=0, nanosec=0),
                    resolution=0.05,
                    width=side,
                    height=side,
                    origin=pose(-25.0, -25.0),
                )
                msg = g["nav_msgs/msg/OccupancyGrid"](
                    header=header(t_ns, f"robot_{k}/map"), info=info, data=data.ravel()
                )
                raw = ts.serialize_cdr(msg, "nav_msgs/msg/OccupancyGrid")
                writer.write(conns[("map", k)], t_ns + k, raw)
                for j in range(5):
                    tj = t_ns + j * 20_000_000
                    odom = g["nav_msgs/msg/Odometry"](
                        header=header(tj, "odom"),
                        child_frame_id="base_link",
                        pose=g["geometry_msgs/msg/PoseWithCovariance"](
                            pose=pose(0.01 * (5 * i + j), float(k)), covariance=np.zeros(36)
                        ),
                        twist=g["geometry_msgs/msg/TwistWithCovariance"](
                            twist=g["geometry_msgs/msg/Twist"](linear=vec, angular=vec),
                            covariance=np.zeros(36),
                        ),
                    )
                    raw = ts.serialize_cdr(odom, "nav_msgs/msg/Odometry")
                    writer.write(conns[("odom", k)], tj + 10 + k, raw)
    size = sum(p.stat().st_size for p in path.iterdir())
    return n_maps, size / 1e6


def bench_bag(folder: Path, target_mb: float, side: int) -> None:
    path = folder / "big_bag"
    t0 = time.perf_counter()
    n_maps, size_mb = write_big_bag(path, target_mb, side)
    print(
        f"mcap bag: {n_maps} OccupancyGrid messages of {side} x {side} cells, "
        f"{size_mb:.0f} MB (written in {time.perf_counter() - t0:.1f} s)"
    )
    code = (
        "import time\n"
        "from mrscore.adapters.bags import read_bag\n"
        "from mrscore.adapters.profile import load_profile\n"
        "t0 = time.perf_counter()\n"
        f"c = read_bag({str(path)!r}, load_profile('generic'), sampling_rate_hz=5.0,"
        " progress=False)\n"
        "dt = time.perf_counter() - t0\n"
        f"peak = {_PEAK_MB}\n"
        "n = sum(len(t) for by in c.trajectories.values() for t in by.values())\n"
        "print(dt, peak, c.notes['messages_decoded'], c.notes['map_messages_skipped'], n)\n"
    )
    base = (
        "import mrscore.adapters.bags, mrscore.adapters.profile, rosbags.highlevel\n"
        f"print({_PEAK_MB})\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    dt, peak, decoded, skipped, poses = out.stdout.split()
    idle = subprocess.run([sys.executable, "-c", base], capture_output=True, text=True, check=True)
    print(
        f"read_bag: {float(dt):.1f} s, peak RSS {float(peak):.0f} MB "
        f"(interpreter + imports alone: {float(idle.stdout):.0f} MB) for a {size_mb:.0f} MB bag; "
        f"{decoded} messages decoded, {skipped} map messages skipped at 5 Hz, {poses} poses"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=5, help="fresh processes per command")
    parser.add_argument(
        "--pinned-too",
        action="store_true",
        help="also run mrscore score and evo pinned to one CPU (taskset -c 0)",
    )
    parser.add_argument("--gt-side", type=int, default=4000)
    parser.add_argument("--bag-mb", type=float, default=600.0)
    parser.add_argument("--map-side", type=int, default=1000)
    parser.add_argument("--keep", type=Path, default=None, help="write the files here")
    args = parser.parse_args()
    folder = args.keep or Path(tempfile.mkdtemp(prefix="mrscore-bench-"))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        bench_tum(folder, args.poses, args.repeat, args.pinned_too)
        if args.gt_side > 0:
            bench_ground_truth(args.gt_side, max(1, args.repeat // 2))
        if args.bag_mb > 0:
            bench_bag(folder, args.bag_mb, args.map_side)
    finally:
        if args.keep is None:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
