"""The start of an Amanatides-Woo grid traversal, shared by the map update
(:mod:`mrscore.sim.mapping`) and the ray caster (:mod:`mrscore.sim.raycast`)."""

from __future__ import annotations

import math

import numba


@numba.njit(cache=True)
def axis_start(g: float, d: float) -> tuple[int, float, float]:
    """One axis of a traversal that starts at grid coordinate ``g`` (cells) and moves ``d``
    cells per unit of the ray parameter t.

    Returns:
        ``(step, t_delta, t_max)``: the cell index step (+1 or -1), the t to cross one cell,
        and the t at which the ray leaves the start cell ``floor(g)``; both t are infinite
        when the ray does not move along this axis.
    """
    step = 1 if d > 0 else -1
    if d != 0.0:
        t_delta = abs(1.0 / d)
        cell = math.floor(g)
        t_max = ((cell + 1 - g) if d > 0 else (g - cell)) * t_delta
    else:
        t_delta = math.inf
        t_max = math.inf
    return step, t_delta, t_max


__all__ = ["axis_start"]
