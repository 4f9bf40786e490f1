"""Velocity commands: the fleet moved by commanded velocities instead of the path follower.

:class:`CommandedMotion` is the motion stage with the follower's command replaced by the
agent's: :func:`mrscore.sim.motion.move_by_commands`, the step that
:func:`~mrscore.sim.motion.move_fleet` takes after the follower (the same integration, contact
rule, scan-matching errors, odometry noise and dead reckoning), and the same collision events,
bumper marks and blocked timers as :class:`~mrscore.sim.stages.motion.MotionStage`.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from mrscore.sim.motion import move_by_commands
from mrscore.sim.raycast import BUCKET_M
from mrscore.sim.stages.motion import MotionStage
from mrscore.sim.stages.state import DT_S

FloatArray = npt.NDArray[np.float64]


class CommandedMotion(MotionStage):
    """The motion stage moving the fleet by velocity commands (set :attr:`command` before
    each :meth:`move`)."""

    command: FloatArray

    def move(self) -> None:
        robots = self.fleet.robots
        n = len(robots)
        if not hasattr(self, "command"):
            self.command = np.zeros((n, 3))
        m = self._pack()
        m.path_index[:] = [r.path_index for r in robots]
        noise = self.fleet.rng.standard_normal((3, n))
        match_noise = self._match_noise()
        ei = self.world.edge_index
        result = move_by_commands(
            DT_S, self.command, np.ones(n, dtype=np.bool_), m.pose, m.est, m.radii, m.keep,
            m.perfect, m.pos_std, m.rot_std, noise, m.matched, m.match, m.err, match_noise,
            self._moving(), ei.edges, ei.start, ei.index, ei.origin[0], ei.origin[1], BUCKET_M,
            ei.rows, ei.cols,
        )  # fmt: skip
        self._unpack(m, *result)


__all__ = ["CommandedMotion"]
