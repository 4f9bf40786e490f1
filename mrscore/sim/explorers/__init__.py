"""Exploration strategies (where each robot goes next) and the :class:`Explorer` interface.

When a robot needs a goal the simulator builds a :class:`FrontierView` of its own map and asks
the run's explorer to pick one of the frontier targets. Baselines:

- ``nearest_frontier``: Yamauchi (1998), decentralised; each robot heads for the nearest
  frontier on its own map (the strategy of the paper).
- ``utility``: Burgard et al. (2005), coordinated; the utility of targets near the goals of
  robots it can communicate with is reduced, and the robot picks the best utility minus cost.
- ``minpos``: Bautin et al. (2012); each robot picks the frontier for which it has the best
  rank (fewest communicating robots closer to it), ties broken by its own distance.

One baseline per module; importing this package registers them all.
"""

from mrscore.sim.explorers.base import (
    Explorer,
    create_explorer,
    explorers,
    register_explorer,
    unregister_explorer,
)
from mrscore.sim.explorers.minpos import MinPosExplorer

# The baselines register themselves on import.
from mrscore.sim.explorers.nearest_frontier import NearestFrontierExplorer
from mrscore.sim.explorers.utility import UtilityExplorer
from mrscore.sim.explorers.view import FrontierView, PeerInfo

__all__ = [
    "Explorer",
    "FrontierView",
    "MinPosExplorer",
    "NearestFrontierExplorer",
    "PeerInfo",
    "UtilityExplorer",
    "create_explorer",
    "explorers",
    "register_explorer",
    "unregister_explorer",
]
