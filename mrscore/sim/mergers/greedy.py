"""``greedy``: unknown cells take the other map's known value (Yamauchi 1998)."""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np

from mrscore.sim.mapping import L_FREE_MAX, L_OCC_MIN, LogOdds
from mrscore.sim.mergers.base import register_merger


@numba.njit(cache=True)
def _fill_unknown(out: LogOdds, other: LogOdds) -> None:
    """In place: the unknown cells of ``out`` take the known values of ``other``."""
    a = out.ravel()
    b = other.ravel()
    free_max = np.float32(L_FREE_MAX)
    occ_min = np.float32(L_OCC_MIN)
    for i in range(a.shape[0]):
        v = a[i]
        if free_max < v < occ_min:
            w = b[i]
            if w <= free_max or w >= occ_min:
                a[i] = w


@register_merger("greedy")
class GreedyMerger:
    """Unknown cells of my map take the other map's known value; known cells stay as they are
    (Yamauchi 1998, the paper's first merger). Idempotent: receiving the same map twice
    changes nothing."""

    idempotent = True

    def combine(self, maps: Sequence[LogOdds]) -> LogOdds:
        out = np.ascontiguousarray(maps[0], dtype=np.float32).copy()
        for m in maps[1:]:
            _fill_unknown(out, np.ascontiguousarray(m, dtype=np.float32))
        return out

    def fuse(self, own: LogOdds, received: LogOdds) -> LogOdds:
        return self.combine([own, received])


__all__ = ["GreedyMerger"]
