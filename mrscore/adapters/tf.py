"""The TF tree of a bag: transforms from /tf (time series) and /tf_static (latest value),
and chains of them composed into planar poses."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

from mrscore.adapters.bag_poses import PoseSeries, check_increasing
from mrscore.adapters.ros_messages import (
    Clock,
    is_zero_quaternion,
    ns_text,
    stamp_ns,
    yaw_of,
    zero_quaternion_error,
)


def _compose(a: npt.NDArray[np.float64], b: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Planar poses a ∘ b, row-wise, columns (x, y, yaw) in columns 1..3 of (N, 4) tables."""
    out = b.copy()
    c, s = np.cos(a[:, 3]), np.sin(a[:, 3])
    out[:, 1] = a[:, 1] + c * b[:, 1] - s * b[:, 2]
    out[:, 2] = a[:, 2] + s * b[:, 1] + c * b[:, 2]
    out[:, 3] = a[:, 3] + b[:, 3]
    return out


def _invert(a: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    out = a.copy()
    c, s = np.cos(a[:, 3]), np.sin(a[:, 3])
    out[:, 1] = -(c * a[:, 1] + s * a[:, 2])
    out[:, 2] = -(-s * a[:, 1] + c * a[:, 2])
    out[:, 3] = -a[:, 3]
    return out


def _sample(table: npt.NDArray[np.float64], t: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """An edge's transform at times ``t``: linear in x, y and unwrapped yaw, held beyond
    its first and last sample."""
    out = np.empty((t.shape[0], 4))
    out[:, 0] = t
    if table.shape[0] == 1:
        out[:, 1:] = table[0, 1:]
        return out
    order = np.argsort(table[:, 0], kind="stable")
    tab = table[order]
    out[:, 1] = np.interp(t, tab[:, 0], tab[:, 1])
    out[:, 2] = np.interp(t, tab[:, 0], tab[:, 2])
    out[:, 3] = np.interp(t, tab[:, 0], np.unwrap(tab[:, 3]))
    return out


class TfBuffer:
    """Every transform seen on /tf (time series) and /tf_static (latest value)."""

    def __init__(self, bag: str = "bag", allow_unsorted: bool = True) -> None:
        self.bag = bag
        self.allow_unsorted = allow_unsorted
        self.dynamic: dict[tuple[str, str], PoseSeries] = {}
        self.static: dict[tuple[str, str], tuple[float, float, float]] = {}

    def add(
        self,
        msg: Any,
        t_record_ns: int,
        clock: Clock,
        origin: Callable[[int], float],
        static: bool,
    ) -> int:
        zero = 0
        topic = "/tf_static" if static else "/tf"
        for tr in msg.transforms:
            parent = str(tr.header.frame_id).lstrip("/")
            child = str(tr.child_frame_id).lstrip("/")
            q = tr.transform.rotation
            x, y = float(tr.transform.translation.x), float(tr.transform.translation.y)
            if is_zero_quaternion(q):
                when = ns_text(t_record_ns)
                raise zero_quaternion_error(
                    f"{self.bag}: {topic} {parent} -> {child} at record time {when} s"
                )
            yaw = yaw_of(q)
            if static:
                self.static[(parent, child)] = (x, y, yaw)
                continue
            t = t_record_ns
            if clock == "header":
                stamp = stamp_ns(tr.header)
                if stamp == 0:
                    zero += 1
                else:
                    t = stamp
            self.dynamic.setdefault((parent, child), PoseSeries()).add(origin(t), x, y, yaw)
        return zero

    def frames(self) -> set[str]:
        names: set[str] = set()
        for p, c in list(self.dynamic) + list(self.static):
            names.update((p, c))
        return names

    def chain(
        self, parent: str, child: str, origin_s: float = 0.0
    ) -> npt.NDArray[np.float64] | None:
        """Poses (N, 4: t, x, y, yaw) of ``child`` in ``parent`` at the stamps of the
        fastest dynamic edge of the chain, or None if the frames are not connected.
        ``origin_s``: the absolute time of t = 0 (for messages)."""
        links: dict[str, list[tuple[str, tuple[str, str], bool]]] = {}
        for edge in list(self.dynamic) + list(self.static):
            p, c = edge
            links.setdefault(p, []).append((c, edge, False))
            links.setdefault(c, []).append((p, edge, True))
        prev: dict[str, tuple[str, tuple[str, str], bool]] = {}
        seen = {parent}
        queue = deque([parent])
        while queue:
            node = queue.popleft()
            if node == child:
                break
            for nxt, edge, inverted in links.get(node, []):
                if nxt not in seen:
                    seen.add(nxt)
                    prev[nxt] = (node, edge, inverted)
                    queue.append(nxt)
        if child not in seen or child == parent:
            return None
        path: list[tuple[tuple[str, str], bool]] = []
        node = child
        while node != parent:
            back, edge, inverted = prev[node]
            path.append((edge, inverted))
            node = back
        path.reverse()
        tables = {e: self.dynamic[e].table() for e, _ in path if e in self.dynamic}
        if not tables:
            return None  # only static transforms: no time at which the robot was anywhere
        if not self.allow_unsorted:
            for (p, c), tab in tables.items():
                check_increasing(f"{self.bag}: /tf {p} -> {c}", "transform", tab[:, 0], origin_s)
        fastest = max(tables, key=lambda e: tables[e].shape[0])
        t = np.sort(tables[fastest][:, 0])
        # Before every link of the chain has spoken, the pose is not defined.
        start = max(float(tab[:, 0].min()) for tab in tables.values())
        t = t[t >= start]
        if t.size == 0:
            return None
        pose = np.zeros((t.shape[0], 4))
        pose[:, 0] = t
        for edge, inverted in path:
            if edge in tables:
                step = _sample(tables[edge], t)
            else:
                step = np.empty((t.shape[0], 4))
                step[:, 0] = t
                step[:, 1:] = self.static[edge]
            pose = _compose(pose, _invert(step) if inverted else step)
        pose[:, 3] = np.arctan2(np.sin(pose[:, 3]), np.cos(pose[:, 3]))
        return pose
