"""The metric conformance suite: tiny runs with hand-derived expected scores, checked against
the installed scorer.

Each case is a folder holding ``case.yaml`` (what the inputs are, the expected value of every
metric checked, and the derivation by hand), a setup file with its ground truth, TUM
trajectories and map_server maps; small maps may instead be ASCII grids inside ``case.yaml``.
The format is described in the suite's README (``spec/v1/conformance/README.md``). A case is
turned into a RunLog in memory through the public readers, scored with
:func:`mrscore.scoring.score.score_run`, and every expected value is compared with the
ScoreCard's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from mrscore.errors import MrscoreError, SpecError, problem

if TYPE_CHECKING:
    from mrscore.maps.grid import OccupancyGrid
    from mrscore.runlog.model import RunLog
    from mrscore.spec.scorecard import ScoreCard
    from mrscore.spec.setup import Setup

#: File name of a case inside its folder.
CASE_FILE = "case.yaml"
#: Absolute tolerance used when a case gives none.
DEFAULT_TOLERANCE = 1e-6
#: ASCII grid cells: occupied, free, unknown (nav_msgs/OccupancyGrid values).
GRID_CHARS = {"#": 100, ".": 0, "?": -1}
_SOURCES = ("ground_truth", "estimate")


class CaseError(SpecError):
    """A malformed case file: the suite is broken, not the scorer."""


@dataclass(frozen=True)
class Mismatch:
    """One expectation the scorer did not meet."""

    metric: str
    expected: float | str | None
    got: float | str | None
    detail: str

    def line(self) -> str:
        """``metric: expected X, got Y (detail)``."""
        return f"{self.metric}: expected {_show(self.expected)}, got {_show(self.got)}" + (
            f" ({self.detail})" if self.detail else ""
        )


@dataclass(frozen=True)
class CaseResult:
    """The outcome of one case."""

    case_id: str
    path: Path
    checked: int
    mismatches: tuple[Mismatch, ...] = ()
    #: The error the scorer raised when none was expected (one line), else None.
    error: str | None = None

    @property
    def ok(self) -> bool:
        return not self.mismatches and self.error is None

    def line(self) -> str:
        """One line: ``ok   CASE`` or ``FAIL CASE: what differs``."""
        if self.ok:
            return f"ok   {self.case_id}"
        parts = [m.line() for m in self.mismatches]
        if self.error is not None:
            parts.append(f"scoring failed: {self.error}")
        return f"FAIL {self.case_id}: " + "; ".join(parts)

    def to_json(self) -> dict[str, Any]:
        return {
            "id": self.case_id,
            "path": str(self.path),
            "ok": self.ok,
            "checked": self.checked,
            "mismatches": [
                {"metric": m.metric, "expected": m.expected, "got": m.got, "detail": m.detail}
                for m in self.mismatches
            ],
            "error": self.error,
        }


@dataclass(frozen=True)
class Expectation:
    """What a case expects: an error, or a status and metric values."""

    error: bool = False
    status: str | None = None
    #: metric key -> (value or None for "null with a reason", absolute tolerance)
    metrics: Mapping[str, tuple[float | None, float]] = field(default_factory=dict)


@dataclass(frozen=True)
class Case:
    """A parsed case: its folder, id and what it expects; the inputs stay in ``doc``."""

    path: Path
    case_id: str
    expected: Expectation
    doc: Mapping[str, Any]


def _show(v: object) -> str:
    if v is None:
        return "null"
    if isinstance(v, float):
        return f"{v:.12g}"
    return str(v)


def default_cases_dir() -> Path:
    """The suite shipped with mrscore (``spec/v1/conformance``)."""
    from mrscore.resources import data_dir

    return data_dir("spec") / "v1" / "conformance"


def find_cases(root: Path) -> list[Path]:
    """The case folders under ``root``: ``root`` itself when it holds ``case.yaml``, else
    every folder below it that does, sorted by path.

    Raises:
        CaseError: ``root`` is not a folder or holds no case.
    """
    root = Path(root)
    if not root.is_dir():
        raise CaseError(
            problem(root, None, None, "is not a folder", "give a case folder or a folder of cases")
        )
    if (root / CASE_FILE).is_file():
        return [root]
    found = sorted(p.parent for p in root.rglob(CASE_FILE))
    if not found:
        raise CaseError(
            problem(root, None, None, f"holds no {CASE_FILE}", "give a folder of conformance cases")
        )
    return found


# ----------------------------------------------------------------------------- parsing


def _need(doc: Mapping[str, Any], key: str, where: Path, kind: type, prefix: str = "") -> Any:
    """``doc[key]``, which must be a ``kind``; ``prefix`` names ``doc`` in messages."""
    if key not in doc:
        raise CaseError(problem(where, prefix + key, None, "is missing", "see the suite's README"))
    value = doc[key]
    if not isinstance(value, kind):
        raise CaseError(
            problem(where, prefix + key, value, f"must be a {kind.__name__}", "see the README")
        )
    return value


def _number(value: object, where: Path, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise CaseError(problem(where, key, value, "must be a finite number"))
    return float(value)


def _expectation(doc: Mapping[str, Any], where: Path) -> Expectation:
    exp = _need(doc, "expected", where, dict)
    if exp.get("error", False) is True:
        return Expectation(error=True)
    status = exp.get("status")
    if status not in (None, "success", "failed", "unknown"):
        raise CaseError(
            problem(where, "expected.status", status, "must be success, failed or unknown")
        )
    default_tol = _number(exp.get("tolerance", DEFAULT_TOLERANCE), where, "expected.tolerance")
    metrics: dict[str, tuple[float | None, float]] = {}
    raw = exp.get("metrics", {})
    if not isinstance(raw, dict):
        raise CaseError(problem(where, "expected.metrics", raw, "must be a mapping"))
    for name, spec in raw.items():
        key = f"expected.metrics.{name}"
        tol = default_tol
        if isinstance(spec, dict):
            tol = _number(spec.get("tolerance", default_tol), where, f"{key}.tolerance")
            spec = spec.get("value")
        metrics[str(name)] = (None if spec is None else _number(spec, where, key), tol)
    if status is None and not metrics:
        raise CaseError(
            problem(where, "expected", exp, "expects nothing", "give error, status or metrics")
        )
    return Expectation(status=status, metrics=metrics)


def load_case(folder: Path) -> Case:
    """Read ``folder/case.yaml``.

    Raises:
        CaseError: a missing or malformed case file (one line naming file and field).
    """
    path = Path(folder) / CASE_FILE
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise CaseError(problem(path, None, None, f"cannot be read ({exc.strerror})")) from None
    except yaml.YAMLError as exc:
        raise CaseError(problem(path, None, None, f"is not valid YAML ({exc})")) from None
    if not isinstance(doc, dict) or doc.get("kind") != "conformance_case":
        raise CaseError(
            problem(
                path,
                "kind",
                doc.get("kind") if isinstance(doc, dict) else doc,
                "is not a conformance case",
                "kind must be conformance_case",
            )
        )
    if doc.get("spec_version") != 1:
        raise CaseError(
            problem(
                path,
                "spec_version",
                doc.get("spec_version"),
                "must be 1",
                "upgrade mrscore to read newer cases",
            )
        )
    case_id = _need(doc, "id", path, str)
    _need(doc, "inputs", path, dict)
    return Case(path=Path(folder), case_id=case_id, expected=_expectation(doc, path), doc=doc)


def ascii_grid(
    text: str, resolution_m: float, origin: Sequence[float], where: str
) -> OccupancyGrid:
    """An :class:`~mrscore.maps.grid.OccupancyGrid` from an ASCII picture: one line per row,
    the top line the row of highest y (as in a map image); ``#`` occupied, ``.`` free, ``?``
    unknown. An empty text is a map of zero cells.

    Raises:
        CaseError: a character other than ``#.?``, or rows of different lengths.
    """
    from mrscore.maps.grid import OccupancyGrid

    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    width = len(lines[0]) if lines else 0
    data = np.zeros((len(lines), width), dtype=np.int8)
    for i, ln in enumerate(lines):
        if len(ln) != width:
            raise CaseError(
                problem(where, f"grid line {i + 1}", ln, f"has {len(ln)} cells, not {width}")
            )
        bad = set(ln) - set(GRID_CHARS)
        if bad:
            raise CaseError(
                problem(
                    where,
                    f"grid line {i + 1}",
                    ln,
                    f"holds {sorted(bad)[0]!r}",
                    "use # (occupied), . (free) and ? (unknown)",
                )
            )
        data[len(lines) - 1 - i] = [GRID_CHARS[c] for c in ln]
    if len(origin) != 3:
        raise CaseError(problem(where, "origin", list(origin), "must be [x_m, y_m, yaw_rad]"))
    x, y, yaw = (float(v) for v in origin)
    return OccupancyGrid(data=data, resolution_m=float(resolution_m), origin=(x, y, yaw))


def build_runlog(case: Case) -> tuple[RunLog, Setup]:
    """The case's (RunLog, Setup), read through mrscore's public readers.

    Raises:
        CaseError: a malformed input entry.
        AdapterError: a trajectory or map file that cannot be read.
        SpecError, GroundTruthError: an invalid setup.
    """
    from mrscore.adapters.map_server import read_map
    from mrscore.adapters.trajectory_files import read_tum
    from mrscore.runlog.model import MERGED, InMemoryMaps, MapSnapshot, RunLog
    from mrscore.spec.hashing import setup_hash
    from mrscore.spec.loader import load_setup
    from mrscore.spec.runlog import RunMeta
    from mrscore.trajectories.trajectory import PoseSource, Trajectory

    where = case.path / CASE_FILE
    inputs = case.doc["inputs"]
    setup = load_setup(case.path / _need(inputs, "setup", where, str, "inputs."))
    trajectories: dict[str, dict[PoseSource, Trajectory]] = {}
    for i, entry in enumerate(inputs.get("trajectories") or []):
        key = f"inputs.trajectories.{i}"
        if not isinstance(entry, dict):
            raise CaseError(problem(where, key, entry, "must be a mapping"))
        robot = _need(entry, "robot", where, str, f"{key}.")
        source = entry.get("source", "ground_truth")
        if source not in _SOURCES:
            raise CaseError(
                problem(where, f"{key}.source", source, "must be ground_truth or estimate")
            )
        tr = read_tum(case.path / _need(entry, "file", where, str, f"{key}."), source=source)
        trajectories.setdefault(robot, {})[source] = tr
    snapshots: list[MapSnapshot] = []
    for i, entry in enumerate(inputs.get("maps") or []):
        key = f"inputs.maps.{i}"
        if not isinstance(entry, dict):
            raise CaseError(problem(where, key, entry, "must be a mapping"))
        robot = _need(entry, "robot", where, str, f"{key}.")
        t_s = _number(entry.get("t_s"), where, f"{key}.t_s")
        if "file" in entry:
            grid = read_map(case.path / _need(entry, "file", where, str, f"{key}."))
        else:
            text = entry.get("grid")
            if not isinstance(text, str):
                raise CaseError(problem(where, f"{key}.grid", text, "give file or grid"))
            res = _number(entry.get("resolution_m", 1.0), where, f"{key}.resolution_m")
            grid = ascii_grid(text, res, entry.get("origin", (0.0, 0.0, 0.0)), f"{where} {key}")
        snapshots.append(MapSnapshot(t_s=t_s, robot=robot, grid=grid))
    run = inputs.get("run") or {}
    if not isinstance(run, dict):
        raise CaseError(problem(where, "inputs.run", run, "must be a mapping"))
    bounds = {
        k: None if run.get(k) is None else _number(run[k], where, f"inputs.run.{k}")
        for k in ("start_time_s", "end_time_s")
    }
    robots = sorted({s.robot for s in snapshots if s.robot != MERGED} | set(trajectories))
    meta = RunMeta(
        run_id=f"conformance-{case.case_id}",
        setup_id=setup.id,
        setup_hash=setup_hash(setup),
        clock="file",
        status="foreign",
        robots=tuple(robots),
        start_time_s=bounds["start_time_s"],
        end_time_s=bounds["end_time_s"],
        notes={"conformance_case": case.case_id},
    )
    return RunLog(meta=meta, trajectories=trajectories, maps=InMemoryMaps(snapshots)), setup


# ----------------------------------------------------------------------------- checking


def _compare(case: Case, card: ScoreCard) -> list[Mismatch]:
    exp = case.expected
    out: list[Mismatch] = []
    if exp.status is not None and card.status != exp.status:
        out.append(Mismatch("status", exp.status, card.status, ""))
    for name, (want, tol) in exp.metrics.items():
        mv = card.metrics.get(name)
        if mv is None:
            out.append(Mismatch(name, want, None, "the scorecard has no such metric"))
        elif want is None:
            if mv.value is not None:
                out.append(Mismatch(name, None, mv.value, "must be null with a reason"))
            elif not mv.reason:
                out.append(Mismatch(name, None, None, "null without a reason"))
        elif mv.value is None:
            out.append(Mismatch(name, want, None, mv.reason or "null"))
        elif not abs(mv.value - want) <= tol:
            out.append(Mismatch(name, want, mv.value, f"tolerance {tol:g}"))
    return out


def run_case(folder: Path) -> CaseResult:
    """Score one case and compare with its expectations. Any error the scorer (or a reader
    of the inputs) raises fails the case, unless the case expects an error.

    Raises:
        CaseError: the case file itself is malformed (a broken suite, not a scorer failure).
    """
    from mrscore.scoring.score import score_run

    case = load_case(folder)
    checked = len(case.expected.metrics) + (case.expected.status is not None)
    try:
        runlog, setup = build_runlog(case)
        card = score_run(runlog, setup)
    except CaseError:
        raise
    except MrscoreError as exc:
        if case.expected.error:
            return CaseResult(case.case_id, case.path, 1)
        return CaseResult(case.case_id, case.path, checked, error=str(exc))
    except Exception as exc:  # a crash of the scorer is a failed case, reported as such
        return CaseResult(
            case.case_id, case.path, max(checked, 1), error=f"{type(exc).__name__}: {exc}"
        )
    if case.expected.error:
        return CaseResult(
            case.case_id,
            case.path,
            1,
            (Mismatch("error", "an error", card.status, "the scorer returned a scorecard"),),
        )
    return CaseResult(case.case_id, case.path, checked, tuple(_compare(case, card)))


def run_suite(root: Path | None = None) -> list[CaseResult]:
    """Run every case under ``root`` (default: the shipped suite), in path order.

    Raises:
        CaseError: ``root`` holds no case, or a case file is malformed.
    """
    return [run_case(p) for p in find_cases(root if root is not None else default_cases_dir())]


__all__ = [
    "CASE_FILE",
    "Case",
    "CaseError",
    "CaseResult",
    "Expectation",
    "Mismatch",
    "ascii_grid",
    "build_runlog",
    "default_cases_dir",
    "find_cases",
    "load_case",
    "run_case",
    "run_suite",
]
