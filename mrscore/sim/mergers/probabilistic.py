"""``probabilistic``: log-odds fusion of the maps' evidence (Burgard et al. 2005)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mrscore.sim.mapping import L_CLAMP, L_FREE_MAX, L_OCC_MIN, LogOdds
from mrscore.sim.mergers.base import register_merger


@register_merger("probabilistic")
class ProbabilisticMerger:
    """Log-odds fusion: the occupancy evidence of the maps is added cell by cell and clamped to
    ±:data:`~mrscore.sim.mapping.L_CLAMP` (Burgard et al. 2005, the paper's second merger).
    A conflict (FREE here, OCCUPIED there) is decided by the stronger evidence; where the two
    cancel out into the unknown band, by the robot's own reading. Every robot's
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
        # A cell the robot's own scans and its teammates' know as opposite classes, whose sum
        # falls in the unknown band, has been seen, not missed: it keeps the robot's own
        # reading, as the greedy merger keeps it. Left unknown, it would stay a frontier that
        # no robot's visit can close (each new scan moves it back and forth across the band).
        conflict = ((own >= L_OCC_MIN) & (received <= L_FREE_MAX)) | (
            (own <= L_FREE_MAX) & (received >= L_OCC_MIN)
        )
        undecided = conflict & (out > L_FREE_MAX) & (out < L_OCC_MIN)
        out[undecided] = own[undecided]
        return out


__all__ = ["ProbabilisticMerger"]
