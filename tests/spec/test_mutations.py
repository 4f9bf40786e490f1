"""Mutants of valid documents of every kind, each checked through ``mrscore validate``.

Every valid document of the corpus (setup, sweep, geometry, the shipped adapter profiles, a
RunLog's ``runlog.json``, a ScoreCard and a bundle manifest written by the library's own
writers) is broken in ways that are errors whatever the surrounding field is: a wrong type,
an unknown or a repeated key, a number out of its range, an integer too long to read, a
non-finite number, truncated text, binary garbage. Each mutant must end in exit 1 with one
line per problem, every line naming the file and, for a mutation at a field, that field; no
traceback and no "internal error".

Which mappings take any key (``labels``, ``notes``, a metric's ``params``...) is listed by hand
below from the format pages, not read from the models.
"""

from __future__ import annotations

import copy
import json
import random
import re
import shutil
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

import mrscore.cli.validate  # noqa: F401  (registers the verb)
from mrscore.cli.app import app

HERE = Path(__file__).parent
CORPUS = HERE / "corpus" / "v1"
RECORDS = HERE / "corpus" / "v1_records"
PROFILES = HERE.parents[1] / "adapters"
runner = CliRunner()

#: The documents, as (kind, path relative to the world, format).
DOCUMENTS: list[tuple[str, str, str]] = [
    ("setup", "room.setup.yaml", "yaml"),
    ("sweep", "room.sweep.yaml", "yaml"),
    ("geometry", "terrains/room.geometry.yaml", "yaml"),
    ("geometry", "terrains/hall.geometry.yaml", "yaml"),
    ("runlog", "records/run.runlog.json", "json"),
    ("scorecard", "records/run.scorecard.json", "json"),
    ("bundle", "records/bundle.manifest.json", "json"),
    *[("adapter_profile", f"profiles/{p.name}", "yaml") for p in sorted(PROFILES.glob("*.yaml"))],
]

#: Mappings whose keys are free (any key is fine; their values are still typed), and values
#: that take any content at all, as dotted paths with ``*`` for any key or index.
FREE_KEYS: dict[str, tuple[str, ...]] = {
    "setup": ("labels",),
    "sweep": (),
    "geometry": (),
    "adapter_profile": (),
    "runlog": ("software", "notes"),
    "scorecard": ("algorithm", "metrics", "software"),
    "bundle": ("software", "entries.*.claimed"),
}
FREE_VALUES: dict[str, tuple[str, ...]] = {
    "runlog": ("notes",),
    "scorecard": ("metrics.*.params", "metrics.*.provenance"),
}
#: Fields of a base that an axis with a path replaces in every concrete setup: their value
#: in the base is never used, so no mutation of it is an error.
OVERRIDDEN: dict[str, tuple[str, ...]] = {"sweep": ("base.fleet.groups.0.count",)}
#: Kinds whose numbers are strictly typed (a boolean or a quoted number is an error).
STRICT_NUMBERS = ("setup", "sweep", "geometry")

#: Hand-picked values out of the range of their field: (kind, dotted path, value, field
#: word the error must name).
OUT_OF_RANGE: list[tuple[str, str, Any, str]] = [
    ("setup", "fleet.groups.0.count", 0, "count"),
    ("setup", "fleet.groups.0.count", 1001, "count"),
    ("setup", "robot_types.0.laser.beams", 0, "beams"),
    ("setup", "robot_types.0.laser.field_of_view_deg", 400, "field_of_view_deg"),
    ("setup", "robot_types.0.laser.max_range_m", 0, "max_range_m"),
    ("setup", "robot_types.0.laser.min_range_m", 50, "min_range_m"),
    ("setup", "robot_types.0.laser.rate_hz", -1, "rate_hz"),
    ("setup", "robot_types.0.locomotion.footprint_radius_m", -0.1, "footprint_radius_m"),
    ("setup", "robot_types.0.computing.cpus", 0, "cpus"),
    ("setup", "robot_types.0.computing.ram_gb", 0, "ram_gb"),
    ("setup", "robot_types.0.odometry_noise.position_std_m", -1, "position_std_m"),
    ("setup", "fleet.communication.range_m", 0, "range_m"),
    ("setup", "environment.extent.x_max_m", -10, "extent"),
    ("setup", "protocol.timeout_s", 0, "timeout_s"),
    ("setup", "protocol.runs", 0, "runs"),
    ("setup", "protocol.runs", 10_001, "runs"),
    ("setup", "protocol.target_explored_fraction", 1.5, "target_explored_fraction"),
    ("setup", "protocol.scoring_resolution_m", 0, "scoring_resolution_m"),
    ("setup", "protocol.scoring_resolution_m", 1e-9, "scoring_resolution_m"),
    ("setup", "environment.extent.x_max_m", 2e6, "scoring_resolution_m"),
    ("setup", "robot_types.0.locomotion.footprint_radius_m", 2500, "footprint_radius_m"),
    ("sweep", "axes.1.range.step", 0, "step"),
    ("sweep", "axes.1.range.stop", 0, "stop"),
    ("sweep", "axes.1.range.stop", 1e9, "range"),
    ("sweep", "base.robot_types.0.laser.max_range_m", -30, "max_range_m"),
    ("sweep", "base.environment.extent.x_max_m", 2e6, "scoring_resolution_m"),
    ("geometry", "extent.x_max_m", -100, "extent"),
    ("geometry", "obstacles.0.polygon.0.0", 1e6, "obstacles.0"),
    ("bundle", "entries.0.claimed.collisions.version", 0, "version"),
    ("bundle", "files.0.size_bytes", -1, "size_bytes"),
]


@dataclass(frozen=True)
class Mutant:
    """One broken document: its id, the text (or bytes) to write, and what an error line
    must name (None: the document as a whole)."""

    id: str
    kind: str
    path: str
    fmt: str
    content: str | bytes
    field: str | None


# --------------------------------------------------------------------------- writing


class _Dup(dict[str, Any]):
    """A mapping that is written with ``key`` twice (its value, then the value again)."""

    key: str


def _repr_dup(dumper: yaml.SafeDumper, data: _Dup) -> yaml.Node:
    pairs = list(data.items())
    index = next(i for i, (k, _) in enumerate(pairs) if k == data.key)
    pairs.insert(index + 1, pairs[index])
    return dumper.represent_mapping("tag:yaml.org,2002:map", pairs)


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(_Dup, _repr_dup)


def _to_yaml(data: Any, flow: bool = False) -> str:
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, default_flow_style=flow, width=1 << 20)


def _to_json(data: Any) -> str:
    if isinstance(data, dict):
        pairs = list(data.items())
        if isinstance(data, _Dup):
            index = next(i for i, (k, _) in enumerate(pairs) if k == data.key)
            pairs.insert(index + 1, pairs[index])
        return "{" + ", ".join(f"{json.dumps(k)}: {_to_json(v)}" for k, v in pairs) + "}"
    if isinstance(data, list):
        return "[" + ", ".join(_to_json(v) for v in data) + "]"
    if isinstance(data, _Raw):
        return data.text
    return json.dumps(data)


class _Raw:
    """A value written as it is (a number too long for ``json.dumps`` to be given)."""

    def __init__(self, text: str) -> None:
        self.text = text


def _yaml_raw(data: Any) -> str:
    """YAML text of ``data`` with :class:`_Raw` values written as they are."""
    marks: dict[str, str] = {}

    def swap(node: Any) -> Any:
        if isinstance(node, dict):
            out = _Dup(node) if isinstance(node, _Dup) else {}
            if isinstance(node, _Dup):
                out.key = node.key
            for k, v in node.items():
                out[k] = swap(v)
            return out
        if isinstance(node, list):
            return [swap(v) for v in node]
        if isinstance(node, _Raw):
            token = f"RAW{len(marks)}TOKEN"
            marks[token] = node.text
            return token
        return node

    text = _to_yaml(swap(data))
    for token, raw in marks.items():
        text = text.replace(token, raw)
    return text


def _write(data: Any, fmt: str) -> str:
    return _to_json(data) if fmt == "json" else _yaml_raw(data)


# --------------------------------------------------------------------------- walking


def _matches(path: tuple[Any, ...], patterns: tuple[str, ...]) -> bool:
    """Whether ``path`` is at or below one of ``patterns``."""
    for pattern in patterns:
        parts = pattern.split(".")
        if len(path) >= len(parts) and all(
            p == "*" or p == str(s) for p, s in zip(parts, path, strict=False)
        ):
            return True
    return False


def _is(path: tuple[Any, ...], patterns: tuple[str, ...]) -> bool:
    """Whether ``path`` is exactly one of ``patterns``."""
    return any(
        len(parts) == len(path)
        and all(p == "*" or p == str(s) for p, s in zip(parts, path, strict=True))
        for parts in (pattern.split(".") for pattern in patterns)
    )


def _nodes(data: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[tuple[Any, ...], Any]]:
    yield path, data
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _nodes(v, (*path, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _nodes(v, (*path, i))


def _set(data: Any, path: tuple[Any, ...], value: Any) -> Any:
    out = copy.deepcopy(data)
    node = out
    for seg in path[:-1]:
        node = node[seg]
    node[path[-1]] = value
    return out


def _at(data: Any, path: tuple[Any, ...]) -> Any:
    for seg in path:
        data = data[seg]
    return data


def _word(path: tuple[Any, ...]) -> str | None:
    """The last key of ``path`` (what an error line must name)."""
    for seg in reversed(path):
        if isinstance(seg, str):
            return seg
    return None


def _dotted(path: tuple[Any, ...]) -> str:
    return ".".join(str(s) for s in path)


def _spread(items: list[Any], most: int) -> list[Any]:
    """At most ``most`` of ``items``, evenly spaced, first and last included."""
    if len(items) <= most:
        return items
    step = (len(items) - 1) / (most - 1)
    return [items[round(i * step)] for i in range(most)]


# --------------------------------------------------------------------------- mutants


def _mutants(kind: str, rel: str, fmt: str, data: Any) -> Iterator[Mutant]:
    free_keys = FREE_KEYS.get(kind, ())
    free_values = (*FREE_VALUES.get(kind, ()), *OVERRIDDEN.get(kind, ()))
    name = rel.rsplit("/", 1)[-1]

    def mutant(tag: str, content: str | bytes, field: str | None) -> Mutant:
        return Mutant(f"{name}:{tag}", kind, rel, fmt, content, field)

    leaves = [
        (p, v)
        for p, v in _nodes(data)
        if p
        and not isinstance(v, dict | list)
        and not _matches(p, free_values)
        # the kind and version are identified before the schema; mutated elsewhere
        and p not in (("kind",), ("spec_version",))
    ]
    mappings = [
        (p, v)
        for p, v in _nodes(data)
        if isinstance(v, dict) and not _is(p, free_keys) and not _matches(p, free_values)
    ]
    numbers = [(p, v) for p, v in leaves if isinstance(v, int | float) and not isinstance(v, bool)]
    # Wrong types: any scalar field refuses a list of numbers; a number refuses a word.
    for p, _ in _spread(leaves, 25):
        yield mutant(f"list@{_dotted(p)}", _write(_set(data, p, [1, 2]), fmt), _word(p))
    for p, _ in _spread(numbers, 15):
        yield mutant(f"word@{_dotted(p)}", _write(_set(data, p, "lots"), fmt), _word(p))
        long = _Raw("7" * 200)
        yield mutant(f"huge@{_dotted(p)}", _write(_set(data, p, long), fmt), _word(p))
        if fmt == "yaml":
            for tag, raw in (("octal", "017"), ("base60", "1:30")):
                yield mutant(f"{tag}@{_dotted(p)}", _write(_set(data, p, _Raw(raw)), fmt), _word(p))
        if kind in STRICT_NUMBERS:
            yield mutant(f"bool@{_dotted(p)}", _write(_set(data, p, True), fmt), _word(p))
            yield mutant(
                f"quoted@{_dotted(p)}", _write(_set(data, p, str(_at(data, p))), fmt), _word(p)
            )
            yield mutant(f"inf@{_dotted(p)}", _write(_set(data, p, _Raw(".inf")), fmt), _word(p))
            yield mutant(f"nan@{_dotted(p)}", _write(_set(data, p, _Raw(".nan")), fmt), _word(p))
    # Unknown and repeated keys.
    for p, m in _spread(mappings, 15):
        grown = _set(data, p, {**m, "zz_unknown": 1}) if p else {**data, "zz_unknown": 1}
        yield mutant(f"unknown@{_dotted(p)}", _write(grown, fmt), "zz_unknown")
        if m:
            key = next(iter(m))
            twice = _Dup(m)
            twice.key = key
            doubled = _set(data, p, twice) if p else twice
            yield mutant(f"dup@{_dotted((*p, key))}", _write(doubled, fmt), key)
    # Out of range, by hand.
    for k, dotted, value, word in OUT_OF_RANGE:
        if k == kind:
            path = tuple(int(s) if s.isdigit() else s for s in dotted.split("."))
            yield mutant(f"range@{dotted}={value}", _write(_set(data, path, value), fmt), word)
    # The kind and its version.
    yield mutant("kind", _write({**data, "kind": "setpu"}, fmt), "kind")
    yield mutant("version", _write({**data, "spec_version": 99}, fmt), "spec_version")
    yield mutant("version-word", _write({**data, "spec_version": "one"}, fmt), "spec_version")
    # Truncated text: cut inside the outer mapping, which then never closes.
    whole = _to_json(data) if fmt == "json" else _to_yaml(data, flow=True)
    for i, cut in enumerate(_spread(list(range(1, len(whole.rstrip()) - 1)), 8)):
        yield mutant(f"truncated{i}", whole[:cut], None)
    # Binary garbage, and text that is not UTF-8 or holds a control character.
    rng = random.Random(f"{kind}:{rel}")
    text = _write(data, fmt)
    middle = len(text) // 2
    yield mutant("garbage", b"\xff\xfe" + rng.randbytes(300), None)
    yield mutant("latin1", text[:middle].encode() + b"\xe9t\xe9" + text[middle:].encode(), None)
    yield mutant("nul", text[:middle] + "\x00" + text[middle:], None)
    yield mutant("empty", "", None)
    yield mutant("scalar", "just words\n", None)
    yield mutant("list", "- 1\n- 2\n" if fmt == "yaml" else "[1, 2]", None)
    yield mutant("deep", "[" * 100_000 + "]" * 100_000, None)


def _all_mutants() -> list[Mutant]:
    out: list[Mutant] = []
    for kind, rel, fmt in DOCUMENTS:
        source = _source(rel)
        text = source.read_text(encoding="utf-8")
        data = json.loads(text) if fmt == "json" else yaml.safe_load(text)
        out.extend(_mutants(kind, rel, fmt, data))
    return out


def _source(rel: str) -> Path:
    if rel.startswith("records/"):
        return RECORDS / rel.removeprefix("records/")
    if rel.startswith("profiles/"):
        return PROFILES / rel.removeprefix("profiles/")
    return CORPUS / rel


MUTANTS = _all_mutants()


# --------------------------------------------------------------------------- checking

_SUMMARY = re.compile(r"^1 file, (\d+) errors?, (\d+) warnings?$")


@pytest.fixture(scope="module")
def world(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("mutants")
    shutil.copytree(CORPUS, root / "w")
    return root / "w"


def _validate(path: Path) -> tuple[int, list[str]]:
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        result.output,
        result.exception,
    )
    return result.exit_code, result.output.splitlines()


def _place(world: Path, rel: str, content: str | bytes, tag: str) -> Path:
    """Write ``content`` beside the original document (relative references still resolve)."""
    where = world / rel
    where.parent.mkdir(parents=True, exist_ok=True)
    target = where.with_name(f"mutant-{tag}{''.join(where.suffixes)}")
    if isinstance(content, bytes):
        target.write_bytes(content)
    else:
        target.write_text(content, encoding="utf-8")
    return target


@pytest.mark.parametrize(("kind", "rel", "fmt"), DOCUMENTS, ids=[d[1] for d in DOCUMENTS])
def test_the_unmutated_documents_are_valid_as_written_here(
    world: Path, kind: str, rel: str, fmt: str
) -> None:
    # The mutants are written by this file's writers; so is this control.
    text = _source(rel).read_text(encoding="utf-8")
    data = json.loads(text) if fmt == "json" else yaml.safe_load(text)
    assert data["kind"] == kind
    for i, content in enumerate(
        [_write(data, fmt), *([_to_yaml(data, flow=True)] * (fmt == "yaml"))]
    ):
        path = _place(world, rel, content, f"control{i}")
        code, out = _validate(path)
        assert code == 0, out
        assert out[-1].startswith("1 file, 0 errors"), out


def test_there_are_hundreds_of_mutants_of_every_kind() -> None:
    kinds = {m.kind for m in MUTANTS}
    assert kinds == {
        "setup",
        "sweep",
        "geometry",
        "adapter_profile",
        "runlog",
        "scorecard",
        "bundle",
    }
    assert len(MUTANTS) >= 600
    assert len({m.id for m in MUTANTS}) == len(MUTANTS)


def test_every_mutant_is_one_line_per_problem_and_exit_1(world: Path) -> None:
    failures: list[str] = []
    for n, m in enumerate(MUTANTS):
        path = _place(world, m.path, m.content, str(n))
        code, out = _validate(path)
        why = _judge(m, path, code, out)
        if why is not None:
            failures.append(f"{m.id}: {why}: {out[:3]}")
        path.unlink()
    assert not failures, "\n".join(failures[:20]) + f"\n({len(failures)} of {len(MUTANTS)})"


def _judge(m: Mutant, path: Path, code: int, out: list[str]) -> str | None:
    """What is wrong with the output of a mutant, or None."""
    if code != 1:
        return f"exit {code}"
    if not out:
        return "no output"
    summary = _SUMMARY.match(out[-1])
    if summary is None:
        return "no summary line"
    problems = out[:-1]
    errors = [line for line in problems if line.startswith(f"error: {path}: ")]
    warnings = [line for line in problems if line.startswith(f"warning: {path}: ")]
    if len(errors) + len(warnings) != len(problems):
        return "a line that is not one problem naming the file"
    if (len(errors), len(warnings)) != (int(summary[1]), int(summary[2])) or not errors:
        return "the summary does not count the lines"
    text = "\n".join(problems)
    if "Traceback" in text or "internal error" in text:
        return "a crash"
    if m.field is not None and not any(m.field in line for line in errors):
        return f"no error names {m.field!r}"
    return None
