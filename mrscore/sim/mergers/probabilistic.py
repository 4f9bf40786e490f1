"""``probabilistic``: log-odds fusion of the maps' evidence (Burgard et al. 2005)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mrscore.sim.mapping import L_CLAMP, LogOdds
from mrscore.sim.mergers.base import register_merger


@register_merger("probabilistic")
class ProbabilisticMerger:
    """Log-odds fusion: the occupancy evidence of the maps is added cell by cell and clamped to
    ±:data:`~mrscore.sim.mapping.L_CLAMP` (Burgard et al. 2005, the paper's second merger).
    A conflict (FREE here, OCCUPIED there) is decided by the stronger evidence. Every robot's
    evidence is counted once (``own_evidence``): the maps combined are the robots' own scans,
    not maps that already hold the others' evidence, which summed again at every exchange
    would multiply it by the group's size until no robot's own scans could change a cell."""

    own_evidence = True

    def combine(self, maps: Sequence[LogOdds]) -> LogOdds:
        out = maps[0].copy()
        for m in maps[1:]:
            out += m
        return out

    def combine_others(self, maps: Sequence[LogOdds]) -> list[LogOdds]:
        """For every map the sum of all the others: the total minus itself."""
        total = self.combine(maps)
        return [total - m for m in maps]

    def fuse(self, own: LogOdds, received: LogOdds) -> LogOdds:
        out: LogOdds = np.clip(own + received, -L_CLAMP, L_CLAMP).astype(np.float32)
        return out


__all__ = ["ProbabilisticMerger"]
