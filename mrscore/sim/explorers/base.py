"""The :class:`Explorer` interface and the registry of explorers."""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, TypeVar, runtime_checkable

from mrscore.sim.explorers.view import FrontierView
from mrscore.sim.plugins import Registry

F = TypeVar("F", bound=Callable[[], object])


@runtime_checkable
class Explorer(Protocol):
    """Chooses the next goal of a robot. One instance serves every robot of a run."""

    def reset(self, seed: int) -> None:
        """Forget everything; called once before a run with the run's seed."""
        ...

    def choose(self, view: FrontierView) -> int | None:
        """Index into ``view.frontier_xy_m`` of the robot's next goal, or None to wait."""
        ...


_REGISTRY: Registry[Explorer] = Registry("explorer", "mrscore.explorers")


def register_explorer(name: str) -> Callable[[F], F]:
    """Decorator registering an :class:`Explorer` factory (e.g. the class) under ``name``."""
    return _REGISTRY.register(name)


def unregister_explorer(name: str) -> None:
    """Remove explorer ``name`` from the registry (no error if absent)."""
    _REGISTRY.unregister(name)


def explorers() -> list[str]:
    """Names of every registered explorer, sorted."""
    return _REGISTRY.names()


def create_explorer(name: str) -> Explorer:
    """A new explorer called ``name``; raises :class:`~mrscore.errors.SimulationError` if
    unknown."""
    return _REGISTRY.create(name)


__all__ = ["Explorer", "create_explorer", "explorers", "register_explorer", "unregister_explorer"]
