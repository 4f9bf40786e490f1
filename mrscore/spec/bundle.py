"""The models of a submission bundle: ``manifest.json`` (kind ``bundle``, spec version 1) with
its metadata, run entries, claimed scores and file list, and the report of a check.

These are plain data models (the rules of the format and nothing else): packing, checking and
rescoring live in :mod:`mrscore.leaderboard.pack`, :mod:`mrscore.leaderboard.check` and
:mod:`mrscore.leaderboard.rescore`.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable
from typing import Annotated, Literal

from pydantic import BaseModel, Field, field_validator, model_validator

from mrscore.spec.base import SpecModel
from mrscore.spec.runlog import PoseSource
from mrscore.spec.setup import SETUP_ID_PATTERN

Text = Annotated[str, Field(min_length=1, max_length=200)]
Sha256 = Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]
RelPath = Annotated[str, Field(min_length=1, max_length=1000)]
RunId = Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.\-]*$", max_length=200)]
#: The options of ``mrscore score`` that foreign logs are read with (runs files share them).
Clock = Literal["header", "record"]
TrajectoryFormatName = Literal["auto", "tum", "kitti", "euroc", "csv", "parquet"]
KittiRate = Annotated[float, Field(gt=0)]


class BundleMetadata(SpecModel):
    """Who submits what: shown on the leaderboard (always as escaped text)."""

    algorithm: Text
    version: Annotated[str, Field(min_length=1, max_length=100)]
    authors: tuple[Text, ...] = Field(min_length=1, max_length=100)
    link: Annotated[str, Field(max_length=500)] | None = None
    hardware: Annotated[str, Field(max_length=1000)] | None = None
    description: Annotated[str, Field(max_length=10_000)] | None = None

    @field_validator("link")
    @classmethod
    def _http_link(cls, value: str | None) -> str | None:
        # Only web links: a javascript: or data: URL in an href would run or show content.
        if value is not None and not re.match(r"^https?://[^\s\"'<>]+$", value):
            msg = f"link = {value!r} is not an http(s) URL; give a web address or leave it out"
            raise ValueError(msg)
        return value


class ForeignTrajectory(SpecModel):
    """A trajectory file of one robot (``robot`` ``None``: named inside the file)."""

    robot: Annotated[str, Field(max_length=100)] | None = None
    path: RelPath


class ForeignMap(SpecModel):
    """A map_server map of one robot (``robot`` ``None``: the merged map of the fleet)."""

    robot: Annotated[str, Field(max_length=100)] | None = None
    path: RelPath


class ForeignLogs(SpecModel):
    """Logs of another stack, the adapter profile that reads them and the options of
    ``mrscore score`` they are read with (the same defaults)."""

    profile: RelPath | None = None
    maps: tuple[RelPath | ForeignMap, ...] = ()
    trajectories: tuple[ForeignTrajectory, ...] = ()
    bags: tuple[RelPath, ...] = ()
    align: Literal["none", "auto"] | tuple[float, float, float] = "none"
    clock: Clock | None = None
    trajectory_format: TrajectoryFormatName = "auto"
    pose_source: PoseSource | None = None
    kitti_rate_hz: KittiRate | None = None
    allow_unsorted: bool = False

    def map_files(self) -> list[tuple[str | None, str]]:
        """(robot or None for the merged map, bundle path) of every map."""
        return [(None, m) if isinstance(m, str) else (m.robot, m.path) for m in self.maps]


class ClaimedScore(SpecModel):
    """A claimed metric value with the metric's definition version and unit."""

    value: float | None
    version: Annotated[int, Field(ge=1)]
    unit: Annotated[str, Field(max_length=50)]


class BundleEntry(SpecModel):
    """One run: its setup, its raw data (exactly one of ``runlog`` and ``foreign``) and the
    scores claimed for it."""

    run_id: RunId
    setup_id: Annotated[str, Field(pattern=SETUP_ID_PATTERN, max_length=128)]
    setup_hash: Sha256
    status: Literal["success", "failed"]
    runlog: RelPath | None = None
    foreign: ForeignLogs | None = None
    claimed: dict[str, ClaimedScore] = Field(min_length=1)

    @model_validator(mode="after")
    def _one_source(self) -> BundleEntry:
        if (self.runlog is None) == (self.foreign is None):
            msg = (
                f"run {self.run_id!r} must give exactly one of runlog (a RunLog folder) and "
                "foreign (logs with an adapter profile)"
            )
            raise ValueError(msg)
        return self

    def paths(self) -> list[str]:
        """Every bundle path this entry refers to (the RunLog folder counts as one)."""
        if self.runlog is not None:
            return [self.runlog]
        assert self.foreign is not None
        out = [p for _, p in self.foreign.map_files()]
        out += [t.path for t in self.foreign.trajectories]
        out += list(self.foreign.bags)
        if self.foreign.profile is not None and is_profile_path(self.foreign.profile):
            out.append(self.foreign.profile)
        return out


class BundleFile(SpecModel):
    """A file of the bundle (other than the manifest) with its size and SHA-256."""

    path: RelPath
    sha256: Sha256
    size_bytes: Annotated[int, Field(ge=0)]


class BundleManifest(SpecModel):
    """``manifest.json`` of a submission bundle (spec v1)."""

    kind: Literal["bundle"] = "bundle"
    spec_version: Literal[1] = 1
    metadata: BundleMetadata
    entries: tuple[BundleEntry, ...] = Field(min_length=1)
    files: tuple[BundleFile, ...] = ()
    software: dict[str, str] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _unique(self) -> BundleManifest:
        dup = _repeated(e.run_id for e in self.entries)
        if dup:
            msg = f"entries repeat run ids {dup}; give every run its own id"
            raise ValueError(msg)
        dup = _repeated(f.path for f in self.files)
        if dup:
            msg = f"files lists {dup} more than once; list every file once"
            raise ValueError(msg)
        return self


class CheckProblem(BaseModel):
    """One finding of a check: a stable ``code``, the bundle ``file`` it is about, the
    one-line ``message``."""

    code: str
    file: str
    message: str


class CheckReport(BaseModel):
    """The machine-readable result of :func:`check_bundle`."""

    ok: bool
    bundle: str
    algorithm: str | None = None
    version: str | None = None
    runs: int = 0
    runs_rescored: int = 0
    runs_foreign: int = 0
    setups: dict[str, int] = Field(default_factory=dict)
    problems: list[CheckProblem] = Field(default_factory=list)



def is_profile_path(profile: str) -> bool:
    """Whether an entry's ``profile`` names a profile file of the bundle (a path) rather than a
    shipped profile (a bare name)."""
    return "/" in profile or profile.endswith((".yaml", ".yml", ".json"))


def _repeated(values: Iterable[str]) -> list[str]:
    return sorted(v for v, n in Counter(values).items() if n > 1)


__all__ = [
    "BundleEntry",
    "BundleFile",
    "BundleManifest",
    "BundleMetadata",
    "CheckProblem",
    "CheckReport",
    "ClaimedScore",
    "Clock",
    "ForeignLogs",
    "ForeignMap",
    "ForeignTrajectory",
    "KittiRate",
    "RelPath",
    "RunId",
    "Sha256",
    "Text",
    "TrajectoryFormatName",
    "is_profile_path",
]
