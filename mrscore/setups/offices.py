"""Office terrains: a corridor with rooms on both sides, doors, and furniture, from a seed."""

from __future__ import annotations

import itertools
import random

from shapely.geometry import box

from mrscore.setups.obstacles import outer_walls, rect, round_mm
from mrscore.spec.geometry import Geometry
from mrscore.spec.setup import Extent


def generate_office(
    rooms_per_side: int,
    room_width_m: float,
    room_depth_m: float,
    corridor_width_m: float,
    seed: int,
    *,
    wall_m: float = 0.15,
    door_width_m: float = 1.0,
    outer_wall_m: float = 0.3,
    doors_open: bool = True,
    furniture_per_room: int = 1,
) -> Geometry:
    """An office floor: one straight corridor along x with ``rooms_per_side`` rooms on each
    side, each reached through one door (an obstacle of role ``door`` filling the gap in the
    corridor wall, ids ``door_s<i>``/``door_n<i>``). The seed places the doors along each
    room's wall, merges some neighbouring rooms into double rooms and places furniture
    blocks (tables, cabinets) inside rooms, away from the door. Extent
    ``[0, W] x [0, H]``, W = rooms_per_side * room_width_m + 2 * outer wall, H = 2 * room_depth_m
    + corridor_width_m + 2 * outer wall.

    Args:
        doors_open: doors are ``initially_open`` (else closed until a door event opens them).

    Raises:
        ValueError: a door wider than a room, or sizes that leave no space.
    """
    if rooms_per_side < 1 or door_width_m >= room_width_m - 2 * wall_m or corridor_width_m <= 0:
        msg = (
            f"office of {rooms_per_side} rooms of {room_width_m} m with {door_width_m} m doors "
            f"and a corridor of {corridor_width_m} m: need >= 1 room, a door narrower than a "
            "room and a positive corridor width"
        )
        raise ValueError(msg)
    rng = random.Random(seed)
    t = outer_wall_m
    width = rooms_per_side * room_width_m + 2 * t
    height = 2 * room_depth_m + corridor_width_m + 2 * t
    extent = Extent(x_min_m=0.0, y_min_m=0.0, x_max_m=round_mm(width), y_max_m=round_mm(height))
    obstacles = outer_walls(extent, t)
    h = wall_m / 2
    y_south = t + room_depth_m  # corridor wall between the south rooms and the corridor
    y_north = t + room_depth_m + corridor_width_m
    for side, y_wall, y_far in (("s", y_south, t), ("n", y_north, height - t)):
        # Partitions: a room boundary between rooms k-1 and k is dropped with p = 0.25.
        bounds = [0] + [k for k in range(1, rooms_per_side) if rng.random() >= 0.25]
        bounds.append(rooms_per_side)
        edges_x = [t + k * room_width_m for k in bounds]
        for k, x in enumerate(edges_x[1:-1], start=1):
            obstacles.append(
                rect(f"partition_{side}{k}", x - h, min(y_wall, y_far), x + h, max(y_wall, y_far))
            )
        wall_pieces_x = [t]
        for r, (xa, xb) in enumerate(itertools.pairwise(edges_x)):
            lo = xa + wall_m + 0.3
            hi = xb - wall_m - 0.3 - door_width_m
            dx = lo + rng.random() * max(hi - lo, 0.0)
            obstacles.append(
                rect(
                    f"door_{side}{r}",
                    dx,
                    y_wall - h,
                    dx + door_width_m,
                    y_wall + h,
                    role="door",
                    initially_open=doors_open,
                )
            )
            wall_pieces_x += [dx, dx + door_width_m]
            room = box(
                min(xa, xb) + h, min(y_wall, y_far) + h, max(xa, xb) - h, max(y_wall, y_far) - h
            )
            keep_clear = box(dx - 1.0, y_wall - 2.0, dx + door_width_m + 1.0, y_wall + 2.0)
            for f in range(furniture_per_room):
                fw, fd = 0.8 + rng.random() * 1.2, 0.6 + rng.random() * 0.8
                fx = (
                    room.bounds[0]
                    + 0.4
                    + rng.random() * max(room.bounds[2] - room.bounds[0] - fw - 0.8, 0)
                )
                fy = (
                    room.bounds[1]
                    + 0.4
                    + rng.random() * max(room.bounds[3] - room.bounds[1] - fd - 0.8, 0)
                )
                piece = box(fx, fy, fx + fw, fy + fd)
                if room.buffer(-0.3).contains(piece) and not piece.intersects(keep_clear):
                    obstacles.append(
                        rect(f"furniture_{side}{r}_{f}", fx, fy, fx + fw, fy + fd, role="furniture")
                    )
        wall_pieces_x.append(width - t)
        for p in range(0, len(wall_pieces_x), 2):
            xa, xb = wall_pieces_x[p], wall_pieces_x[p + 1]
            if xb - xa > 1e-6:
                obstacles.append(
                    rect(f"corridor_wall_{side}{p // 2}", xa, y_wall - h, xb, y_wall + h)
                )
    return Geometry(
        extent=extent,
        obstacles=tuple(obstacles),
        description=(
            f"generated office: {rooms_per_side} rooms of {room_width_m} x {room_depth_m} m on "
            f"each side of a {corridor_width_m} m corridor, {door_width_m} m doors, seed {seed}"
        ),
    )


__all__ = ["generate_office"]
