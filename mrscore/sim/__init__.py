"""The reference simulator: a pybullet world, a per-robot exploration stack (mapping, frontiers,
planning, path following, map exchange) and the explorer and merger baselines as plugins.

``simulate(setup)`` runs one setup and returns its :class:`~mrscore.runlog.model.RunLog`.
"""

from mrscore.sim.explorers import (
    Explorer,
    FrontierView,
    PeerInfo,
    create_explorer,
    explorers,
    register_explorer,
    unregister_explorer,
)
from mrscore.sim.fleet import DT_S, EXCHANGE_PERIOD_S, FleetSimulation, LaserBackend, simulate
from mrscore.sim.mergers import (
    GreedyMerger,
    Merger,
    ProbabilisticMerger,
    create_merger,
    mergers,
    register_merger,
    unregister_merger,
)

__all__ = [
    "DT_S",
    "EXCHANGE_PERIOD_S",
    "Explorer",
    "FleetSimulation",
    "FrontierView",
    "GreedyMerger",
    "LaserBackend",
    "Merger",
    "PeerInfo",
    "ProbabilisticMerger",
    "create_explorer",
    "create_merger",
    "explorers",
    "mergers",
    "register_explorer",
    "register_merger",
    "simulate",
    "unregister_explorer",
    "unregister_merger",
]
