"""The options of one simulated run, as one typed object: :class:`SimOptions`.

The laser caster of every run is pybullet's ray test (:meth:`mrscore.sim.world.World.cast`,
reproduced bit for bit by :mod:`mrscore.sim.trirays`). The 2-D caster of
:mod:`mrscore.sim.raycast` casts the same outlines and serves the simulator's motion model
(clearance to walls) and the tests, as an oracle of the ranges; it never produces a run: two
casters would give two different runs of one setup and seed (the 2-D one sees robots as exact
circles, pybullet as 16-sided prisms).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

from mrscore.errors import SimulationError, problem

#: How the simulator casts laser beams: one caster, pybullet's ray test (see the module docstring).
LaserBackend = Literal["pybullet"]
#: Every value :class:`SimOptions` accepts for ``laser_backend``.
LASER_BACKENDS: tuple[LaserBackend, ...] = ("pybullet",)
#: Why ``laser_backend="compiled"`` (an option of earlier versions) is refused.
COMPILED_REFUSED = (
    "the compiled caster is a test oracle, not a caster of runs: one setup and seed give one "
    "run, cast with pybullet's ray tests"
)


def check_laser_backend(value: object, field: str = "laser_backend") -> None:
    """Refuse anything but a caster of :data:`LASER_BACKENDS`.

    Raises:
        SimulationError: ``value`` is ``"compiled"`` (with why) or not a laser backend.
    """
    if value in LASER_BACKENDS:
        return
    if value == "compiled":
        raise SimulationError(problem(None, field, value, COMPILED_REFUSED, "use 'pybullet'"))
    raise SimulationError(problem(None, field, value, "is not a laser backend", "use 'pybullet'"))


@dataclass(frozen=True)
class SimOptions:
    """How to run one simulation of a setup.

    Attributes:
        explorer, merger: registered names (see :func:`mrscore.sim.explorers`,
            :func:`mrscore.sim.mergers`); recorded in the RunLog.
        seed: seed of every random draw (laser and odometry noise).
        run_index: recorded in the RunLog's metadata and run id.
        laser_backend: the laser caster, recorded in ``meta.notes["simulator"]``; only
            ``"pybullet"`` (see the module docstring).
        max_wall_s: wall-clock budget in seconds (None: unlimited); a run that exceeds it
            ends ``failed``.
        progress: called with the fraction of the timeout simulated so far (None: silent).

    Raises:
        SimulationError: on construction, for a laser backend other than ``"pybullet"``.
    """

    explorer: str = "nearest_frontier"
    merger: str = "greedy"
    seed: int = 0
    run_index: int = 0
    laser_backend: LaserBackend = "pybullet"
    max_wall_s: float | None = None
    progress: Callable[[float], None] | None = None

    def __post_init__(self) -> None:
        check_laser_backend(self.laser_backend)


__all__ = [
    "COMPILED_REFUSED",
    "LASER_BACKENDS",
    "LaserBackend",
    "SimOptions",
    "check_laser_backend",
]
