"""The pybullet world of a run: static obstacles, doors, robots and moving obstacles.

One physics client in DIRECT mode (no window) per simulation; every call passes its
``physicsClientId`` so that several simulations can live in one process. Bodies are moved
kinematically (``resetBasePositionAndOrientation``); pybullet is used for what it does well here,
batched ray tests against exact geometry.

Static obstacles become one concave triangle mesh made of the vertical side faces of every
polygon, extruded to the obstacle height: lasers are horizontal, so the caps are never hit, and
one mesh with a bounding-volume tree casts rays about 1.6 times faster than one box per wall.
"""

from __future__ import annotations

import importlib
import math
import os
import sys
from collections.abc import Iterable, Sequence
from types import ModuleType

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from mrscore.errors import SimulationError, problem
from mrscore.sim.raycast import polygon_edges


def _import_pybullet_quietly() -> ModuleType:
    """Import pybullet without the build-date banner it writes on the C-level stderr at import,
    which would otherwise open every run's output (once per worker process)."""
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "wb") as devnull:
            os.dup2(devnull.fileno(), 2)
            module = importlib.import_module("pybullet")
    finally:
        os.dup2(saved, 2)
        os.close(saved)
    return module


pybullet = _import_pybullet_quietly()

#: Rays per rayTestBatch call: pybullet silently returns nothing for a batch of its
#: MAX_RAY_INTERSECTION_BATCH_SIZE (16384) rays, so stay one below.
MAX_RAYS_PER_BATCH = int(getattr(pybullet, "MAX_RAY_INTERSECTION_BATCH_SIZE", 16384)) - 1


_NO_ROTATION = (0.0, 0.0, 0.0, 1.0)


def _polygons(geometry: BaseGeometry | Sequence[Polygon] | None) -> list[Polygon]:
    if geometry is None:
        return []
    if not isinstance(geometry, BaseGeometry):
        return [g for g in geometry if not g.is_empty]
    if geometry.is_empty:
        return []
    return [g for g in shapely.get_parts(geometry) if isinstance(g, Polygon) and not g.is_empty]


def side_mesh(polygons: Iterable[Polygon], height_m: float) -> tuple[list[list[float]], list[int]]:
    """Vertices and triangle indices of the vertical faces of ``polygons`` from z = 0 to
    ``height_m`` (exterior and hole rings alike)."""
    vertices: list[list[float]] = []
    indices: list[int] = []
    # One quad (two triangles) per ring edge: the same edges the ray caster tests.
    for ax, ay, bx, by in polygon_edges(polygons).tolist():
        b = len(vertices)
        vertices += [[ax, ay, 0.0], [bx, by, 0.0], [bx, by, height_m], [ax, ay, height_m]]
        indices += [b, b + 1, b + 2, b, b + 2, b + 3]
    return vertices, indices


class World:
    """The physical scene of one run.

    Args:
        static: obstacles that never change (shapely polygons, metres).
        doors: door polygons by id; ``open_doors`` are not in the scene at the start.
        obstacle_height_m: height of every obstacle.
        robot_radii_m: footprint radius of every robot, in fleet order.
        robot_heights_m: cylinder height of every robot.
        moving_radii_m: radius of every moving obstacle.
        open_doors: doors open at the start.

    Robots and moving obstacles are upright cylinders, modelled as 16-sided prisms.

    Raises:
        SimulationError: when pybullet cannot start a physics client.
    """

    def __init__(
        self,
        static: BaseGeometry | Sequence[Polygon] | None,
        doors: dict[str, Polygon],
        obstacle_height_m: float,
        robot_radii_m: Sequence[float],
        robot_heights_m: Sequence[float],
        moving_radii_m: Sequence[float] = (),
        open_doors: Iterable[str] = (),
    ) -> None:
        self.client = int(pybullet.connect(pybullet.DIRECT))
        if self.client < 0:
            raise SimulationError(
                problem(
                    None,
                    "pybullet",
                    None,
                    "cannot start a DIRECT physics client",
                    "check the pybullet installation",
                )
            )
        self._body_z: dict[int, float] = {}
        try:
            self.height_m = obstacle_height_m
            self.static_body = self._mesh_body(_polygons(static))
            self._door_polygons = dict(doors)
            self.door_bodies: dict[str, int] = {}
            opened = set(open_doors)
            for name in sorted(doors):
                if name not in opened:
                    self.set_door(name, is_open=False)
            self.robot_bodies = [
                self._cylinder(r, h) for r, h in zip(robot_radii_m, robot_heights_m, strict=True)
            ]
            self.moving_bodies = [self._cylinder(r, obstacle_height_m) for r in moving_radii_m]
        except BaseException:
            self.close()
            raise

    def _mesh_body(self, polygons: list[Polygon]) -> int:
        vertices, indices = side_mesh(polygons, self.height_m)
        if not indices:
            return -1
        return self._static_mesh(vertices, indices, 0.0)

    def _static_mesh(
        self, vertices: Sequence[Sequence[float]], indices: list[int], z_m: float
    ) -> int:
        """A fixed (massless) body of the triangle mesh, its origin raised to ``z_m``."""
        shape = pybullet.createCollisionShape(
            pybullet.GEOM_MESH,
            vertices=vertices,
            indices=indices,
            flags=pybullet.GEOM_FORCE_CONCAVE_TRIMESH,
            physicsClientId=self.client,
        )
        return int(
            pybullet.createMultiBody(
                baseMass=0,
                baseCollisionShapeIndex=shape,
                basePosition=[0.0, 0.0, z_m],
                physicsClientId=self.client,
            )
        )

    def _cylinder(self, radius_m: float, height_m: float) -> int:
        # A 16-sided prism as a triangle mesh: bullet's implicit cylinder makes ray tests about
        # four times slower, and the prism's sides are within 2 % of the radius.
        sides = 16
        ring = [
            (
                radius_m * math.cos(2 * math.pi * i / sides),
                radius_m * math.sin(2 * math.pi * i / sides),
            )
            for i in range(sides)
        ]
        vertices = [[x, y, z] for z in (-height_m / 2.0, height_m / 2.0) for x, y in ring]
        indices: list[int] = []
        for i in range(sides):
            j = (i + 1) % sides
            indices += [i, j, sides + j, i, sides + j, sides + i]
        body = self._static_mesh(vertices, indices, height_m / 2.0)
        self._body_z[body] = height_m / 2.0
        return body

    def set_door(self, name: str, *, is_open: bool) -> None:
        """Open (remove from the scene) or close (add) door ``name``."""
        body = self.door_bodies.pop(name, None)
        if body is not None:
            pybullet.removeBody(body, physicsClientId=self.client)
        if not is_open:
            new = self._mesh_body([self._door_polygons[name]])
            if new >= 0:
                self.door_bodies[name] = new

    def place(self, bodies: Sequence[int], xy_m: npt.NDArray[np.float64]) -> None:
        """Move ``bodies`` so their axes stand at ``xy_m`` (shape (n, 2)); bodies keep their
        height. Cylinders are symmetric, so yaw is irrelevant to ray tests."""
        for body, (x, y) in zip(bodies, xy_m, strict=True):
            pybullet.resetBasePositionAndOrientation(
                body,
                [float(x), float(y), self._body_z[body]],
                _NO_ROTATION,
                physicsClientId=self.client,
            )

    def cast(
        self, ray_from: npt.NDArray[np.float64], ray_to: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
        """Batched ray tests (one thread). ``ray_from``/``ray_to`` have shape (N, 3), metres.

        Returns the hit fraction along every ray (1.0: no hit) and the id of the body hit
        (-1: none).
        """
        n = ray_from.shape[0]
        frac = np.ones(n)
        body = np.full(n, -1, dtype=np.int64)
        for a in range(0, n, MAX_RAYS_PER_BATCH):
            b = min(n, a + MAX_RAYS_PER_BATCH)
            res = pybullet.rayTestBatch(
                ray_from[a:b], ray_to[a:b], numThreads=1, physicsClientId=self.client
            )
            if len(res) != b - a:
                raise SimulationError(
                    problem(
                        None,
                        "rayTestBatch",
                        len(res),
                        f"answered {b - a} rays with {len(res)} results",
                        "report this pybullet version as a bug",
                    )
                )
            frac[a:b] = [h[2] for h in res]
            body[a:b] = [h[0] for h in res]
        return frac, body

    def close(self) -> None:
        """Disconnect the physics client (safe to call twice)."""
        if self.client >= 0:
            try:
                pybullet.disconnect(physicsClientId=self.client)
            finally:
                self.client = -1


__all__ = ["MAX_RAYS_PER_BATCH", "World", "side_mesh"]
