"""Frames of ingested logs: putting maps and trajectories into the ground truth's frame with a
given transform or one estimated per map (``--align``)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from mrscore.errors import AdapterError
from mrscore.runlog.model import MERGED, MapSnapshot
from mrscore.spec.setup import Setup
from mrscore.trajectories.trajectory import PoseSource, Trajectory

if TYPE_CHECKING:
    # Imported where used: map alignment is not needed to score files.
    from mrscore.maps.alignment import Alignment

AlignMode = Literal["none", "auto"] | tuple[float, float, float]


def transform_trajectory(tr: Trajectory, a: Alignment) -> Trajectory:
    """``tr`` moved by the transform ``a`` (yaw wrapped to (-pi, pi])."""
    yaw = np.arctan2(np.sin(tr.yaw_rad + a.yaw_rad), np.cos(tr.yaw_rad + a.yaw_rad))
    return Trajectory(t_s=tr.t_s, xy_m=a.apply(tr.xy_m), yaw_rad=yaw, source=tr.source)


def parse_align(align: AlignMode) -> AlignMode:
    """``align`` checked: ``none``, ``auto`` or three finite numbers (m, m, rad).

    Raises:
        AdapterError: anything else.
    """
    if isinstance(align, tuple):
        if len(align) != 3 or not all(math.isfinite(float(v)) for v in align):
            raise AdapterError(
                f"align = {align!r}: give none, auto or three finite numbers X,Y,YAW "
                "(metres, metres, radians)"
            )
        return (float(align[0]), float(align[1]), float(align[2]))
    if align not in ("none", "auto"):
        raise AdapterError(f"align = {align!r}: use none, auto or X,Y,YAW")
    return align


def alignment_note(a: Alignment) -> dict[str, float | None]:
    """The RunLog note of transform ``a``."""

    # JSON has no NaN: a transform that was given, not estimated, has no residual (None).
    def finite(v: float) -> float | None:
        return v if math.isfinite(v) else None

    return {
        "x_m": a.x_m,
        "y_m": a.y_m,
        "yaw_rad": a.yaw_rad,
        "residual_m": finite(a.residual_m),
        "inlier_fraction": finite(a.inlier_fraction),
    }


def align_run(
    setup: Setup,
    mode: AlignMode,
    snapshots: list[MapSnapshot],
    trajs: dict[str, dict[PoseSource, Trajectory]],
) -> tuple[list[MapSnapshot], dict[str, dict[PoseSource, Trajectory]], dict[str, Any]]:
    """The maps and trajectories in the ground truth's frame, and the RunLog's note on how:
    ``mode`` is a transform ``(x_m, y_m, yaw_rad)`` for all, ``auto`` (an estimate per map)
    or ``none``."""
    if isinstance(mode, tuple):
        from mrscore.maps.alignment import Alignment, apply_alignment

        a = Alignment(*mode)
        snapshots = [
            MapSnapshot(s.t_s, s.robot, apply_alignment(s.grid, a), s.first_known_s)
            for s in snapshots
        ]
        trajs = {
            r: {src: transform_trajectory(tr, a) for src, tr in by.items()}
            for r, by in trajs.items()
        }
        return snapshots, trajs, {"mode": "given", "transform": alignment_note(a)}
    if mode == "auto" and snapshots:
        return _auto_align(setup, snapshots, trajs)
    return snapshots, trajs, {"mode": "none"}


def _auto_align(
    setup: Setup,
    snapshots: list[MapSnapshot],
    trajs: dict[str, dict[PoseSource, Trajectory]],
) -> tuple[list[MapSnapshot], dict[str, dict[PoseSource, Trajectory]], dict[str, Any]]:
    """Estimate each map's transform to the ground truth; a robot's trajectories follow its
    own map's transform, or the merged map's when it has none."""
    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.maps.alignment import apply_alignment, estimate_alignment

    gt = load_ground_truth(setup)
    truth = gt.grid(setup.protocol.scoring_resolution_m)
    found: dict[str, Alignment] = {}
    out_snaps: list[MapSnapshot] = []
    for s in snapshots:
        try:
            a = estimate_alignment(s.grid, truth)
        except ValueError as exc:
            raise AdapterError(
                f"map of {s.robot!r}: cannot be aligned to the ground truth ({exc}); give the "
                "transform instead (--align X,Y,YAW)"
            ) from None
        found[s.robot] = a
        out_snaps.append(MapSnapshot(s.t_s, s.robot, apply_alignment(s.grid, a), s.first_known_s))
    out_trajs: dict[str, dict[PoseSource, Trajectory]] = {}
    for robot, by in trajs.items():
        a_r = found.get(robot, found.get(MERGED))
        out_trajs[robot] = (
            {src: transform_trajectory(tr, a_r) for src, tr in by.items()}
            if a_r is not None
            else dict(by)
        )
    note: dict[str, Any] = {
        "mode": "auto",
        "estimates": {r: alignment_note(a) for r, a in found.items()},
    }
    return out_snaps, out_trajs, note
