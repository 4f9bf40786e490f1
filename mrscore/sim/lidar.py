"""The planar laser range finder: beam geometry, pybullet ray tests and range noise."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mrscore.spec.setup import Laser

#: Rays start this far outside the robot's own footprint so that they never hit its body.
BODY_CLEARANCE_M = 0.01


def beam_angles(beams: int, field_of_view_deg: float) -> npt.NDArray[np.float64]:
    """Beam directions relative to the heading, radians, spread evenly over the field of view:
    both ends included for a partial view, no duplicate beam at ±180° for a full turn."""
    if beams == 1:
        return np.zeros(1)
    if field_of_view_deg >= 360.0:
        return (-math.pi + (np.arange(beams) + 0.5) * (2.0 * math.pi / beams)).astype(np.float64)
    fov = math.radians(field_of_view_deg)
    return np.linspace(-fov / 2.0, fov / 2.0, beams)


def rays(
    x_m: float | npt.NDArray[np.float64],
    y_m: float | npt.NDArray[np.float64],
    direction_rad: npt.NDArray[np.float64],
    start_m: float | npt.NDArray[np.float64],
    end_m: float | npt.NDArray[np.float64],
    height_m: float | npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Start and end points, each (B, 3), of horizontal rays from (x_m, y_m) in the world
    directions ``direction_rad``, from ``start_m`` to ``end_m`` along them, at ``height_m``;
    every argument is a scalar or one value per ray (several scans at once)."""
    c, s = np.cos(direction_rad), np.sin(direction_rad)
    z = np.broadcast_to(height_m, direction_rad.shape)
    start = np.stack([x_m + start_m * c, y_m + start_m * s, z], axis=1)
    end = np.stack([x_m + end_m * c, y_m + end_m * s, z], axis=1)
    return start, end


@dataclass(frozen=True)
class LaserModel:
    """A robot's laser with the numbers ray casting needs.

    Attributes:
        angles_rad: (B,) beam directions relative to the heading.
        start_m: distance from the robot's axis where rays start (outside its body).
        min_range_m, max_range_m: valid range interval, metres.
        height_m: mount height above the floor.
        noise_std_m: standard deviation of the Gaussian range noise.
        period_s: time between scans (1 / rate_hz).
    """

    angles_rad: npt.NDArray[np.float64]
    start_m: float
    min_range_m: float
    max_range_m: float
    height_m: float
    noise_std_m: float
    period_s: float

    @classmethod
    def from_spec(cls, laser: Laser, footprint_radius_m: float) -> LaserModel:
        """The model of ``laser`` on a robot of ``footprint_radius_m``."""
        return cls(
            angles_rad=beam_angles(laser.beams, laser.field_of_view_deg),
            start_m=min(footprint_radius_m + BODY_CLEARANCE_M, laser.max_range_m * 0.5),
            min_range_m=laser.min_range_m,
            max_range_m=laser.max_range_m,
            height_m=laser.mount_height_m,
            noise_std_m=laser.range_noise_std_m,
            period_s=1.0 / laser.rate_hz,
        )

    def rays(
        self, x_m: float, y_m: float, yaw_rad: float
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Ray start and end points, each (B, 3), for a robot at the given true pose."""
        a = yaw_rad + self.angles_rad
        return rays(x_m, y_m, a, self.start_m, self.max_range_m, self.height_m)

    def ranges(
        self, fractions: npt.NDArray[np.float64], rng: np.random.Generator
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
        """Measured ranges (metres, from the robot's axis) and which beams returned.

        A beam returns when it hit something and the noisy range lies within
        [min_range_m, max_range_m); a beam without return is reported at the maximum range.
        Noise is drawn for every beam, hit or not, so the random stream does not depend on the
        scene.
        """
        true_m = self.start_m + fractions * (self.max_range_m - self.start_m)
        noise = rng.normal(0.0, self.noise_std_m, fractions.shape) if self.noise_std_m > 0 else 0.0
        measured = true_m + noise
        hit = (fractions < 1.0) & (measured >= self.min_range_m) & (measured < self.max_range_m)
        return np.where(hit, measured, self.max_range_m), hit


__all__ = ["BODY_CLEARANCE_M", "LaserModel", "beam_angles", "rays"]
