"""The :class:`Merger` interface and the registry of mergers."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol, TypeVar, runtime_checkable

from mrscore.sim.mapping import LogOdds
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

    A merger that adds evidence sets ``own_evidence = True``: a robot's map must then not take
    its own evidence back, nor a teammate's twice. The simulator keeps, beside every robot's
    map, a map of its own scans only, sends that, and gives a robot ``fuse(its own scans,
    combine(the last map received from each teammate))`` (docs/simulator.md, "Map merging").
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


def is_idempotent(merger: Merger) -> bool:
    """Whether ``merger`` declares ``idempotent = True`` (an optional attribute of the
    :class:`Merger` interface: a plugin need not define it)."""
    return bool(getattr(merger, "idempotent", False))


def uses_own_evidence(merger: Merger) -> bool:
    """Whether ``merger`` declares ``own_evidence = True`` (optional, as ``idempotent``)."""
    return bool(getattr(merger, "own_evidence", False))


def others_combiner(merger: Merger) -> Callable[[Sequence[LogOdds]], list[LogOdds]] | None:
    """The merger's optional ``combine_others`` method, or None when it has none."""
    method = getattr(merger, "combine_others", None)
    return method if callable(method) else None


__all__ = [
    "Merger",
    "create_merger",
    "is_idempotent",
    "mergers",
    "others_combiner",
    "register_merger",
    "unregister_merger",
    "uses_own_evidence",
]
