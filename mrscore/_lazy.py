"""Names of a package imported on first use (PEP 562), so that importing the package stays
cheap and one submodule does not pull in the libraries of the others."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_exports(
    package: str, modules: Mapping[str, str], namespace: Mapping[str, object]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The module-level ``__getattr__`` and ``__dir__`` of a package with lazy names.

    Args:
        package: the package's dotted name (its ``__name__``), used in the error message.
        modules: exported name → dotted name of the module that defines it.
        namespace: the package's ``globals()``, listed by ``__dir__`` beside the lazy names.

    Returns:
        ``(__getattr__, __dir__)``: the first imports the defining module on first use and
        raises :class:`AttributeError` for a name not in ``modules``; the second lists the
        package's own globals and the lazy names, sorted.
    """

    def get_attr(name: str) -> Any:
        module = modules.get(name)
        if module is None:
            msg = f"module {package!r} has no attribute {name!r}"
            raise AttributeError(msg)
        return getattr(importlib.import_module(module), name)

    def list_names() -> list[str]:
        return sorted(set(namespace) | set(modules))

    return get_attr, list_names
