"""Localisation by scan matching: a bounded pose error, and the random stream it is drawn from.

A robot type with ``localization: scan_matching`` maps and plans at its true pose plus an
error (dx, dy in the world frame, dyaw) whose components each follow an Ornstein-Uhlenbeck
process (docs/simulator.md, "Localisation by scan matching"): the error diffuses with
intensity ``drift_std`` (per sqrt(second)) and is pulled back toward zero with the time
constant ``tau = correction_time_s``, which stands for scan matching registering each scan
against the map. Its stationary standard deviation is ``drift_std * sqrt(tau / 2)``.

The process is discretised exactly over a step of ``dt`` seconds::

    e <- e * exp(-dt / tau) + drift_std * sqrt(tau / 2 * (1 - exp(-2 dt / tau))) * z

with ``z`` a standard normal draw, so the error has the continuous process's law at every
step whatever ``dt`` is. Every robot starts with no error (the map's frame is its start pose).

The draws come from a random stream of their own (:func:`scan_matching_rng`), so that a run
whose robots do not localise by scan matching draws exactly the numbers it drew before the
mode existed.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def ou_step(e: float, dt: float, tau: float, drift_std: float, z: float) -> float:
    """The error ``e`` after one step of ``dt`` seconds of the Ornstein-Uhlenbeck process of
    intensity ``drift_std`` and time constant ``tau`` (exact discretisation), given the
    standard normal draw ``z``."""
    decay = math.exp(-dt / tau)
    # 1 - exp(-2 dt / tau), written with expm1 so that it keeps its digits when dt << tau.
    spread = drift_std * math.sqrt(0.5 * tau * -math.expm1(-2.0 * dt / tau))
    return e * decay + spread * z


def stationary_std(drift_std: float, tau: float) -> float:
    """Standard deviation of the error once the process has forgotten its start,
    ``drift_std * sqrt(tau / 2)``."""
    return drift_std * math.sqrt(tau / 2.0)


def scan_matching_rng(seed: int) -> np.random.Generator:
    """The stream of the scan-matching errors of the run of ``seed``: the first child of the
    run's seed sequence (``SeedSequence(seed).spawn(1)[0]``). The run's own stream is
    ``default_rng(seed)``, the parent's, which spawning leaves untouched, and the two are
    independent."""
    return np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])


__all__ = ["ou_step", "scan_matching_rng", "stationary_std"]
