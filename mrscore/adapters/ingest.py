"""Ingestion: foreign logs (map_server maps, trajectory files, bags) into one RunLog.

The RunLog of a foreign run has status ``foreign``, the setup's id and content hash, the
robots found, the clock used, and in ``meta.notes`` what was read and decided: the inputs,
the time origin, the alignment estimate and its residual, and ``map_time_known``.

Times. Everything is put on one time axis starting at the run's first stamp, the absolute
value of which is kept in ``meta.notes["time_origin_s"]``: the first bag's origin when bags
are given (trajectory files are then taken to use the same clock), else the earliest stamp of
the trajectory files.

Pose jumps. A step between two poses faster than any robot of the setup moves
(:data:`JUMP_SPEED_FACTOR` times its fastest robot type, steps up to :data:`JUMP_TOLERANCE_M`
excepted) is an :class:`~mrscore.adapters.trajectory_files.AdapterWarning` naming the input,
the robot and the time, and is recorded in ``meta.notes["pose_jumps"]``; the poses are kept.

A bag in which the profile finds no robot is an error: a score without robots measures no
exploration.

A map_server map carries no time. Given without a bag, it is one final snapshot placed at
the last trajectory stamp (or at 0 without trajectories), and ``meta.notes["map_time_known"]``
is False: the scorer then scores the final map but gives no exploration time.

This module assembles the RunLog; finding a profile's files in a folder
(:mod:`~mrscore.adapters.folder_inputs`), pose jumps (:mod:`~mrscore.adapters.pose_jumps`) and
the frames (:mod:`~mrscore.adapters.ingest_alignment`) live beside it.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from mrscore import __version__
from mrscore.adapters.folder_inputs import files_in_folder
from mrscore.adapters.ingest_alignment import AlignMode, align_run, parse_align
from mrscore.adapters.pose_jumps import (
    JUMP_SPEED_FACTOR,
    JUMP_TOLERANCE_M,
    jump_speed_bound_m_s,
    pose_jumps,
)
from mrscore.adapters.trajectory_formats import TrajectoryFormat, read_trajectory
from mrscore.errors import AdapterError
from mrscore.runlog.model import MERGED, InMemoryMaps, MapSnapshot, RunLog, natural_key
from mrscore.spec.runlog import AlgorithmInfo, ClockSource, RunMeta
from mrscore.spec.setup import Setup
from mrscore.trajectories.trajectory import PoseSource, Trajectory

if TYPE_CHECKING:
    # Imported where used: the bag reader and profiles are not needed to score files.
    from mrscore.adapters.bags import BagContents
    from mrscore.adapters.profile import AdapterProfile

MapInput = Path | str | tuple[str | None, Path | str]
TrajectoryInput = tuple[str | None, Path | str]


@dataclass(frozen=True)
class IngestOptions:
    """How foreign logs are read into a RunLog (``mrscore score``'s options).

    Attributes:
        align: ``none`` (maps are in the ground-truth frame, or the profile's
            ``frame_transform`` puts them there), ``auto`` (estimate each map's transform
            against the ground truth) or a transform ``(x_m, y_m, yaw_rad)`` for all.
        clock: bag clock, ``header`` or ``record``; None takes the profile's.
        trajectory_format: the format of the trajectory files (``auto`` guesses; a name of
            :data:`~mrscore.adapters.trajectory_formats.TRAJECTORY_FORMATS`).
        trajectory_source: ``ground_truth`` or ``estimate`` for trajectory files (default: the
            profile's ``files.trajectory_source``, else ``estimate``).
        allow_unsorted: sort the poses of trajectory files and bags by time instead of raising.
        kitti_rate_hz: pose rate of KITTI files, which carry no stamps.
        map_semantics: how map_server images are read (``ros1`` or ``nav2``).
        progress: show a progress bar while reading bags.
    """

    align: AlignMode = "none"
    clock: Literal["header", "record"] | None = None
    trajectory_format: TrajectoryFormat = "auto"
    trajectory_source: PoseSource | None = None
    allow_unsorted: bool = False
    kitti_rate_hz: float | None = None
    map_semantics: Literal["ros1", "nav2"] = "ros1"
    progress: bool = False


def _shift_trajectory(tr: Trajectory, dt: float) -> Trajectory:
    return Trajectory(t_s=tr.t_s + dt, xy_m=tr.xy_m, yaw_rad=tr.yaw_rad, source=tr.source)


def _shift_snapshot(s: MapSnapshot, dt: float) -> MapSnapshot:
    fk = None if s.first_known_s is None else (s.first_known_s + np.float32(dt))
    return MapSnapshot(t_s=s.t_s + dt, robot=s.robot, grid=s.grid, first_known_s=fk)


def _robot_from_path(path: Path) -> str:
    name = path.name.split(".")[0]
    return name or path.stem


def _read_maps(maps: Sequence[MapInput]) -> list[tuple[str, Path]]:
    out: list[tuple[str, Path]] = []
    seen: dict[str, Path] = {}
    for item in maps:
        if isinstance(item, tuple):
            robot, path = item[0] or MERGED, Path(item[1])
        else:
            robot, path = MERGED, Path(item)
        if robot in seen:
            raise AdapterError(
                f"{path}: a second map for {robot!r} (the first is {seen[robot]}); give one map "
                "per robot (ROBOT=FILE) and at most one merged map"
            )
        seen[robot] = path
        out.append((robot, path))
    return out


def ingest(
    setup: Setup,
    *,
    maps: Sequence[MapInput] = (),
    trajectories: Sequence[TrajectoryInput] = (),
    bags: Sequence[Path | str] = (),
    profile: AdapterProfile | None = None,
    files_dir: Path | str | None = None,
    options: IngestOptions | None = None,
) -> RunLog:
    """Build the RunLog of a foreign run of ``setup`` from the logs the user brings.

    Args:
        setup: the setup the run was made on.
        maps: map_server YAML files: a path is the merged (fleet) map, ``(robot, path)`` the
            map of one robot (``(None, path)``: merged).
        trajectories: ``(robot, path)`` trajectory files in any supported format; robot None
            takes the name from the file name (``robot_1.tum`` -> ``robot_1``).
        bags: ROS 1 ``.bag`` files or ROS 2 bag folders, read with ``profile``.
        profile: which topics/files hold what; needed for bags and ``files_dir``.
        files_dir: a folder read with the profile's ``files`` patterns.
        options: how the logs are read (:class:`IngestOptions`; None: the defaults).

    Returns:
        The RunLog (status ``foreign``).

    Raises:
        AdapterError: an input cannot be read, nothing to score was given, a profile is
            needed but missing, or alignment is impossible (a map without walls).
        GroundTruthError: ``align="auto"`` and the ground truth cannot be loaded.
    """
    from mrscore.adapters.map_server import read_map
    from mrscore.spec.hashing import setup_hash

    options = IngestOptions() if options is None else options
    mode = parse_align(options.align)
    if (bags or files_dir is not None) and profile is None:
        raise AdapterError(
            "profile: bags and folders are read through an adapter profile; name one with "
            "--profile (e.g. generic, stage, explore_lite_multirobot_map_merge)"
        )
    if profile is not None and profile.native_runlog:
        raise AdapterError(
            f"profile = {profile.name!r}: describes mrscore RunLogs, which need no conversion; "
            "score the RunLog folder itself (mrscore score --runlog DIR)"
        )
    map_inputs = _read_maps(maps)
    traj_inputs: list[tuple[str, Path]] = [
        (robot or _robot_from_path(Path(p)), Path(p)) for robot, p in trajectories
    ]
    if files_dir is not None:
        assert profile is not None
        more_maps, more_traj = files_in_folder(profile, Path(files_dir))
        map_inputs += more_maps
        traj_inputs += more_traj
    if not (map_inputs or traj_inputs or bags):
        raise AdapterError(
            "nothing to score: give a map (--map), trajectories (--trajectory) or a bag (--bag)"
        )
    source: PoseSource = options.trajectory_source or (
        profile.files.trajectory_source
        if profile is not None and profile.files is not None
        else "estimate"
    )
    fmt: TrajectoryFormat = options.trajectory_format
    if fmt == "auto" and profile is not None and profile.files is not None:
        fmt = profile.files.trajectory_format

    notes: dict[str, Any] = {"inputs": {}}
    snapshots: list[MapSnapshot] = []
    trajs: dict[str, dict[PoseSource, Trajectory]] = {}
    clock_used: ClockSource = "file"

    # ---- bags: their own time origin; the first bag's origin is the run's
    origin: float | None = None
    contents: list[BagContents] = []
    where: dict[tuple[str, PoseSource], str] = {}  # the input each trajectory came from
    if bags:
        from mrscore.adapters.bags import read_bag
    for bag in bags:
        assert profile is not None
        c = read_bag(
            Path(bag),
            profile,
            sampling_rate_hz=setup.protocol.sampling_rate_hz,
            clock=options.clock,
            progress=options.progress,
            allow_unsorted=options.allow_unsorted,
        )
        contents.append(c)
    if contents:
        origin = min(c.time_origin_s for c in contents)
        clock_used = contents[0].clock
        notes["inputs"]["bags"] = [c.notes for c in contents]
        for c in contents:
            dt = c.time_origin_s - origin
            for s in c.maps:
                snapshots.append(_shift_snapshot(s, dt))
            for robot, by_source in c.trajectories.items():
                for src, tr in by_source.items():
                    if src in trajs.get(robot, {}):
                        raise AdapterError(
                            f"robot {robot!r}: {src} poses come from two bags; give each "
                            "robot's poses once"
                        )
                    trajs.setdefault(robot, {})[src] = _shift_trajectory(tr, dt)
                    where[(robot, src)] = str(c.path) if c.path is not None else "bag"

    # ---- trajectory files
    files_read: list[str] = []
    file_trajs: list[tuple[str, Trajectory, Path]] = []
    for robot, path in traj_inputs:
        tr = read_trajectory(
            path,
            fmt,
            source=source,
            allow_unsorted=options.allow_unsorted,
            rate_hz=options.kitti_rate_hz,
        )
        file_trajs.append((robot, tr, path))
        files_read.append(str(path))
    if file_trajs:
        if origin is None:
            origin = min(float(tr.t_s[0]) for _, tr, _ in file_trajs)
        for robot, tr, path in file_trajs:
            if source in trajs.get(robot, {}):
                raise AdapterError(
                    f"{path}: robot {robot!r} already has {source} poses; give each robot's "
                    "poses once (name files ROBOT=FILE)"
                )
            trajs.setdefault(robot, {})[source] = _shift_trajectory(tr, -origin)
            where[(robot, source)] = str(path)
        notes["inputs"]["trajectories"] = files_read
    if origin is None:
        origin = 0.0

    # ---- map_server maps: no time of their own
    if map_inputs:
        last = [float(tr.t_s[-1]) for by in trajs.values() for tr in by.values() if len(tr)]
        t_map = max(last) if last else 0.0
        if not contents:
            notes["map_time_known"] = False
        for robot, path in map_inputs:
            grid = read_map(path, semantics=options.map_semantics)
            if any(s.robot == robot for s in snapshots):
                raise AdapterError(
                    f"{path}: the bag already holds a map of {robot!r}; give it once"
                )
            snapshots.append(MapSnapshot(t_s=t_map, robot=robot, grid=grid))
        notes["inputs"]["maps"] = {robot: str(path) for robot, path in map_inputs}

    jumps = pose_jumps(setup, trajs, where, origin)
    if jumps:
        notes["pose_jumps"] = jumps

    # ---- frames: profile's known transform, a given one, or an estimate per map
    if profile is not None and profile.frame_transform is not None and mode == "none":
        ft = profile.frame_transform
        mode = (ft.x_m, ft.y_m, ft.yaw_rad)
        notes["frame_transform"] = "profile"
    snapshots, trajs, notes["alignment"] = align_run(setup, mode, snapshots, trajs)

    robots = sorted({s.robot for s in snapshots if s.robot != MERGED} | set(trajs), key=natural_key)
    if contents and not robots:
        assert profile is not None
        _no_robot(contents[0], profile)
    if len(robots) != setup.fleet.size:
        notes["fleet_size_mismatch"] = {"found": len(robots), "setup": setup.fleet.size}
    times = [s.t_s for s in snapshots]
    times += [
        float(np.nanmin(s.first_known_s))
        for s in snapshots
        if s.first_known_s is not None and bool(np.isfinite(s.first_known_s).any())
    ]
    times += [
        float(t) for by in trajs.values() for tr in by.values() for t in (tr.t_s[0], tr.t_s[-1])
    ]
    notes["time_origin_s"] = origin
    digest = setup_hash(setup)
    run_id = _run_id(digest, [str(b) for b in bags] + files_read + [str(p) for _, p in map_inputs])
    meta = RunMeta(
        run_id=run_id,
        setup_id=setup.id,
        setup_hash=digest,
        algorithm=AlgorithmInfo(name=profile.stack if profile is not None else None),
        clock=clock_used,
        status="foreign",
        robots=tuple(robots),
        start_time_s=min(times) if times else None,
        end_time_s=max(times) if times else None,
        software={"mrscore": __version__},
        notes={**notes, "profile": profile.name if profile is not None else None},
    )
    return RunLog(meta=meta, trajectories=trajs, maps=InMemoryMaps(snapshots))


def _no_robot(bag: BagContents, profile: AdapterProfile) -> None:
    """Raise: bags were read and no robot was found (a score without robots measures no
    exploration, whatever its map)."""
    from mrscore.adapters.bags import robot_sources

    listing = ", ".join(f"{n} ({t})" for n, t in sorted(bag.topics.items())) or "none"
    raise AdapterError(
        f"{bag.path}: no robot found: profile {profile.name!r} looks for robots on "
        f"{robot_sources(profile)}; the bag has: {listing}; write a profile that names the "
        "bag's pose topics (a tf source with parent_frame and child_frame, or robot: NAME for a "
        "topic without {robot}), or give the robots' trajectories (--trajectory)"
    )


def _run_id(digest: str, inputs: list[str]) -> str:
    # File names and sizes, not full paths: the same logs get the same id on any machine.
    h = hashlib.sha256(digest.encode())
    for item in inputs:
        h.update(b"\0" + Path(item).name.encode())
        p = Path(item)
        if p.is_file():
            h.update(str(p.stat().st_size).encode())
    return f"foreign-{h.hexdigest()[:12]}"


__all__ = [
    "JUMP_SPEED_FACTOR",
    "JUMP_TOLERANCE_M",
    "AlignMode",
    "IngestOptions",
    "files_in_folder",
    "ingest",
    "jump_speed_bound_m_s",
]
