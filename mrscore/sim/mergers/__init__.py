"""Map merging baselines (the two of the paper) and the :class:`Merger` interface.

Maps are log-odds arrays (float32) in the common ground-truth frame: robots know their
initial positions, as in the paper's map_merging package, so no alignment is needed.

One baseline per module; importing this package registers them all.
"""

from mrscore.sim.mergers.base import (
    Merger,
    create_merger,
    mergers,
    register_merger,
    unregister_merger,
)
from mrscore.sim.mergers.greedy import GreedyMerger
from mrscore.sim.mergers.probabilistic import ProbabilisticMerger

__all__ = [
    "GreedyMerger",
    "Merger",
    "ProbabilisticMerger",
    "create_merger",
    "mergers",
    "register_merger",
    "unregister_merger",
]
