"""Packing the logs of other stacks: a runs file lists each run's setup and the files
``mrscore score`` would read (maps, trajectory files, bags, an adapter profile, the same
options); ``pack`` copies the raw files into the bundle, reads them back from there the way
``check`` will, and claims the scores they give.

A runs file (YAML or JSON; paths relative to its folder)::

    defaults:                      # optional: keys every run takes unless it gives its own
      profile: generic
    runs:
      - setup: paper2015/maze-n2-v1
        run_id: lab-maze-1         # optional
        maps: [merged.yaml]        # [ROBOT=]FILE, as 'mrscore score --map'
        trajectories: [robot_0=r0.tum, robot_1=r1.tum]
        bags: []                   # ROS 1 .bag files or ROS 2 bag folders
        dir: null                  # a folder read with the profile's file patterns (--dir)
        align: none                # none, auto or X,Y,YAW
        clock: header              # header or record (bags)
        format: auto               # tum, kitti, euroc, csv, parquet
        pose_source: estimate      # ground_truth or estimate
        kitti_rate_hz: 10
        allow_unsorted: false
"""

from __future__ import annotations

import re
import shutil
from collections import Counter
from pathlib import Path
from typing import Any

from pydantic import Field

from mrscore.errors import AdapterError, BundleError, MrscoreError, problem
from mrscore.leaderboard.archive import file_sha256
from mrscore.leaderboard.rescore import ingest_foreign, load_bundle_profile
from mrscore.leaderboard.staging import (
    check_new_bundle,
    claims_of,
    copy_folder,
    finish_bundle,
    staged_bundle,
)
from mrscore.spec.base import SpecModel
from mrscore.spec.bundle import (
    BundleEntry,
    BundleMetadata,
    Clock,
    ForeignLogs,
    KittiRate,
    RelPath,
    RunId,
    Text,
    TrajectoryFormatName,
)
from mrscore.trajectories.trajectory import PoseSource


class ForeignRun(SpecModel):
    """One run of a runs file: what ``mrscore score`` is given for it."""

    setup: Text
    run_id: RunId | None = None
    profile: RelPath | None = None
    maps: tuple[str, ...] = ()
    trajectories: tuple[str, ...] = ()
    bags: tuple[str, ...] = ()
    dir: str | None = None
    align: str = "none"
    clock: Clock | None = None
    format: TrajectoryFormatName = "auto"
    pose_source: PoseSource | None = None
    kitti_rate_hz: KittiRate | None = None
    allow_unsorted: bool = False


class ForeignRuns(SpecModel):
    """A runs file: the runs of one stack, with keys every run shares."""

    defaults: dict[str, Any] = Field(default_factory=dict)
    runs: tuple[dict[str, Any], ...] = Field(min_length=1)


def read_runs_file(path: Path) -> list[ForeignRun]:
    """The runs of a runs file, each with the defaults filled in.

    Raises:
        DocumentError: the file or a run breaks the format (one line per problem).
    """
    from mrscore.spec.loader import read_mapping, validate_as

    doc = validate_as(ForeignRuns, read_mapping(path), str(path))
    shared = set(ForeignRun.model_fields) - {"setup", "run_id"}
    unknown = sorted(set(doc.defaults) - shared)
    if unknown:
        raise BundleError(problem(path, "defaults", unknown, "are not keys runs may share",
                                  f"give defaults among {sorted(shared)}"))
    return [validate_as(ForeignRun, doc.defaults | run, f"{path}: runs[{i}]")
            for i, run in enumerate(doc.runs)]


def _no_link(path: Path) -> None:
    if path.is_symlink():
        raise BundleError(problem(path, None, None, "is a symbolic link",
                                  "give the file itself"))


def _copy_file(src: Path, dest: Path) -> None:
    _no_link(src)
    if not src.is_file():
        raise BundleError(problem(src, None, None, "is not a file", "give an existing file"))
    dest.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(src, dest)


def _map_image(yaml_path: Path) -> Path | None:
    """The image a map_server YAML names, which must lie in the YAML's folder or below it
    (the bundle keeps the pair as it is, and a bundle never names files outside itself)."""
    from mrscore.spec.loader import read_mapping

    image = read_mapping(yaml_path).get("image")
    if not isinstance(image, str):
        return None  # the map reader says what is wrong when the run is read
    parts = Path(image).parts
    if Path(image).is_absolute() or ".." in parts or "\\" in image:
        raise BundleError(problem(
            yaml_path, "image", image, "is not a file in the map's folder",
            "put the image beside the YAML and name it by a relative path"))
    return Path(image)


class _Layout:
    """Where each raw file goes in the bundle: ``foreign/<run id>/<kind><k>/<its name>``
    (names kept: a trajectory file's name may name its robot); profile files once each in
    ``profiles/``."""

    def __init__(self, root: Path, base: Path) -> None:
        self.root = root
        self.base = base
        self.profiles: dict[str, str] = {}
        #: The source of every copied file or folder, by its place in the bundle.
        self.copied: dict[Path, Path] = {}

    def _copy(self, src: Path, dest: Path) -> None:
        _no_link(src)
        if src.is_dir():  # a ROS 2 bag
            copy_folder(src, dest, "copy the file itself into the bag folder")
        else:
            _copy_file(src, dest)
        self.copied[dest] = src

    def shown(self, message: str) -> str:
        """``message`` with the bundle copies named by their source files."""
        for dest in sorted(self.copied, key=lambda p: -len(str(p))):
            message = message.replace(str(dest), str(self.copied[dest]))
        return message

    def source(self, text: str) -> Path:
        p = Path(text).expanduser()
        return p if p.is_absolute() else self.base / p

    def map(self, run_id: str, k: int, src: Path) -> str:
        folder = f"foreign/{run_id}/map{k}"
        self._copy(src, self.root / folder / src.name)
        image = _map_image(src)
        if image is not None:
            self._copy(src.parent / image, self.root / folder / image)
        return f"{folder}/{src.name}"

    def file(self, run_id: str, kind: str, k: int, src: Path) -> str:
        rel = f"foreign/{run_id}/{kind}{k}/{src.name}"
        self._copy(src, self.root / rel)
        return rel

    def profile(self, text: str | None) -> str | None:
        from mrscore.adapters.profile import profile_names

        if text is None:
            return None
        src = self.source(text)
        _no_link(src)
        if not src.is_file():
            if text in profile_names():
                return text  # a shipped profile, by name
            raise BundleError(problem(
                src, "profile", text, "is neither a profile file nor a shipped profile",
                f"use one of {', '.join(profile_names())}, or the path of a profile YAML"))
        digest = file_sha256(src)
        if digest not in self.profiles:
            stem = re.sub(r"[^A-Za-z0-9_.\-]+", "_", src.stem) or "profile"
            rel = f"profiles/{len(self.profiles)}-{stem}.yaml"
            self._copy(src, self.root / rel)
            self.profiles[digest] = rel
        return self.profiles[digest]


def _files_of_dir(run: ForeignRun, layout: _Layout, where: str) -> tuple[
    list[tuple[str, Path]], list[tuple[str, Path]]
]:
    """The maps and trajectory files the profile's file patterns find in the run's folder
    (what ``mrscore score --dir`` reads, with the profile as the check reads it from the
    bundle), named one by one so that the bundle lists them."""
    from mrscore.adapters.ingest import files_in_folder

    assert run.dir is not None
    profile = layout.profile(run.profile)
    if profile is None:
        raise BundleError(problem(where, "dir", run.dir, "is read through an adapter profile",
                                  "name one with profile (e.g. generic)"))
    try:
        return files_in_folder(load_bundle_profile(profile, layout.root),
                               layout.source(run.dir))
    except AdapterError as exc:
        raise BundleError(f"{where}: {layout.shown(str(exc))}") from None
    except MrscoreError as exc:
        raise BundleError(layout.shown(str(exc))) from None


def pack_foreign(runs_file: Path, out: Path, metadata: BundleMetadata) -> Path:
    """Pack the foreign logs a runs file lists into a submission bundle.

    Each run's files are copied into ``foreign/<run id>/`` (profile files into
    ``profiles/``), then read back from the bundle with the run's profile and options (the
    reader of ``mrscore score`` and of ``check``) and scored; those scores are claimed.

    Args:
        runs_file: the runs file (see the module's documentation).
        out: the bundle to write: a folder, or a file ending in ``.zip`` or ``.tar.gz``.
        metadata: algorithm name, version, authors and the rest.

    Returns:
        ``out``.

    Raises:
        MrscoreError: ``out`` exists, the runs file breaks the format, a setup is not a
            reference setup, a file is missing or a link, a map's image lies outside its
            folder, or a run cannot be read or scored (one line each; nothing is written).
    """
    from mrscore.scoring.foreign import parse_align, split_robot
    from mrscore.scoring.score import score_run
    from mrscore.setups.registry import default_registry
    from mrscore.spec.hashing import setup_hash
    from mrscore.spec.loader import validate_as

    out = Path(out)
    check_new_bundle(out)
    runs = read_runs_file(Path(runs_file))
    registry = default_registry()
    ids: Counter[str] = Counter()
    named = Counter(r.run_id for r in runs if r.run_id is not None)
    twice = sorted(r for r, n in named.items() if n > 1)
    if twice:
        raise BundleError(problem(runs_file, "run_id", twice, "names several runs",
                                  "give every run its own id"))
    with staged_bundle(out) as root:
        layout = _Layout(root, Path(runs_file).parent)
        entries = []
        for i, run in enumerate(runs):
            where = f"{runs_file}: runs[{i}]"
            setup = registry.get(run.setup)
            run_id = run.run_id
            if run_id is None:
                base = f"{setup.id.replace('/', '__')}__foreign__r"
                while f"{base}{ids[base]}" in named:
                    ids[base] += 1
                run_id = f"{base}{ids[base]}"
                ids[base] += 1
            maps = []
            for k, text in enumerate(run.maps):
                robot, path = split_robot(text)
                rel = layout.map(run_id, k, layout.source(str(path)))
                maps.append(rel if robot is None else {"robot": robot, "path": rel})
            trajectories = []
            for k, text in enumerate(run.trajectories):
                robot, path = split_robot(text)
                rel = layout.file(run_id, "trajectory", k, layout.source(str(path)))
                trajectories.append({"robot": robot, "path": rel})
            if run.dir is not None:
                more_maps, more_trajectories = _files_of_dir(run, layout, where)
                for robot, path in more_maps:
                    rel = layout.map(run_id, len(maps), path)
                    maps.append({"robot": robot, "path": rel})
                for robot, path in more_trajectories:
                    rel = layout.file(run_id, "trajectory", len(trajectories), path)
                    trajectories.append({"robot": robot, "path": rel})
            bags = [layout.file(run_id, "bag", k, layout.source(b))
                    for k, b in enumerate(run.bags)]
            foreign = validate_as(ForeignLogs, {
                "profile": layout.profile(run.profile),
                "maps": maps,
                "trajectories": trajectories,
                "bags": bags,
                "align": parse_align(run.align),
                "clock": run.clock,
                "trajectory_format": run.format,
                "pose_source": run.pose_source,
                "kitti_rate_hz": run.kitti_rate_hz,
                "allow_unsorted": run.allow_unsorted,
            }, where)
            # Read from the bundle's copies, exactly as the check will.
            try:
                card = score_run(ingest_foreign(foreign, root, setup), setup)
            except MrscoreError as exc:
                raise BundleError(layout.shown(str(exc))) from None
            entries.append(validate_as(BundleEntry, {
                "run_id": run_id,
                "setup_id": setup.id,
                "setup_hash": setup_hash(setup),
                "status": card.status,
                "foreign": foreign.model_dump(),
                "claimed": claims_of(card),
            }, where))
        finish_bundle(root, out, metadata, entries)
    return out


__all__ = ["ForeignRun", "ForeignRuns", "pack_foreign", "read_runs_file"]
