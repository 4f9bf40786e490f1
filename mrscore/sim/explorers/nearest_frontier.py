"""``nearest_frontier``: Yamauchi (1998), decentralised; each robot heads for the nearest
frontier on its own map (the strategy of the paper)."""

from __future__ import annotations

from mrscore.sim.explorers.base import register_explorer
from mrscore.sim.explorers.view import FrontierView


@register_explorer("nearest_frontier")
class NearestFrontierExplorer:
    """Yamauchi (1998): go to the nearest reachable frontier of my own map."""

    def reset(self, seed: int) -> None:
        pass

    def choose(self, view: FrontierView) -> int | None:
        return view.nearest()


__all__ = ["NearestFrontierExplorer"]
