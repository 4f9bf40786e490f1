"""``minpos``: Bautin et al. (2012); each robot picks the frontier for which it has the best
rank (fewest communicating robots closer to it), ties broken by its own distance."""

from __future__ import annotations

import numpy as np

from mrscore.sim.explorers.base import register_explorer
from mrscore.sim.explorers.view import FrontierView


@register_explorer("minpos")
class MinPosExplorer:
    """Bautin et al. (2012): for each frontier cluster, my rank is the number of communicating
    robots closer to it than me (path distances on my map); pick the cluster where my rank is
    lowest, then the nearest target in it."""

    def reset(self, seed: int) -> None:
        pass

    def choose(self, view: FrontierView) -> int | None:
        d = view.distances_m()
        ok = np.isfinite(d)
        if not ok.any():
            return None
        labels = view.clusters()
        # One representative target per cluster: the one nearest to me.
        reps: list[int] = []
        for lab in np.unique(labels[ok]):
            idx = np.flatnonzero((labels == lab) & ok)
            reps.append(int(idx[np.argmin(d[idx])]))
        rank = np.zeros(len(reps), dtype=np.int64)
        for peer in view.peers.values():
            dp = view.distances_from_m(peer.xy_m)
            rank += np.asarray([dp[i] < d[i] for i in reps], dtype=np.int64)
        order = sorted(range(len(reps)), key=lambda k: (rank[k], d[reps[k]]))
        return reps[order[0]]


__all__ = ["MinPosExplorer"]
