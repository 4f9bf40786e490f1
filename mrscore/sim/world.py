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
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from mrscore.errors import SimulationError, problem
from mrscore.sim.raycast import polygon_edges
from mrscore.sim.trirays import (
    TRI_COLS,
    StaticGrid,
    body_margins,
    cast_rays,
    quantization,
    triangle_table,
)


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


class MirrorArrays(NamedTuple):
    """The mirrored bodies as :func:`~mrscore.sim.trirays.cast_rays` takes them: their
    triangles (concatenated, each body's rows from ``start``), quantization, positions,
    bounding circles and pybullet ids."""

    tri: npt.NDArray[np.float64]
    start: npt.NDArray[np.int64]
    quant: npt.NDArray[np.float64]
    pos: npt.NDArray[np.float64]
    circle: npt.NDArray[np.float64]
    ids: npt.NDArray[np.int64]


#: Margin of a mirrored body's bounding circle, metres, beyond the share of its triangles' size
#: by which Bullet's edge tolerance lets a hit fall outside them (mrscore.sim.trirays). Narrower
#: than the 0.01 m by which rays start outside their robot's body, so that a robot's own body is
#: never looked at.
MIRROR_MARGIN_M = 0.002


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
        # The compiled mirror of every body's triangles (see mrscore.sim.trirays).
        self._mirror: list[tuple[int, npt.NDArray[np.float64], npt.NDArray[np.float64], float]] = []
        self._mirror_pos: list[tuple[float, float, float]] = []
        self._slot: dict[int, int] | None = None
        self._unsynced: set[int] = set()
        self._arrays: MirrorArrays | None = None
        try:
            self.height_m = obstacle_height_m
            self.static_body = self._mesh_body(_polygons(static))
            # The static mesh is cast through its grid, not as a mirrored body.
            static_table = np.zeros((0, TRI_COLS))
            if self._mirror:
                static_table = self._mirror.pop()[1]
                self._mirror_pos.pop()
                self._forget_arrays()
            self._grid = StaticGrid(static_table)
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

    def _add_mirror(
        self,
        body: int,
        vertices: Sequence[Sequence[float]],
        indices: list[int],
        position: tuple[float, float, float],
    ) -> None:
        """Mirror ``body`` (triangles in its own frame, at ``position``) for :meth:`cast`."""
        v = np.asarray(vertices, dtype=np.float64)[np.asarray(indices, dtype=np.int64)]
        table = triangle_table(v.reshape(-1, 3, 3))
        xy = v[:, :2]
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        centre = (lo + hi) / 2.0
        radius = float(np.hypot(*(xy - centre).T).max())
        self._mirror.append((body, table, centre, radius))
        self._mirror_pos.append(position)
        self._forget_arrays()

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
        body = int(
            pybullet.createMultiBody(
                baseMass=0,
                baseCollisionShapeIndex=shape,
                basePosition=[0.0, 0.0, z_m],
                physicsClientId=self.client,
            )
        )
        self._add_mirror(body, vertices, indices, (0.0, 0.0, z_m))
        return body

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
            k = [m[0] for m in self._mirror].index(body)
            del self._mirror[k]
            del self._mirror_pos[k]
            self._forget_arrays()
        if not is_open:
            new = self._mesh_body([self._door_polygons[name]])
            if new >= 0:
                self.door_bodies[name] = new

    def place(self, bodies: Sequence[int], xy_m: npt.NDArray[np.float64]) -> None:
        """Move ``bodies`` so their axes stand at ``xy_m`` (shape (n, 2)); bodies keep their
        height. Cylinders are symmetric, so yaw is irrelevant to ray tests. The pybullet
        bodies follow when pybullet is next asked (:meth:`cast_pybullet`)."""
        slot = self._slots()
        ks = [slot[body] for body in bodies]
        zs = [self._body_z[body] for body in bodies]
        xs, ys = xy_m[:, 0].tolist(), xy_m[:, 1].tolist()
        for k, x, y, z in zip(ks, xs, ys, zs, strict=True):
            self._mirror_pos[k] = (x, y, z)
        self._unsynced.update(bodies)
        if self._arrays is not None:
            pos = self._arrays.pos
            pos[ks, 0] = xs
            pos[ks, 1] = ys
            pos[ks, 2] = zs

    def _forget_arrays(self) -> None:
        """The mirror changed: its arrays and slots are built again when next needed."""
        self._arrays = None
        self._slot = None

    def _slots(self) -> dict[int, int]:
        if self._slot is None:
            self._slot = {m[0]: k for k, m in enumerate(self._mirror)}
        return self._slot

    def sync_pybullet(self) -> None:
        """Move the pybullet bodies to where :meth:`place` put them."""
        slot = self._slots()
        for body in sorted(self._unsynced):
            pybullet.resetBasePositionAndOrientation(
                body, list(self._mirror_pos[slot[body]]), _NO_ROTATION, physicsClientId=self.client
            )
        self._unsynced.clear()

    def _mirror_arrays(self) -> MirrorArrays:
        """The mirrored bodies as the arrays of :func:`~mrscore.sim.trirays.cast_rays`."""
        if self._arrays is None:
            tables = [m[1] for m in self._mirror]
            start = np.zeros(len(tables) + 1, dtype=np.int64)
            np.cumsum([t.shape[0] for t in tables], out=start[1:])
            tri = (
                np.ascontiguousarray(np.concatenate(tables)) if tables else np.zeros((0, TRI_COLS))
            )
            quant = np.asarray([quantization(t[:, 0:9]) for t in tables], dtype=np.float64).reshape(
                -1, 9
            )
            pos = np.asarray(self._mirror_pos, dtype=np.float64).reshape(-1, 3)
            circle = np.asarray(
                [
                    (m[2][0], m[2][1], m[3] + MIRROR_MARGIN_M + float(body_margins(m[1]).max()))
                    for m in self._mirror
                ],
                dtype=np.float64,
            ).reshape(-1, 3)
            ids = np.asarray([m[0] for m in self._mirror], dtype=np.int64)
            self._arrays = MirrorArrays(tri, start, quant, pos, circle, ids)
        return self._arrays

    def cast(
        self, ray_from: npt.NDArray[np.float64], ray_to: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
        """Ray tests of the scene (:mod:`mrscore.sim.trirays`: pybullet's ray test, compiled).
        ``ray_from``/``ray_to`` have shape (N, 3), metres.

        Returns the hit fraction along every ray (1.0: no hit) and the id of the body hit
        (-1: none), as :meth:`cast_pybullet` does.
        """
        n = ray_from.shape[0]
        frac = np.ones(n)
        body = np.full(n, -1, dtype=np.int64)
        g = self._grid
        tri, start, quant, pos, circle, ids = self._mirror_arrays()
        cast_rays(
            np.ascontiguousarray(ray_from, dtype=np.float64),
            np.ascontiguousarray(ray_to, dtype=np.float64),
            g.table, g.start, g.index, g.origin[0], g.origin[1], g.rows, g.cols, g.quant,
            self.static_body, tri, start, quant, pos, circle, ids, frac, body,
        )  # fmt: skip
        return frac, body

    def cast_pybullet(
        self, ray_from: npt.NDArray[np.float64], ray_to: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
        """Pybullet's batched ray tests (one thread) of the same scene: what :meth:`cast`
        reproduces, kept to check it."""
        self.sync_pybullet()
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
