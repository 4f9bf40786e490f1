"""The reference simulator: a pybullet world, a per-robot exploration stack (mapping, frontiers,
planning, path following, map exchange) and the explorer and merger baselines as plugins.

``simulate(setup)`` runs one setup and returns its :class:`~mrscore.runlog.model.RunLog`;
``simulate_options(setup, SimOptions(...))`` takes the same options as one object. The fleet
loop (:mod:`mrscore.sim.fleet`) drives the stages of :mod:`mrscore.sim.stages`; the compiled
kernels they call live beside them (:mod:`mrscore.sim.mapping`, :mod:`mrscore.sim.planning`,
:mod:`mrscore.sim.motion`, ...).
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
from mrscore.sim.fleet import (
    DT_S,
    EXCHANGE_PERIOD_S,
    FleetSimulation,
    LaserBackend,
    build_simulation,
    simulate,
    simulate_options,
)
from mrscore.sim.mergers import (
    GreedyMerger,
    Merger,
    ProbabilisticMerger,
    create_merger,
    mergers,
    register_merger,
    unregister_merger,
)
from mrscore.sim.options import SimOptions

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
    "SimOptions",
    "build_simulation",
    "create_explorer",
    "create_merger",
    "explorers",
    "mergers",
    "register_explorer",
    "register_merger",
    "simulate",
    "simulate_options",
    "unregister_explorer",
    "unregister_merger",
]
