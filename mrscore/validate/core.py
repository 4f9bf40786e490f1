"""``validate_paths``: check files and folders of mrscore documents and report every problem.

Folders are searched recursively for ``.yaml``, ``.yml`` and ``.json`` files. A folder holding
``runlog.json`` is a RunLog (its ``runlog.json`` is validated as kind ``runlog``); a folder
holding a ``manifest.json`` of kind ``bundle``, and a ``.zip``, ``.tar.gz`` or ``.tgz`` file,
is a submission bundle, checked by :func:`mrscore.leaderboard.bundle.check_bundle`. A YAML
without ``kind`` that is a map_server map is data: a map that a setup or sweep checked in the
same call names is linted through it; any other map (named on its own, or in a folder that no
setup refers to it from) is linted on its own. A ROS 2 bag's ``metadata.yaml`` found in a
folder is data too, and skipped.

A path that cannot be read, and a folder holding nothing to check, are errors.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mrscore.errors import MrscoreError
from mrscore.spec.loader import identify, parse_document, read_mapping
from mrscore.spec.problems import Problem, problems_of
from mrscore.spec.setup import OccupancyMapGroundTruth, Setup
from mrscore.spec.sweep import Sweep, expand
from mrscore.validate.lints import map_yaml_lints, setup_lints, sweep_lints

DOCUMENT_SUFFIXES = (".yaml", ".yml", ".json")
#: File names of submission bundle archives (see docs/leaderboard.md).
BUNDLE_SUFFIXES = (".zip", ".tar.gz", ".tgz")
_MAP_KEYS = frozenset({"image", "resolution"})


@dataclass
class ValidationReport:
    """What :func:`validate_paths` found.

    Attributes:
        files: every file or folder checked, as named in the problems.
        problems: every problem, in the order found.
    """

    files: list[str] = field(default_factory=list)
    problems: list[Problem] = field(default_factory=list)

    @property
    def errors(self) -> list[Problem]:
        """Problems of severity ``error``."""
        return [p for p in self.problems if p.severity == "error"]

    @property
    def warnings(self) -> list[Problem]:
        """Problems of severity ``warning``."""
        return [p for p in self.problems if p.severity == "warning"]

    @property
    def ok(self) -> bool:
        """True when there is no error (warnings allowed)."""
        return not self.errors

    def summary(self) -> str:
        """``"N files, E errors, W warnings"``."""
        n, e, w = len(self.files), len(self.errors), len(self.warnings)
        return (
            f"{n} file{'s' if n != 1 else ''}, {e} error{'s' if e != 1 else ''}, "
            f"{w} warning{'s' if w != 1 else ''}"
        )

    def to_json(self) -> list[dict[str, Any]]:
        """The problems as JSON-safe objects (file, field, value, severity, message, fix)."""
        return [p.to_dict() for p in self.problems]


def _is_bag_metadata(data: dict[str, Any]) -> bool:
    """A ROS 2 bag's ``metadata.yaml``: data that ``mrscore score --bag`` reads, no document."""
    return "kind" not in data and "rosbag2_bagfile_information" in data


def _is_map_yaml(data: dict[str, Any]) -> bool:
    return "kind" not in data and set(data) >= _MAP_KEYS


def _dedupe(problems: Iterable[Problem]) -> list[Problem]:
    seen: set[tuple[str, str | None, str, str]] = set()
    out: list[Problem] = []
    for p in problems:
        key = (p.file, p.field, p.message, p.severity)
        if key not in seen:
            seen.add(key)
            out.append(p)
    return out


def validate_setup(setup: Setup, file: str, prefix: str = "") -> list[Problem]:
    """Lint a loaded setup (``base_dir`` set); schema errors were caught when it loaded."""
    return setup_lints(setup, file, prefix)


def validate_sweep(sweep: Sweep, file: str) -> list[Problem]:
    """Lint a sweep: its patches, then every concrete setup it expands to."""
    out = sweep_lints(sweep, file)
    try:
        setups = expand(sweep, source=file)
    except MrscoreError as exc:
        return out + problems_of(exc, file)
    # Concrete setups of one sweep share most problems (one terrain, many fleet sizes); report
    # each distinct problem once, naming the first setup that has it.
    first: dict[tuple[str | None, str, str], tuple[Problem, str, int]] = {}
    for setup in setups:
        for p in setup_lints(setup, file):
            key = (p.field, p.message, p.severity)
            if key in first:
                q, sid, n = first[key]
                first[key] = (q, sid, n + 1)
            else:
                first[key] = (p, setup.id, 1)
    for p, sid, n in first.values():
        more = f" and {n - 1} more" if n > 1 else ""
        out.append(
            Problem(p.file, p.field, p.value, f"{p.message} (in {sid}{more})", p.fix, p.severity)
        )
    return out


def _validate_runlog_dir(folder: Path, name: str) -> list[Problem]:
    meta = folder / "runlog.json"
    shown = f"{name.rstrip('/')}/runlog.json"
    try:
        data = read_mapping(meta)
        if data.get("kind") != "runlog":
            return [
                Problem(
                    shown,
                    "kind",
                    data.get("kind"),
                    "runlog.json of a RunLog folder must be of kind 'runlog'",
                    "set kind: runlog",
                )
            ]
        parse_document(data, shown)
    except MrscoreError as exc:
        return problems_of(exc, shown)
    card = folder / "scorecard.json"
    if card.is_file():
        # A run folder of ``mrscore run`` keeps the run's ScoreCard beside its RunLog.
        card_name = f"{name.rstrip('/')}/scorecard.json"
        try:
            parse_document(read_mapping(card), card_name)
        except MrscoreError as exc:
            return problems_of(exc, card_name)
    return []


def _is_bundle(folder: Path) -> bool:
    manifest = folder / "manifest.json"
    if not _is_file(manifest):
        return False
    try:
        data = json.loads(manifest.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return True  # reported when it is checked
    return isinstance(data, dict) and data.get("kind") == "bundle"


def _validate_bundle_dir(folder: Path, name: str) -> list[Problem]:
    from mrscore.leaderboard.bundle import check_bundle as check

    try:
        result = check(folder)
    except MrscoreError as exc:
        return problems_of(exc, name)
    return _bundle_problems(result, name)


def _bundle_problems(result: object, name: str) -> list[Problem]:
    """Problems from a bundle check's result: anything with ``problems`` (Problem objects,
    strings or mappings) or ``ok``/``errors``; an unknown shape counts as passed."""
    items: Any = getattr(result, "problems", None)
    if items is None and isinstance(result, dict):
        items = result.get("problems", result.get("errors"))
    if items is None:
        items = getattr(result, "errors", None)
    out: list[Problem] = []
    for item in items or []:
        if isinstance(item, Problem):
            out.append(item)
        elif isinstance(item, dict):
            out.append(
                Problem(
                    str(item.get("file", name)),
                    item.get("field"),
                    item.get("value"),
                    str(item.get("message", item)),
                    item.get("fix"),
                    "warning" if item.get("severity") == "warning" else "error",
                )
            )
        else:
            msg = str(getattr(item, "message", None) or item)
            # The check names files inside the bundle after the bundle's own name; the
            # problem already names the bundle as given.
            base = Path(name.rstrip("/")).name
            for lead in (f"{base}: ", f"{base}/"):
                if base and msg.startswith(lead):
                    msg = msg[len(lead) :]
                    break
            out.append(Problem(name, getattr(item, "field", None), None, msg))
    ok = getattr(result, "ok", None)
    if ok is False and not out:
        out.append(Problem(name, None, None, "the bundle check failed"))
    return out


def _internal(name: str, exc: Exception) -> Problem:
    # Validation must report, never crash; an unexpected exception is a bug in mrscore, said so.
    return Problem(
        name,
        None,
        None,
        f"internal error while validating ({type(exc).__name__}: {exc})",
        "please report this as an mrscore bug",
    )


def _unreadable(name: str, exc: OSError, what: str) -> Problem:
    reason = exc.strerror or type(exc).__name__
    return Problem(name, None, None, f"cannot read the {what} ({reason})", "check its permissions")


def _is_file(path: Path) -> bool:
    try:
        return path.is_file()
    except OSError:
        return False  # an unreadable entry is reported when it is read


def _is_bundle_archive(path: Path) -> bool:
    return path.name.lower().endswith(BUNDLE_SUFFIXES)


def _walk(folder: Path) -> Iterable[tuple[str, Path, OSError | None]]:
    """``(what, path, error)`` under ``folder``, sorted, hidden entries skipped; ``what`` is
    ``"runlog"``, ``"bundle"``, ``"file"`` or ``"unreadable"`` (a folder that cannot be listed,
    with its error)."""
    try:
        children = sorted(folder.iterdir())
    except OSError as exc:
        yield "unreadable", folder, exc
        return
    if _is_file(folder / "runlog.json"):
        yield "runlog", folder, None
        return
    if _is_bundle(folder):
        yield "bundle", folder, None
        return
    for child in children:
        if child.name.startswith("."):
            continue
        try:
            is_dir, is_link = child.is_dir(), child.is_symlink()
        except OSError:
            is_dir = is_link = False
        if is_dir:
            if is_link:
                continue  # a linked folder may lead back up the tree
            yield from _walk(child)
        elif child.suffix.lower() in DOCUMENT_SUFFIXES:
            yield "file", child, None
        elif _is_bundle_archive(child):
            yield "bundle", child, None


def _map_refs(value: object, base: Path, out: set[Path]) -> None:
    """The map YAMLs a setup body (or a sweep's base, patches and axis values) names."""
    stack = [value]
    while stack:
        node = stack.pop()
        if isinstance(node, dict):
            if node.get("kind") == "occupancy_map" and isinstance(node.get("yaml"), str):
                out.add(_resolved(base / node["yaml"]))
            stack.extend(node.values())
        elif isinstance(node, list | tuple):
            stack.extend(node)


def _resolved(path: Path) -> Path:
    try:
        return path.resolve()
    except (OSError, RuntimeError):
        return path.absolute()


def _referenced_maps(model: object, folder: Path) -> set[Path]:
    out: set[Path] = set()
    if isinstance(model, Setup):
        gt = model.environment.ground_truth
        if isinstance(gt, OccupancyMapGroundTruth):
            out.add(_resolved(folder / gt.yaml))
    elif isinstance(model, Sweep):
        _map_refs(model.base, folder, out)
        for axis in model.axes:
            _map_refs(axis.values, folder, out)
            if axis.path is not None and axis.path.endswith("ground_truth.yaml"):
                names = axis.values.values() if isinstance(axis.values, dict) else axis.values
                out.update(_resolved(folder / v) for v in names or [] if isinstance(v, str))
    return out


@dataclass
class _Run:
    """State of one :func:`validate_paths` call: the report and the map YAMLs seen in folders
    and named by setups."""

    report: ValidationReport = field(default_factory=ValidationReport)
    maps_found: dict[Path, tuple[Path, str]] = field(default_factory=dict)
    maps_named: set[Path] = field(default_factory=set)

    def check(self, what: str, path: Path, name: str, explicit: bool) -> bool:
        """Check one target; returns whether it counts as a checked file."""
        try:
            if what == "runlog":
                counted, found = True, _validate_runlog_dir(path, name)
            elif what == "bundle":
                counted, found = True, _validate_bundle_dir(path, name)
            else:
                counted, found = self._document(path, name, explicit)
        except MrscoreError as exc:
            counted, found = True, problems_of(exc, name)
        except Exception as exc:
            counted, found = True, [_internal(name, exc)]
        if counted:
            self.report.files.append(name)
        self.report.problems.extend(found)
        return counted

    def _document(self, path: Path, name: str, explicit: bool) -> tuple[bool, list[Problem]]:
        try:
            data = read_mapping(path)
        except MrscoreError as exc:
            return True, problems_of(exc, name)
        if _is_bag_metadata(data) and not explicit:
            return False, []
        if _is_map_yaml(data):
            if explicit:
                return True, map_yaml_lints(path, name, None)
            # Data of setups: linted through those that name it, else on its own at the end.
            self.maps_found.setdefault(_resolved(path), (path, name))
            return False, []
        try:
            identify(data, name)
            model = parse_document(data, name)
        except MrscoreError as exc:
            return True, problems_of(exc, name)
        folder = _resolved(path).parent
        self.maps_named |= _referenced_maps(model, folder)
        if isinstance(model, Setup):
            return True, validate_setup(model.with_base_dir(folder), name)
        if isinstance(model, Sweep):
            return True, validate_sweep(model.with_base_dir(folder, source=name), name)
        return True, []

    def lint_unnamed_maps(self) -> None:
        """Lint, on their own, the map YAMLs found in folders that no setup checked names."""
        for key, (path, name) in self.maps_found.items():
            if key not in self.maps_named:
                self.check("file", path, name, explicit=True)


def validate_paths(paths: Sequence[str | Path], strict: bool = False) -> ValidationReport:
    """Validate files and folders of mrscore documents.

    Args:
        paths: files and folders; folders are searched recursively (see the module docstring).
        strict: report warnings as errors.

    Returns:
        The report; ``report.ok`` is False when any error was found. Never raises for bad
        input: every finding, including unreadable files and folders and folders with nothing
        to check, is a problem in the report.
    """
    run = _Run()
    report = run.report
    for given in paths:
        root = Path(given)
        root_name = str(given)
        try:
            is_dir = root.is_dir()
            exists = is_dir or root.exists()
        except OSError as exc:
            report.files.append(root_name)
            report.problems.append(_unreadable(root_name, exc, "path"))
            continue
        if not exists:
            report.files.append(root_name)
            report.problems.append(
                Problem(root_name, None, None, "no such file or directory", "check the path")
            )
            continue
        if not is_dir:
            what = "bundle" if _is_bundle_archive(root) else "file"
            run.check(what, root, root_name, explicit=True)
            continue
        checked = 0
        maps_before = len(run.maps_found)
        for what, path, error in _walk(root):
            name = root_name if path == root else str(path)
            if error is not None:
                report.files.append(name)
                report.problems.append(_unreadable(name, error, "folder"))
                checked += 1
            elif run.check(what, path, name, explicit=False):
                checked += 1
        if checked == 0 and len(run.maps_found) == maps_before:
            report.problems.append(
                Problem(
                    root_name,
                    None,
                    None,
                    "holds nothing to check: no .yaml, .yml or .json file, RunLog folder or "
                    "bundle in it or below it",
                    "give the folder of your setups, sweeps, geometry, adapter profiles, "
                    "RunLogs or bundles",
                )
            )
    run.lint_unnamed_maps()
    report.problems = _dedupe(report.problems)
    if strict:
        report.problems = [p.as_error() for p in report.problems]
    return report


__all__ = [
    "BUNDLE_SUFFIXES",
    "DOCUMENT_SUFFIXES",
    "ValidationReport",
    "validate_paths",
    "validate_setup",
    "validate_sweep",
]
