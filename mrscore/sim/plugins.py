"""Registries of explorer and merger plugins.

Built-in baselines register with the decorators :func:`register_explorer` and
:func:`register_merger`. Third parties add their own without editing mrscore, either by calling
the decorators or through package entry points in the groups ``mrscore.explorers`` and
``mrscore.mergers``; an entry point's name is the plugin name and its object a zero-argument
factory (usually the class)::

    [project.entry-points."mrscore.explorers"]
    my_explorer = "my_package.explore:MyExplorer"
"""

from __future__ import annotations

import difflib
from collections.abc import Callable
from importlib.metadata import entry_points
from typing import Generic, TypeVar

from mrscore.errors import SimulationError, problem

T = TypeVar("T")
F = TypeVar("F", bound=Callable[[], object])


class Registry(Generic[T]):
    """Named zero-argument factories of one kind of plugin.

    Args:
        kind: what the plugins are ("explorer"), for messages.
        group: the entry-point group searched for third-party plugins.
    """

    def __init__(self, kind: str, group: str) -> None:
        self.kind = kind
        self.group = group
        self._factories: dict[str, Callable[[], T]] = {}
        self._entry_points_loaded = False

    def register(self, name: str) -> Callable[[F], F]:
        """Decorator registering a factory (class or function) under ``name``.

        Raises:
            SimulationError: if ``name`` is already taken by another factory.
        """

        def decorate(factory: F) -> F:
            old = self._factories.get(name)
            if old is not None and old is not factory:
                raise SimulationError(
                    problem(
                        None,
                        f"{self.kind} name",
                        name,
                        "is already registered",
                        "choose another name",
                    )
                )
            self._factories[name] = factory  # type: ignore[assignment]
            return factory

        return decorate

    def unregister(self, name: str) -> None:
        """Remove ``name`` (no error if absent)."""
        self._factories.pop(name, None)

    def _load_entry_points(self) -> None:
        if self._entry_points_loaded:
            return
        self._entry_points_loaded = True
        for ep in entry_points(group=self.group):
            if ep.name not in self._factories:
                self._factories[ep.name] = ep.load()

    def names(self) -> list[str]:
        """Every registered name, sorted (entry points included)."""
        self._load_entry_points()
        return sorted(self._factories)

    def create(self, name: str) -> T:
        """A new instance of plugin ``name``.

        Raises:
            SimulationError: if no plugin has that name (the message suggests the closest).
        """
        self._load_entry_points()
        factory = self._factories.get(name)
        if factory is None:
            close = difflib.get_close_matches(name, self._factories, n=1)
            hint = f"did you mean {close[0]!r}?" if close else ""
            known = ", ".join(sorted(self._factories))
            raise SimulationError(
                problem(
                    None,
                    self.kind,
                    name,
                    f"is not a registered {self.kind} ({known})",
                    hint or f"use one of them or register your own {self.kind}",
                )
            )
        return factory()


__all__ = ["Registry"]
