"""Map merging baselines (the two of the paper) and the :class:`Merger` interface.

Maps are log-odds arrays (float32) in the common ground-truth frame: robots know their
initial positions, as in the paper's map_merging package, so no alignment is needed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol, TypeVar, runtime_checkable

import numba
import numpy as np

from mrscore.sim.mapping import L_CLAMP, L_FREE_MAX, L_OCC_MIN, LogOdds
from mrscore.sim.plugins import Registry


@runtime_checkable
class Merger(Protocol):
    """How a robot folds maps it receives into its own.

    ``combine`` joins several maps into one message; it must be associative (the simulator
    combines the maps of a group of robots in prefix/suffix order to give every member the
    combination of all the others). ``fuse`` applies a received combination to a robot's own
    map. Neither may modify its arguments.

    A merger may also offer ``combine_others(maps) -> list`` returning, for every map, the
    combination of all the others (when it has a cheaper way than prefix/suffix combines).

    A merger may set ``idempotent = True`` when ``fuse(own, combine([..., own, ...]))`` equals
    ``fuse(own, combine([...]))`` (receiving one's own map back changes nothing); the simulator
    then sends one combination to a whole group instead of one per member.
    """

    def combine(self, maps: Sequence[LogOdds]) -> LogOdds:
        """One map from ``maps`` (at least one), same shape."""
        ...

    def fuse(self, own: LogOdds, received: LogOdds) -> LogOdds:
        """The robot's map after receiving ``received``."""
        ...


F = TypeVar("F", bound=Callable[[], object])

_REGISTRY: Registry[Merger] = Registry("merger", "mrscore.mergers")


def register_merger(name: str) -> Callable[[F], F]:
    """Decorator registering a :class:`Merger` factory under ``name``."""
    return _REGISTRY.register(name)


def unregister_merger(name: str) -> None:
    """Remove merger ``name`` from the registry (no error if absent)."""
    _REGISTRY.unregister(name)


def mergers() -> list[str]:
    """Names of every registered merger, sorted."""
    return _REGISTRY.names()


def create_merger(name: str) -> Merger:
    """A new merger called ``name``; raises :class:`~mrscore.errors.SimulationError` if unknown."""
    return _REGISTRY.create(name)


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


@register_merger("probabilistic")
class ProbabilisticMerger:
    """Log-odds fusion: the occupancy evidence of the maps is added cell by cell and clamped to
    ±:data:`~mrscore.sim.mapping.L_CLAMP` (Burgard et al. 2005, the paper's second merger).
    A conflict (FREE here, OCCUPIED there) is decided by the stronger evidence. Evidence that
    comes back in later exchanges is counted again; the clamp bounds the over-confidence."""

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


__all__ = [
    "GreedyMerger",
    "Merger",
    "ProbabilisticMerger",
    "create_merger",
    "mergers",
    "register_merger",
    "unregister_merger",
]
