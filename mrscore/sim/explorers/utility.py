"""``utility``: Burgard et al. (2005), coordinated; the utility of targets near the goals of
robots it can communicate with is reduced, and the robot picks the best utility minus cost."""

from __future__ import annotations

import numpy as np

from mrscore.sim.explorers.base import register_explorer
from mrscore.sim.explorers.view import FrontierView


@register_explorer("utility")
class UtilityExplorer:
    """Burgard et al. (2005): maximise ``U - beta * V`` where V is my path cost normalised by
    the largest reachable one and U starts at 1 and is reduced by ``1 - d / laser range`` for
    every communicating robot's goal at distance ``d`` (the chance that robot sees the target).

    Args:
        beta: weight of the cost against the utility.
    """

    def __init__(self, beta: float = 1.0) -> None:
        self.beta = beta

    def reset(self, seed: int) -> None:
        pass

    def choose(self, view: FrontierView) -> int | None:
        d = view.distances_m()
        ok = np.isfinite(d)
        if not ok.any():
            return None
        utility = np.ones(len(view))
        for peer in view.peers.values():
            if peer.goal_xy_m is None:
                continue
            gap = np.hypot(
                view.frontier_xy_m[:, 0] - peer.goal_xy_m[0],
                view.frontier_xy_m[:, 1] - peer.goal_xy_m[1],
            )
            utility -= np.clip(1.0 - gap / view.laser_range_m, 0.0, None)
        cost = d / max(float(d[ok].max()), 1e-9)
        score = np.where(ok, utility - self.beta * cost, -np.inf)
        return int(np.argmax(score))


__all__ = ["UtilityExplorer"]
