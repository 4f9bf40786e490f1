"""Whether the simulator's compiled kernels are in numba's on-disk cache yet.

The kernels are compiled on their first call and cached on disk (``cache=True``); the first
run of an installation spends tens of seconds compiling them. :func:`announce_compilation`
says so once on a terminal's stderr before that happens, so that the wait is not taken for a
hang.
"""

from __future__ import annotations

import importlib
import multiprocessing
import sys
from collections.abc import Iterable
from types import ModuleType
from typing import Any, TextIO

#: Kernels that every run calls, ``module:function``, each compiling the kernels it calls in
#: turn. A kernel that only some runs call (the oracle caster, one merger's) would leave the
#: cache cold for good in an installation that never calls it, so only these decide.
EVERY_RUN_KERNELS = (
    "mrscore.sim.mapping:map_scans",
    "mrscore.sim.motion:move_fleet",
    "mrscore.sim.paths:_dijkstra",
)

#: The line printed before a compilation.
COMPILING_MESSAGE = "mrscore: compiling the simulator's kernels, first run only (about 30 s)"

_announced = False


def cached_kernels(module: ModuleType) -> list[Any]:
    """The numba dispatchers of ``module`` that cache their compilation on disk."""
    from numba.core.registry import CPUDispatcher

    return [
        value
        for value in vars(module).values()
        if isinstance(value, CPUDispatcher)
        and getattr(value, "_cache", None) is not None
        and value.__module__ == module.__name__
    ]


def is_cold(dispatcher: Any) -> bool:
    """Whether ``dispatcher`` has no fresh compilation in the on-disk cache: no index file,
    one of another numba version, or one of an older source of the function (numba's own
    reading of its index, which returns nothing in all three cases)."""
    cache_file = getattr(dispatcher._cache, "_cache_file", None)
    if cache_file is None:  # a cache of another shape: assume it must compile
        return True
    try:
        return not cache_file._load_index()
    except Exception:  # an unreadable index is recompiled by numba too
        return True


def cold_kernels(dispatchers: Iterable[Any]) -> list[str]:
    """The names of the ``dispatchers`` that will compile on their first call."""
    return [d.py_func.__qualname__ for d in dispatchers if is_cold(d)]


def simulator_is_cold() -> bool:
    """Whether some kernel of the simulator will compile on its first call."""
    for ref in EVERY_RUN_KERNELS:
        module, name = ref.split(":")
        if is_cold(getattr(importlib.import_module(module), name)):
            return True
    return False


def announce_compilation(stream: TextIO | None = None) -> bool:
    """Print :data:`COMPILING_MESSAGE` on stderr when it is a terminal (or on ``stream``) if
    the simulator's kernels are not cached yet; at most once per process, and never in a child
    process (the sweep that starts pool workers says it before). Returns whether it printed."""
    global _announced
    if _announced or multiprocessing.parent_process() is not None:
        # Once per process; a pool worker's parent (the sweep) has said it already.
        return False
    target = stream if stream is not None else sys.stderr
    if stream is None and not target.isatty():
        # Only someone watching a terminal wonders about the wait; logs and pipes (whose
        # readers compare lines) stay as they were.
        return False
    _announced = True
    if not simulator_is_cold():
        return False
    print(COMPILING_MESSAGE, file=target, flush=True)
    return True


__all__ = [
    "COMPILING_MESSAGE",
    "EVERY_RUN_KERNELS",
    "announce_compilation",
    "cached_kernels",
    "cold_kernels",
    "is_cold",
    "simulator_is_cold",
]
