"""Registries of explorer and merger plugins: :class:`mrscore.registry.Registry` of
zero-argument factories (usually classes), with :meth:`Registry.create` for a new instance.

Built-in baselines register with decorators (:func:`mrscore.sim.explorers.register_explorer`,
:func:`mrscore.sim.mergers.register_merger`). Third parties add their own without editing
mrscore, either by calling the decorators or through package entry points in the groups
``mrscore.explorers`` and ``mrscore.mergers``; an entry point's name is the plugin name and its
object a zero-argument factory::

    [project.entry-points."mrscore.explorers"]
    my_explorer = "my_package.explore:MyExplorer"
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Generic, TypeVar

from mrscore import registry
from mrscore.errors import SimulationError

T = TypeVar("T")


class Registry(registry.Registry[Callable[[], T]], Generic[T]):
    """Named zero-argument factories of one kind of plugin.

    Args:
        kind: what the plugins are ("explorer"), for messages.
        group: the entry-point group searched for third-party plugins.
    """

    def __init__(self, kind: str, group: str) -> None:
        super().__init__(kind, group, error=SimulationError)

    def create(self, name: str) -> T:
        """A new instance of plugin ``name``.

        Raises:
            SimulationError: no plugin has that name (the message suggests the closest).
        """
        return self.get(name)()


__all__ = ["Registry"]
