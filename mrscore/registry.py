"""The one registry type of mrscore: explorers, mergers, metrics, file kinds, trajectory readers
and the reference setups are each a :class:`Registry` (``docs/architecture.md``).

A registry maps names to entries. A name is ``name`` or ``namespace/name`` (Gymnasium's
convention). An entry is the object itself, or a ``"module:attribute"`` string that is
imported the first time the name is looked up, so that registering costs no import. Third
parties add entries without editing mrscore, by calling :meth:`Registry.register` or through
package entry points in the registry's group::

    [project.entry-points."mrscore.explorers"]
    my_explorer = "my_package.explore:MyExplorer"

A miss is one line that names the closest registered names ("did you mean ...?").
"""

from __future__ import annotations

import difflib
import importlib
import re
from collections.abc import Callable, Iterator
from importlib.metadata import entry_points
from typing import Generic, TypeVar, overload

from mrscore.errors import MrscoreError, RegistryError, problem

T = TypeVar("T")
E = TypeVar("E")

#: ``name`` or ``namespace/name``: letters, digits, ``_``, ``-`` and ``.``.
NAME_PATTERN = re.compile(r"^(?:[A-Za-z0-9][\w.\-]*/)?[A-Za-z0-9][\w.\-]*$")
_TARGET = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_][\w.]*$")


def load_target(target: str) -> object:
    """The object a ``"module:attribute"`` string names (the attribute may be dotted).

    Raises:
        ImportError, AttributeError: the module or the attribute does not exist.
    """
    module, _, attr = target.partition(":")
    found: object = importlib.import_module(module)
    for part in attr.split("."):
        found = getattr(found, part)
    return found


class Registry(Generic[T]):
    """Named entries of one kind.

    Args:
        kind: what the entries are ("explorer"), for messages.
        group: the entry-point group searched for third-party entries, if any.
        error: the error raised on a miss (a :class:`~mrscore.errors.MrscoreError`).
    """

    def __init__(
        self, kind: str, group: str | None = None, error: type[MrscoreError] = RegistryError
    ) -> None:
        self.kind = kind
        self.group = group
        self.error = error
        self._entries: dict[str, T | str] = {}
        self._entry_points_loaded = group is None

    # ------------------------------------------------------------------ adding

    @overload
    def register(self, name: str) -> Callable[[E], E]: ...

    @overload
    def register(self, name: str, entry: T | str) -> None: ...

    def register(self, name: str, entry: T | str | None = None) -> Callable[[E], E] | None:
        """Add ``entry`` under ``name``; without ``entry``, a decorator that adds what it
        decorates. A ``"module:attribute"`` string is imported on first lookup.

        Raises:
            MrscoreError (the registry's ``error``): an invalid name, or a name already
                registered to another entry.
        """
        if entry is not None:
            self._add(name, entry)
            return None

        def decorate(obj: E) -> E:
            self._add(name, obj)  # type: ignore[arg-type]
            return obj

        return decorate

    def _add(self, name: str, entry: T | str) -> None:
        if not NAME_PATTERN.match(name):
            raise self.error(
                problem(
                    None,
                    self.kind,
                    name,
                    "is not a valid name",
                    "use letters, digits, _ - . and at most one namespace/",
                )
            )
        old = self._entries.get(name)
        if old is not None and old is not entry and old != entry:
            raise self.error(
                problem(None, self.kind, name, "is already registered", "choose another name")
            )
        self._entries[name] = entry

    def unregister(self, name: str) -> None:
        """Remove ``name`` (a name that is not registered is ignored)."""
        self._entries.pop(name, None)

    # ------------------------------------------------------------------ looking up

    def _load_entry_points(self) -> None:
        if self._entry_points_loaded:
            return
        self._entry_points_loaded = True
        assert self.group is not None
        for ep in entry_points(group=self.group):
            self._entries.setdefault(ep.name, ep.value)

    def names(self) -> list[str]:
        """Every registered name, sorted (entry points included)."""
        self._load_entry_points()
        return sorted(self._entries)

    def in_order(self) -> list[str]:
        """Every registered name in the order of registration (entry points last), for
        registries whose order means something (the order of format detection)."""
        self._load_entry_points()
        return list(self._entries)

    def __contains__(self, name: object) -> bool:
        self._load_entry_points()
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def __len__(self) -> int:
        return len(self.names())

    def get(self, name: str) -> T:
        """The entry registered as ``name``, imported first if it was given as a
        ``"module:attribute"`` string.

        Raises:
            MrscoreError (the registry's ``error``): an unknown name, with the closest names;
                or an entry that cannot be imported.
        """
        self._load_entry_points()
        try:
            entry = self._entries[name]
        except KeyError:
            raise self.error(self.missing(name)) from None
        if isinstance(entry, str) and _TARGET.match(entry):
            try:
                loaded = load_target(entry)
            except (ImportError, AttributeError) as exc:
                raise self.error(
                    problem(
                        None,
                        self.kind,
                        name,
                        f"cannot be loaded from {entry!r} ({type(exc).__name__}: {exc})",
                        "install the package that provides it",
                    )
                ) from None
            self._entries[name] = loaded  # type: ignore[assignment]
            return loaded  # type: ignore[return-value]
        return entry  # type: ignore[return-value]

    def missing(self, name: str) -> str:
        """The one-line message for an unknown ``name``."""
        known = self.names()
        close = difflib.get_close_matches(name, known, n=3)
        if close:
            fix = "did you mean " + " or ".join(repr(c) for c in close) + "?"
        else:
            fix = f"use one of {', '.join(known)}" if known else f"no {self.kind} is registered"
        return problem(None, self.kind, name, f"no such {self.kind}", fix)


__all__ = ["NAME_PATTERN", "Registry", "load_target"]
