"""The stages of one simulation step, one module each, in the order the fleet loop runs them.

- :mod:`~mrscore.sim.stages.world`: the scene (pybullet world, exact outlines, doors, moving
  obstacles) and its scheduled events;
- :mod:`~mrscore.sim.stages.sensing`: which robots' scans are processed, their ranges;
- :mod:`~mrscore.sim.stages.mapping`: scans and bumper contacts into each robot's map;
- :mod:`~mrscore.sim.stages.exchange`: links, map transfers and merging;
- :mod:`~mrscore.sim.stages.planning`: who replans, and the explorer's goal;
- :mod:`~mrscore.sim.stages.motion`: path following, contacts, odometry;
- :mod:`~mrscore.sim.stages.recording`: pose samples and the RunLog.

:mod:`~mrscore.sim.stages.state` holds what they share (:class:`FleetState`); the loop itself
is :meth:`mrscore.sim.fleet.FleetSimulation.step`.
"""

from mrscore.sim.stages.state import DT_S, FleetState, RobotState

__all__ = ["DT_S", "FleetState", "RobotState"]
