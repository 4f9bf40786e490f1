"""Who can exchange maps with whom, and how long a transfer takes.

Models (``fleet.communication.model`` of the setup):

- ``unlimited``: every pair is linked.
- ``disc``: linked while the distance is at most ``range_m``.
- ``line_of_sight``: within ``range_m`` and no wall between the two robots, checked by walking
  the straight line through the current ground-truth grid (closed doors included).
- ``path_loss``: log-distance loss ``L = reference_loss_db + 10 * exponent * log10(d / 1 m)``
  plus ``wall_attenuation_db`` per wall crossed (a wall is a run of OCCUPIED cells on the line);
  linked while ``L <= max_loss_db`` (and within ``range_m`` when given).

A transfer of ``m`` maps of ``cells`` cells each (one byte per cell, as in
nav_msgs/OccupancyGrid) takes ``8 * m * cells / (bandwidth_mbit_s * 1e6) + latency_s`` seconds;
without a bandwidth only the latency applies.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from mrscore.spec.setup import Communication


@numba.njit(cache=True)
def walls_crossed(
    occupied: npt.NDArray[np.uint8], x0: float, y0: float, x1: float, y1: float
) -> int:
    """Number of walls (runs of occupied cells) on the segment between two points given in
    continuous grid coordinates (column, row)."""
    rows, cols = occupied.shape
    length = math.hypot(x1 - x0, y1 - y0)
    n = math.ceil(length * 2.0) + 1
    walls = 0
    inside = False
    for i in range(n + 1):
        f = i / n
        c = math.floor(x0 + f * (x1 - x0))
        r = math.floor(y0 + f * (y1 - y0))
        occ = 0 <= r < rows and 0 <= c < cols and occupied[r, c] != 0
        if occ and not inside:
            walls += 1
        inside = occ
    return walls


def link_matrix(
    comm: Communication,
    xy_m: npt.NDArray[np.float64],
    occupied: npt.NDArray[np.uint8],
    origin_xy_m: tuple[float, float],
    resolution_m: float,
) -> npt.NDArray[np.bool_]:
    """Symmetric (n, n) matrix, True where robots i and j can exchange (diagonal False).

    ``xy_m`` (n, 2) are true positions; ``occupied`` is the current ground-truth grid (1 where
    OCCUPIED) whose cell (0, 0) has its corner at ``origin_xy_m``.
    """
    n = xy_m.shape[0]
    diff = xy_m[:, None, :] - xy_m[None, :, :]
    dist = np.hypot(diff[..., 0], diff[..., 1])
    if comm.model == "unlimited":
        links = np.ones((n, n), dtype=bool)
    else:
        links = dist <= comm.range_m if comm.range_m is not None else np.ones((n, n), dtype=bool)
        if comm.model in ("line_of_sight", "path_loss"):
            g = (xy_m - np.asarray(origin_xy_m)) / resolution_m
            for i in range(n):
                for j in range(i + 1, n):
                    if not links[i, j]:
                        continue
                    w = walls_crossed(occupied, g[i, 0], g[i, 1], g[j, 0], g[j, 1])
                    if comm.model == "line_of_sight":
                        ok = w == 0
                    else:
                        pl = comm.path_loss
                        assert pl is not None  # the spec requires it for this model
                        loss = (
                            pl.reference_loss_db
                            + 10.0 * pl.exponent * math.log10(max(dist[i, j], 1.0))
                            + pl.wall_attenuation_db * w
                        )
                        ok = loss <= pl.max_loss_db
                    links[i, j] = links[j, i] = ok
    np.fill_diagonal(links, False)
    return links


def transfer_delay_s(comm: Communication, maps: int, cells: int) -> float:
    """Seconds between sending ``maps`` maps of ``cells`` cells and applying them."""
    delay = comm.latency_s
    if comm.bandwidth_mbit_s is not None:
        delay += 8.0 * maps * cells / (comm.bandwidth_mbit_s * 1e6)
    return delay


__all__ = ["link_matrix", "transfer_delay_s", "walls_crossed"]
