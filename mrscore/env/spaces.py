"""The Gymnasium spaces of a robot's observation and action (see :mod:`mrscore.env.observe`
for what the arrays hold, ``docs/env.md`` for both)."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from mrscore.env.observe import OCCUPIED_CODE, ObservationOptions
from mrscore.spec.setup import Locomotion

INF = np.float32(np.inf)


def observation_space(
    robots: int, options: ObservationOptions, *, goals: bool, seed: int | None = None
) -> spaces.Dict:
    """The observation space of one robot of a fleet of ``robots``."""
    s = options.crop_cells
    parts: dict[str, spaces.Space[object]] = {
        "map": spaces.Box(0, OCCUPIED_CODE, shape=(s, s), dtype=np.uint8),
        "crop_origin": spaces.Box(-INF, INF, shape=(2,), dtype=np.float32),
        "pose": spaces.Box(-INF, INF, shape=(3,), dtype=np.float32),
        "t_s": spaces.Box(0.0, INF, shape=(1,), dtype=np.float32),
    }
    if robots > 1:
        parts["peers"] = spaces.Box(-INF, INF, shape=(robots - 1, 5), dtype=np.float32)
    if goals:
        parts["frontiers"] = spaces.Box(
            -INF, INF, shape=(options.max_frontiers, 4), dtype=np.float32
        )
        parts["needs_goal"] = spaces.Discrete(2)
    return spaces.Dict(parts, seed=seed)


def goal_space(bounds: tuple[float, float, float, float], seed: int | None = None) -> spaces.Box:
    """Goal actions: a point (x, y) of the map, metres; ``bounds`` = x_min, y_min, x_max,
    y_max of the map."""
    x0, y0, x1, y1 = bounds
    return spaces.Box(
        np.asarray([x0, y0], dtype=np.float32),
        np.asarray([x1, y1], dtype=np.float32),
        dtype=np.float32,
        seed=seed,
    )


def velocity_space(locomotion: Locomotion, seed: int | None = None) -> spaces.Box:
    """Velocity actions: (forward m/s, angular rad/s), or (forward, lateral, angular) for a
    holonomic robot, within the robot type's limits."""
    v, w = locomotion.max_linear_speed_m_s, locomotion.max_angular_speed_rad_s
    high = [v, v, w] if locomotion.model == "holonomic" else [v, w]
    h = np.asarray(high, dtype=np.float32)
    return spaces.Box(-h, h, dtype=np.float32, seed=seed)


__all__ = ["goal_space", "observation_space", "velocity_space"]
