"""Property tests: whatever a file holds, loading raises only MrscoreError (never a bug's
exception) and a document that loads is a valid model."""

from __future__ import annotations

import contextlib
import copy
import math
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mrscore.errors import MrscoreError
from mrscore.spec.base import SpecModel
from mrscore.spec.loader import parse_document, parse_text

CORPUS = Path(__file__).parent / "corpus"
SEEDS = {
    "setup": CORPUS / "v1" / "room.setup.yaml",
    "sweep": CORPUS / "v1" / "room.sweep.yaml",
    "v0": CORPUS / "v0" / "paper_maze.yaml",
    "geometry": CORPUS / "v1" / "terrains" / "room.geometry.yaml",
}
DOCS = {name: yaml.safe_load(path.read_text()) for name, path in SEEDS.items()}

junk = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**30), max_value=10**30)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
    | st.sampled_from(["setup", "sweep", "line", "explicit", "geometry", "-1", "1e309", ""]),
    lambda children: (
        st.lists(children, max_size=4)
        | st.dictionaries(st.text(max_size=8) | st.integers(), children, max_size=4)
    ),
    max_leaves=10,
)


def _containers(node: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [path]
    if isinstance(node, dict):
        for key, value in node.items():
            out.extend(_containers(value, (*path, key)))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            out.extend(_containers(value, (*path, i)))
    return out


def _at(doc: Any, path: tuple[Any, ...]) -> Any:
    for seg in path:
        doc = doc[seg]
    return doc


@st.composite
def mutated(draw: st.DrawFn) -> dict[str, Any]:
    doc = copy.deepcopy(DOCS[draw(st.sampled_from(sorted(DOCS)))])
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        paths = _containers(doc)
        path = draw(st.sampled_from(paths))
        if not path:
            doc[draw(st.text(max_size=8))] = draw(junk)
            continue
        parent = _at(doc, path[:-1])
        op = draw(st.sampled_from(["delete", "replace", "insert"]))
        if op == "delete":
            del parent[path[-1]]
        elif op == "replace":
            parent[path[-1]] = draw(junk)
        elif isinstance(parent, dict):
            parent[draw(st.text(max_size=8) | st.integers())] = draw(junk)
        else:
            parent.insert(path[-1], draw(junk))
    return doc


@settings(
    max_examples=150, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(mutated())
def test_parse_document_raises_only_mrscore_errors(doc: dict[str, Any]) -> None:
    try:
        model = parse_document(doc, "mutated.yaml")
    except MrscoreError as exc:
        text = str(exc)
        assert text, "an error must say what is wrong"
        assert all(line.startswith("mutated.yaml") for line in text.splitlines()), text
        return
    assert isinstance(model, SpecModel)
    # A document that loads dumps to JSON-safe data with finite numbers only.
    dumped = model.model_dump(mode="json")
    for value in _leaves(dumped):
        if isinstance(value, float):
            assert math.isfinite(value)


def _leaves(node: Any) -> list[Any]:
    if isinstance(node, dict):
        return [leaf for v in node.values() for leaf in _leaves(v)]
    if isinstance(node, list):
        return [leaf for v in node for leaf in _leaves(v)]
    return [node]


@settings(max_examples=100, derandomize=True, deadline=None)
@given(junk)
def test_any_value_at_top_level_is_refused_cleanly(value: Any) -> None:
    # Anything but MrscoreError escaping fails the test.
    with contextlib.suppress(MrscoreError):
        parse_document(value, "junk.yaml")


@settings(max_examples=200, derandomize=True, deadline=None)
@given(
    st.text(max_size=80)
    | st.builds(
        lambda head, tail: head + tail,
        st.sampled_from(
            ["kind: setup\n", "a: &x [1]\nb: *x\n", "{", "- [", "k: !!python/object x\n"]
        ),
        st.text(max_size=40),
    )
)
def test_any_text_is_read_or_refused_cleanly(text: str) -> None:
    try:
        data = parse_text(text, "t.yaml")
    except MrscoreError as exc:
        assert str(exc).startswith("t.yaml: ")
        assert len(str(exc).splitlines()) == 1
        return
    assert isinstance(data, dict)
    with contextlib.suppress(MrscoreError):
        parse_document(data, "t.yaml")
