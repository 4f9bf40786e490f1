"""Scorer benchmark: prints figures, asserts nothing.

1. A 1,000,000-pose TUM trajectory: mrscore reading it and computing its path length (the
   exploration cost) through the library, against ``evo_traj tum FILE`` on the same file in
   the same run (when evo is installed).
2. A ROS 2 mcap bag of large OccupancyGrid messages, several times larger than the memory
   the reader may use: read in a fresh process whose peak resident memory is reported with
   the bag's size.

Usage: ``python benchmarks/bench_scorer.py [--poses N] [--bag-mb MB] [--keep DIR]``
"""

from __future__ import annotations

import argparse
import math
import shutil
import subprocess
import sys
import tempfile
import time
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


def bench_tum(folder: Path, n: int) -> None:
    from mrscore.adapters.trajectory_files import read_tum
    from mrscore.metrics.paths import path_length_m

    path = folder / "poses.tum"
    t0 = time.perf_counter()
    write_tum_file(path, n)
    size_mb = path.stat().st_size / 1e6
    print(f"TUM file: {n:,} poses, {size_mb:.1f} MB (written in {time.perf_counter() - t0:.1f} s)")

    # First call in a fresh process: imports and the compiled scanner's on-disk cache included.
    code = (
        "import time; t0 = time.perf_counter();"
        "from mrscore.adapters.trajectory_files import read_tum;"
        "from mrscore.metrics.paths import path_length_m;"
        f"tr = read_tum({str(path)!r}); cost = path_length_m(tr);"
        "print(time.perf_counter() - t0, cost)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    cold_s, cold_cost = (float(v) for v in out.stdout.split())

    runs = []
    cost = math.nan
    for _ in range(3):
        t0 = time.perf_counter()
        tr = read_tum(path)
        cost = path_length_m(tr)
        runs.append(time.perf_counter() - t0)
    warm_s = min(runs)
    print(f"mrscore read + cost, in a fresh process (imports included): {cold_s:.3f} s")
    print(f"mrscore read + cost, warm (best of 3 library calls):       {warm_s:.3f} s")
    print(f"  cost = {cost:.3f} m (fresh process: {cold_cost:.3f} m)")

    evo = shutil.which("evo_traj")
    if evo is None:
        print("evo_traj not installed (pip install evo): no comparison")
        return
    t0 = time.perf_counter()
    subprocess.run([evo, "tum", str(path)], capture_output=True, check=True)
    evo_s = time.perf_counter() - t0
    print(f"evo_traj tum FILE (subprocess):                             {evo_s:.3f} s")
    print(
        f"ratio evo / mrscore: {evo_s / cold_s:.1f}x (fresh process), {evo_s / warm_s:.1f}x (warm)"
    )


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
    parser.add_argument("--bag-mb", type=float, default=600.0)
    parser.add_argument("--map-side", type=int, default=1000)
    parser.add_argument("--keep", type=Path, default=None, help="write the files here")
    args = parser.parse_args()
    folder = args.keep or Path(tempfile.mkdtemp(prefix="mrscore-bench-"))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        bench_tum(folder, args.poses)
        if args.bag_mb > 0:
            bench_bag(folder, args.bag_mb, args.map_side)
    finally:
        if args.keep is None:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
