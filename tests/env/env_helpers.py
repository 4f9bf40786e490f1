"""Shared helpers of the environment tests: setups capped to a short timeout, and a RunLog
comparison that is exact (arrays bit for bit, events, metadata but the wall clock)."""

from __future__ import annotations

import numpy as np

from mrscore.runlog.model import RunLog
from mrscore.setups.registry import load_setup
from mrscore.spec.setup import Setup


def capped(setup_id: str, timeout_s: float) -> Setup:
    """Reference setup ``setup_id`` with ``protocol.timeout_s`` = ``timeout_s``."""
    setup = load_setup(setup_id)
    proto = setup.protocol.model_copy(update={"timeout_s": timeout_s})
    return setup.model_copy(update={"protocol": proto})


def differences(a: RunLog, b: RunLog, *, ignore_meta: frozenset[str] = frozenset()) -> list[str]:
    """What differs between two RunLogs (empty: the same run, bit for bit)."""
    out: list[str] = []
    if sorted(a.trajectories) != sorted(b.trajectories):
        out.append("robots")
        return out
    for robot, by_source in a.trajectories.items():
        for source, ta in by_source.items():
            tb = b.trajectories[robot][source]
            for name in ("t_s", "xy_m", "yaw_rad"):
                x, y = getattr(ta, name), getattr(tb, name)
                if x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes():
                    out.append(f"trajectory {robot} {source} {name}")
    snaps_a, snaps_b = list(a.maps), list(b.maps)
    if len(snaps_a) != len(snaps_b):
        out.append("map snapshots")
    for sa, sb in zip(snaps_a, snaps_b, strict=False):
        if (sa.robot, sa.t_s) != (sb.robot, sb.t_s) or not np.array_equal(
            sa.grid.data, sb.grid.data
        ):
            out.append(f"map {sa.robot}")
        if not np.array_equal(sa.first_known_s, sb.first_known_s, equal_nan=True):
            out.append(f"first-known {sa.robot}")
    if [(e.t_s, e.kind, e.robot, e.data) for e in a.events] != [
        (e.t_s, e.kind, e.robot, e.data) for e in b.events
    ]:
        out.append("events")
    skip = {"wall_time_s", *ignore_meta}
    if a.meta.model_dump(exclude=skip) != b.meta.model_dump(exclude=skip):
        out.append("meta")
    return out
