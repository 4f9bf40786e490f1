"""Sweeps: expansion order, ids, labels, titles, base_dir, hash stability and errors."""

from __future__ import annotations

import copy
import shutil
from pathlib import Path
from typing import Any

import pytest
import yaml

from mrscore.spec.hashing import setup_hash
from mrscore.spec.loader import load_sweep, parse_document
from mrscore.spec.problems import DocumentError
from mrscore.spec.sweep import Sweep, deep_merge, expand, set_path

CORPUS = Path(__file__).parent / "corpus" / "v1"
SWEEP = CORPUS / "room.sweep.yaml"


def sweep_dict() -> dict[str, Any]:
    data = yaml.safe_load(SWEEP.read_text())
    assert isinstance(data, dict)
    return data


def parse(data: dict[str, Any]) -> Sweep:
    model = parse_document(data, "sweep.yaml")
    assert isinstance(model, Sweep)
    return model


def test_expansion_is_the_ordered_product_with_ids_and_labels() -> None:
    sweep = load_sweep(SWEEP)
    setups = expand(sweep)
    assert sweep.size == 6
    assert [s.id for s in setups] == [
        "test/room-n1-v1",
        "test/room-n2-v1",
        "test/room-n3-v1",
        "test/hall-n1-v1",
        "test/hall-n2-v1",
        "test/hall-n3-v1",
    ]
    assert setups[4].labels == {"terrain": "hall", "n": "2"}
    assert setups[4].fleet.size == 2
    assert setups[4].title == "Rooms (terrain=hall, n=2)"
    assert setups[4].environment.ground_truth.kind == "geometry"
    assert setups[4].environment.ground_truth.file == "terrains/hall.geometry.yaml"  # type: ignore[union-attr]
    assert setups[0].environment.ground_truth.file == "terrains/room.geometry.yaml"  # type: ignore[union-attr]
    assert all(s.base_dir == CORPUS.resolve() for s in setups)
    assert sweep.algorithms is not None and sweep.algorithms.mergers == ("greedy", "probabilistic")


def test_hashes_are_stable_distinct_and_independent_of_the_folder(tmp_path: Path) -> None:
    first = [setup_hash(s) for s in expand(load_sweep(SWEEP))]
    assert first == [setup_hash(s) for s in expand(load_sweep(SWEEP))]
    assert len(set(first)) == len(first)
    shutil.copytree(CORPUS, tmp_path / "elsewhere")
    moved = [setup_hash(s) for s in expand(load_sweep(tmp_path / "elsewhere" / SWEEP.name))]
    assert moved == first


def test_title_template_and_list_and_mapping_values() -> None:
    data = sweep_dict()
    data["title_template"] = "{terrain} with {n} robots, {speed}"
    data["id_template"] = "test/{terrain}-n{n}-{speed}-v1"
    data["axes"][1] = {"name": "n", "path": "fleet.groups.0.count", "values": [2, 4]}
    data["axes"].append(
        {
            "name": "speed",
            "path": "robot_types.0.locomotion.max_linear_speed_m_s",
            "values": {"slow": 0.5, "fast": 1.5},
        }
    )
    setups = expand(parse(data))
    assert [s.id for s in setups][:4] == [
        "test/room-n2-slow-v1",
        "test/room-n2-fast-v1",
        "test/room-n4-slow-v1",
        "test/room-n4-fast-v1",
    ]
    assert setups[1].robot_types[0].locomotion.max_linear_speed_m_s == 1.5
    assert setups[1].title == "room with 2 robots, fast"


def test_float_range_values_are_named_without_rounding_noise() -> None:
    data = sweep_dict()
    data["id_template"] = "test/{terrain}-r{res}-n{n}-v1"
    data["axes"].append(
        {
            "name": "res",
            "path": "protocol.scoring_resolution_m",
            "range": {"start": 0.1, "stop": 0.3, "step": 0.1},
        }
    )
    setups = expand(parse(data))
    assert [s.labels["res"] for s in setups[:3]] == ["0.1", "0.2", "0.3"]
    assert setups[2].protocol.scoring_resolution_m == 0.3


def test_deep_merge_and_set_path() -> None:
    base = {"a": {"b": 1, "c": [1, 2]}, "d": 1}
    merged = deep_merge(base, {"a": {"c": [3]}, "e": 2})
    assert merged == {"a": {"b": 1, "c": [3]}, "d": 1, "e": 2}
    assert base == {"a": {"b": 1, "c": [1, 2]}, "d": 1}
    doc: dict[str, Any] = {"x": [{"y": 1}]}
    set_path(doc, "x.0.y", 5)
    set_path(doc, "new.deep", 1)
    assert doc == {"x": [{"y": 5}], "new": {"deep": 1}}
    with pytest.raises(ValueError, match=r"x\.3: the list has 1 items"):
        set_path(doc, "x.3.y", 1)
    with pytest.raises(ValueError, match=r"new\.deep\.z: the base has a int there"):
        set_path(doc, "new.deep.z", 1)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(id_template="test/{terrain}-v1"), r"does not use axes \['n'\]"),
        (
            lambda d: d.update(id_template="test/{terrain}-{m}-{n}-v1"),
            r"uses \['m'\], which are not axis names",
        ),
        (lambda d: d["axes"][1].update(values=[1]), r"needs exactly one of values or range"),
        (lambda d: d["axes"][1].pop("path"), r"has a range but no path"),
        (lambda d: d["axes"][0].update(values={"room": 3}), r"value 'room' must be a patch"),
        (
            lambda d: d["axes"][0].update(values={"room": {"id": "x"}}),
            r"patches \['id'\]; a patch may only hold",
        ),
        (lambda d: d["base"].update(id="x/y-v1"), r"base holds \['id'\]"),
        (lambda d: d["axes"].append(copy.deepcopy(d["axes"][1])), r"duplicate names"),
        (
            lambda d: d["axes"][1].update(range={"start": 3, "stop": 1}),
            r"range stop 1 is below start 3",
        ),
    ],
)
def test_malformed_sweeps_are_refused(change: Any, message: str) -> None:
    data = sweep_dict()
    change(data)
    with pytest.raises(DocumentError, match=message):
        parse(data)


def test_path_that_does_not_fit_the_base() -> None:
    data = sweep_dict()
    data["axes"][1]["path"] = "fleet.groups.3.count"
    with pytest.raises(
        DocumentError,
        match=r"sweep\.yaml: axes\.1\.path = 'fleet\.groups\.3\.count': does not fit the base for "
        r"n=1: fleet\.groups\.3: the list has 1 items",
    ):
        expand(parse(data), source="sweep.yaml")


def test_colliding_ids_are_refused() -> None:
    data = sweep_dict()
    # "x-a" + "b" and "x" + "a-b" give the same id once substituted.
    data["id_template"] = "test/{terrain}-{n}-v1"
    data["axes"][0]["values"] = {"x-a": {}, "x": {}}
    data["axes"][1] = {"name": "n", "path": "fleet.groups.0.count", "values": {"b": 1, "a-b": 1}}
    with pytest.raises(
        DocumentError,
        match=r"id_template = .*: gives the id 'test/x-a-b-v1' to both \(terrain=x-a, n=b\) and "
        r"\(terrain=x, n=a-b\); use value names that differ",
    ):
        expand(parse(data), source="sweep.yaml")


def test_invalid_concrete_setups_are_reported_once_with_a_count() -> None:
    data = sweep_dict()
    data["axes"][1]["range"] = {"start": 999, "stop": 1001}
    with pytest.raises(DocumentError) as info:
        expand(parse(data), source="sweep.yaml")
    (only,) = info.value.problems
    assert only.line() == (
        "sweep.yaml: axes.1.range = 1001: input should be less than or equal to 1000 "
        "(in expanded setup test/room-n1001-v1 (terrain=room, n=1001) and 1 more); "
        "give a value of at most 1000"
    )


def test_problems_of_concrete_setups_name_where_the_sweep_gives_the_value() -> None:
    data = sweep_dict()
    data["base"]["robot_types"][0]["laser"]["beams"] = 0
    data["axes"][0]["values"]["hall"]["environment"]["ground_truth"]["zz"] = 1
    data["axes"][1] = {"name": "n", "path": "fleet.groups.0.count", "values": [1, True]}
    with pytest.raises(DocumentError) as info:
        expand(parse(data), source="sweep.yaml")
    assert sorted(p.field or "" for p in info.value.problems) == [
        "axes.0.values.hall.environment.ground_truth.zz",
        "axes.1.values.1",
        "base.robot_types.0.laser.beams",
    ]
