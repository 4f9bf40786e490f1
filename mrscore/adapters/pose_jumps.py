"""Pose jumps in ingested trajectories: steps faster than any robot of the setup moves,
warned about and recorded in the RunLog's notes (the poses are kept)."""

from __future__ import annotations

import warnings

from mrscore.adapters.poses import AdapterWarning
from mrscore.runlog.model import natural_key
from mrscore.spec.setup import Setup
from mrscore.trajectories.trajectory import PoseSource, Trajectory

#: A step between two poses faster than this many times the setup's fastest robot type is a
#: jump (a corrupt pose or a relocalisation), not driving.
JUMP_SPEED_FACTOR = 10.0
#: Steps up to this length (metres) are never jumps, however short their time step: pose
#: noise between messages stamped milliseconds apart.
JUMP_TOLERANCE_M = 1.0


def jump_speed_bound_m_s(setup: Setup) -> float:
    """The fastest believable speed of any robot of ``setup`` (m/s):
    :data:`JUMP_SPEED_FACTOR` times the fastest robot type's ``max_linear_speed_m_s``."""
    fastest = max(rt.locomotion.max_linear_speed_m_s for rt in setup.robot_types)
    return JUMP_SPEED_FACTOR * fastest


def pose_jumps(
    setup: Setup,
    trajs: dict[str, dict[PoseSource, Trajectory]],
    where: dict[tuple[str, PoseSource], str],
    origin: float,
) -> dict[str, dict[str, dict[str, float | int]]]:
    """Warn (:class:`AdapterWarning`, one per trajectory) about steps faster than any robot
    of the setup moves, and return them for the RunLog's notes."""
    from mrscore.trajectories.jumps import find_jumps

    bound = jump_speed_bound_m_s(setup)
    found: dict[str, dict[str, dict[str, float | int]]] = {}
    for robot in sorted(trajs, key=natural_key):
        for src, tr in sorted(trajs[robot].items()):
            j = find_jumps(tr, bound, JUMP_TOLERANCE_M)
            if j.count == 0:
                continue
            t_rel = float(tr.t_s[j.first])
            found.setdefault(robot, {})[src] = {
                "count": j.count,
                "t_s": t_rel,
                "length_m": j.length_m,
                "dt_s": j.dt_s,
            }
            more = f"{j.count} jumps, the first" if j.count > 1 else "a jump"
            warnings.warn(
                f"{where.get((robot, src), 'input')}: robot {robot!r} ({src} poses): {more} at "
                f"t = {t_rel + origin:.6f} s ({t_rel:.3f} s into the run) of {j.length_m:.3g} m "
                f"in {j.dt_s:.3g} s ({j.speed_m_s:.3g} m/s), faster than any robot of the setup "
                f"moves (bound {bound:g} m/s: {JUMP_SPEED_FACTOR:g} x the fastest robot type); "
                "the path length counts it: check the log for a corrupt pose (--strict refuses "
                "such logs)",
                AdapterWarning,
                stacklevel=3,
            )
    return found
