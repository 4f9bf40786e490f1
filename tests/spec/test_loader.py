"""Loading: read → identify → migrate → validate, and every error a user can cause."""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

from mrscore.errors import MrscoreError, SpecError, SpecVersionError
from mrscore.spec import loader, reading
from mrscore.spec.loader import (
    dump_yaml,
    load_document,
    load_setup,
    load_setup_or_sweep,
    load_sweep,
    parse_document,
)
from mrscore.spec.problems import DocumentError
from mrscore.spec.setup import Setup
from mrscore.spec.sweep import Sweep

CORPUS = Path(__file__).parent / "corpus"
ROOM = CORPUS / "v1" / "room.setup.yaml"


def room_dict() -> dict[str, Any]:
    data = yaml.safe_load(ROOM.read_text())
    assert isinstance(data, dict)
    return data


def write(path: Path, data: dict[str, Any]) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_setup_loads_with_its_folder_as_base_dir() -> None:
    setup = load_setup(ROOM)
    assert setup.id == "test/room-n2-v1"
    assert setup.base_dir == ROOM.parent.resolve()
    assert setup.fleet.size == 2
    assert setup.robot_types[0].laser.max_range_m == 30.0
    assert [p.y_m for p in setup.start_poses()] == [4.0, 2.0]


def test_yaml_round_trip_gives_an_equal_setup(tmp_path: Path) -> None:
    setup = load_setup(ROOM)
    out = tmp_path / "again.yaml"
    out.write_text(dump_yaml(setup))
    # Equal content; private attributes (the folder it came from) differ.
    assert load_setup(out).model_dump() == setup.model_dump()


def test_json_file_loads_the_same_setup(tmp_path: Path) -> None:
    out = tmp_path / "room.json"
    out.write_text(json.dumps(room_dict()))
    assert load_setup(out).model_dump() == load_setup(ROOM).model_dump()


def test_load_document_dispatches_on_kind() -> None:
    assert isinstance(load_document(ROOM), Setup)
    assert isinstance(load_document(CORPUS / "v1" / "room.sweep.yaml"), Sweep)
    geometry = load_document(CORPUS / "v1" / "terrains" / "room.geometry.yaml")
    assert type(geometry).__name__ == "Geometry"
    assert isinstance(load_setup_or_sweep(ROOM), Setup)


def test_load_setup_of_a_sweep_says_the_kind_is_wrong() -> None:
    with pytest.raises(SpecError, match=r"kind = 'sweep': expected a setup; give the path"):
        load_setup(CORPUS / "v1" / "room.sweep.yaml")
    with pytest.raises(SpecError, match=r"expected a sweep"):
        load_sweep(ROOM)


def test_unknown_field_typo_suggests_the_field(tmp_path: Path) -> None:
    data = room_dict()
    laser = data["robot_types"][0]["laser"]
    laser["max_rnge_m"] = laser.pop("max_range_m")
    path = write(tmp_path / "typo.yaml", data)
    with pytest.raises(DocumentError) as info:
        load_setup(path)
    lines = str(info.value).splitlines()
    assert (
        f"{path}: robot_types.0.laser.max_rnge_m = 30: unknown field; did you mean 'max_range_m'?"
        in lines
    )
    assert (
        f"{path}: robot_types.0.laser.max_range_m: field required; add max_range_m (in metres)"
        in lines
    )
    assert {p.field for p in info.value.problems} == {
        "robot_types.0.laser.max_rnge_m",
        "robot_types.0.laser.max_range_m",
    }


def test_unknown_top_level_field_without_close_match_lists_known_fields() -> None:
    data = room_dict()
    data["zzz"] = 1
    with pytest.raises(
        DocumentError, match=r"<doc>: zzz = 1: unknown field; remove it; known fields here: "
    ) as info:
        parse_document(data, "<doc>")
    assert "robot_types" in str(info.value)


def test_wrong_type_names_the_unit() -> None:
    data = room_dict()
    data["protocol"]["timeout_s"] = "lots"
    with pytest.raises(
        DocumentError,
        match=r"^s\.yaml: protocol\.timeout_s = 'lots': must be a number, not a string; "
        r"write a number of seconds without quotes$",
    ):
        parse_document(data, "s.yaml")


def test_negative_speed_is_refused_with_the_bound_and_unit() -> None:
    data = room_dict()
    data["robot_types"][0]["locomotion"]["max_linear_speed_m_s"] = -1.2
    with pytest.raises(
        DocumentError,
        match=r"^s\.yaml: robot_types\.0\.locomotion\.max_linear_speed_m_s = -1\.2: input should "
        r"be greater than 0; give a value above 0 m/s$",
    ):
        parse_document(data, "s.yaml")


def test_model_validator_message_is_kept_and_tags_are_not_in_the_path() -> None:
    data = room_dict()
    data["robot_types"][0]["laser"]["min_range_m"] = 40
    with pytest.raises(
        DocumentError, match=r"s\.yaml: robot_types\.0\.laser: min_range_m = 40\.0 is not below"
    ):
        parse_document(data, "s.yaml")
    data = room_dict()
    del data["fleet"]["start"]["first"]["y_m"]
    # pydantic reports fleet.start.line.first.y_m; "line" is the union tag, not a key.
    with pytest.raises(DocumentError, match=r"s\.yaml: fleet\.start\.first\.y_m: field required"):
        parse_document(data, "s.yaml")


def test_bad_union_tag_lists_the_expected_tags() -> None:
    data = room_dict()
    data["environment"]["ground_truth"]["kind"] = "geomtry"
    with pytest.raises(
        DocumentError,
        match=r"environment\.ground_truth = \{.*\}: input tag 'geomtry'.*; set kind to one of "
        r"'geometry', 'occupancy_map'",
    ):
        parse_document(data, "s.yaml")


def test_bad_id_says_the_id_form() -> None:
    data = room_dict()
    data["id"] = "Room One"
    with pytest.raises(
        DocumentError, match=r"id = 'Room One': .*; use an id of the form namespace/name-vN"
    ):
        parse_document(data, "s.yaml")


def test_newer_version_says_to_upgrade(tmp_path: Path) -> None:
    data = room_dict()
    data["spec_version"] = 2
    path = write(tmp_path / "new.yaml", data)
    with pytest.raises(
        SpecVersionError,
        match=r"spec_version = 2: this setup is in a newer format .*upgrade mrscore",
    ):
        load_setup(path)


def test_version_older_than_any_migration_is_refused() -> None:
    data = room_dict()
    data["spec_version"] = -3
    with pytest.raises(
        SpecVersionError,
        match=r"spec_version = -3: unknown setup version; versions 0 to 1 are known",
    ):
        parse_document(data, "s.yaml")


def test_unknown_kind_lists_the_known_kinds() -> None:
    data = room_dict()
    data["kind"] = "setpu"
    with pytest.raises(
        DocumentError,
        match=r"s\.yaml: kind = 'setpu': unknown kind; did you mean 'setup'\? known kinds: "
        r"adapter_profile, bundle, geometry, runlog, scorecard, setup, sweep",
    ):
        parse_document(data, "s.yaml")


def test_missing_kind_and_missing_version() -> None:
    data = room_dict()
    del data["kind"]
    with pytest.raises(
        DocumentError, match=r"s\.yaml: kind: missing: .*; add kind: one of adapter_profile"
    ):
        parse_document(data, "s.yaml")
    data = room_dict()
    del data["spec_version"]
    with pytest.raises(DocumentError, match=r"spec_version: missing; add spec_version: 1"):
        parse_document(data, "s.yaml")
    data["spec_version"] = "1"
    with pytest.raises(DocumentError, match=r"spec_version = '1': must be an integer"):
        parse_document(data, "s.yaml")


@pytest.fixture
def registered_kind() -> Iterator[Callable[[str, str], None]]:
    added: list[str] = []

    def register(kind: str, target: str) -> None:
        loader.register_kind(kind, target)
        added.append(kind)

    yield register
    for kind in added:
        loader.unregister_kind(kind)


def test_kind_whose_module_is_missing_gives_a_clear_error(
    registered_kind: Callable[[str, str], None],
) -> None:
    registered_kind("widget", "mrscore.no_such_module:Widget")
    assert "widget" in loader.known_kinds()
    with pytest.raises(
        DocumentError,
        match=r"kind = 'widget': documents of kind 'widget' cannot be read \(.*No module named "
        r"'mrscore\.no_such_module'",
    ):
        parse_document({"kind": "widget", "spec_version": 1}, "w.yaml")


def test_a_registered_kind_loads_and_its_newer_versions_are_refused(
    registered_kind: Callable[[str, str], None],
) -> None:
    registered_kind("card", "mrscore.spec.scorecard:ScoreCard")
    with pytest.raises(DocumentError, match=r"c\.yaml: run_id: field required"):
        parse_document({"kind": "card", "spec_version": 1}, "c.yaml")
    with pytest.raises(SpecVersionError, match=r"this card is in a newer format"):
        parse_document({"kind": "card", "spec_version": 2}, "c.yaml")


def test_validate_as_reports_problems_of_a_part() -> None:
    from mrscore.spec.setup import Laser

    with pytest.raises(DocumentError, match=r"^laser: beams = 0: input should be greater than or"):
        loader.validate_as(
            Laser, {"beams": 0, "field_of_view_deg": 90, "max_range_m": 5, "rate_hz": 1}, "laser"
        )
    laser = loader.validate_as(
        Laser, {"beams": 3, "field_of_view_deg": 90, "max_range_m": 5, "rate_hz": 1}, "laser"
    )
    assert laser.beams == 3


def test_bad_yaml_syntax_gives_line_and_column(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("kind: setup\nspec_version: 1\nfleet: {groups: [1, 2}\n")
    with pytest.raises(
        DocumentError, match=rf"^{path}: line 3, column \d+: YAML syntax error: .*; fix the"
    ):
        load_setup(path)


def test_bad_json_syntax(tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text('{"kind": "setup",}')
    with pytest.raises(DocumentError, match=r"line 1, column 18: JSON syntax error"):
        load_document(path)


def test_file_too_large_is_refused_before_parsing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(reading, "MAX_FILE_BYTES", 64)
    path = tmp_path / "big.yaml"
    path.write_text("kind: setup\n" + "# padding\n" * 20)
    with pytest.raises(DocumentError, match=r"file is 212 bytes, more than the limit of 64 bytes"):
        load_setup(path)


def test_alias_bomb_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(reading, "MAX_NODES", 1000)
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 6):
        prev = f"*a{i - 1}"
        lines.append(f"a{i}: &a{i} [{', '.join([prev] * 10)}]")
    path = tmp_path / "bomb.yaml"
    path.write_text("kind: setup\n" + "\n".join(lines) + "\n")
    with pytest.raises(
        DocumentError, match=r"expands to more than 1000 values \(nested YAML aliases\?\)"
    ):
        load_document(path)


def test_missing_file_not_a_mapping_not_utf8(tmp_path: Path) -> None:
    with pytest.raises(DocumentError, match=r"nope\.yaml: cannot read the file \(No such file"):
        load_document(tmp_path / "nope.yaml")
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    with pytest.raises(DocumentError, match=r"the top level is list, not a mapping"):
        load_document(tmp_path / "list.yaml")
    (tmp_path / "empty.yaml").write_text("")
    with pytest.raises(DocumentError, match=r"the top level is empty, not a mapping"):
        load_document(tmp_path / "empty.yaml")
    (tmp_path / "latin.yaml").write_bytes("title: caf\xe9\n".encode("latin-1"))
    with pytest.raises(
        DocumentError, match=r"is not UTF-8 text \(byte 10\); save the file as UTF-8"
    ):
        load_document(tmp_path / "latin.yaml")
    with pytest.raises(DocumentError, match=r"is not a file"):
        load_document(tmp_path)


def test_every_problem_is_one_line_naming_the_file() -> None:
    data = room_dict()
    data["robot_types"][0]["locomotion"]["max_linear_speed_m_s"] = 0
    data["protocol"]["runs"] = 0
    data["fleet"]["groups"][0]["count"] = "two"
    with pytest.raises(DocumentError) as info:
        parse_document(data, "room.yaml")
    problems = info.value.problems
    assert len(problems) == 3
    assert str(info.value).splitlines() == [p.line() for p in problems]
    assert all(line.startswith("room.yaml: ") for line in str(info.value).splitlines())
    assert isinstance(info.value, MrscoreError)


def test_relative_ground_truth_resolves_from_the_file_folder(tmp_path: Path) -> None:
    shutil.copytree(CORPUS / "v1", tmp_path / "v1")
    setup = load_setup(tmp_path / "v1" / "room.setup.yaml")
    assert setup.base_dir == (tmp_path / "v1").resolve()


def test_the_reading_names_are_the_loaders_names() -> None:
    # Reading text is its own module; the loader's names for it are the same objects, so a
    # limit changed in one place is the limit everywhere.
    names = [
        "MAX_FILE_BYTES",
        "MAX_INT_DIGITS",
        "MAX_NESTING",
        "MAX_NODES",
        "parse_text",
        "read_mapping",
    ]
    for name in names:
        assert name in loader.__all__
        assert getattr(loader, name) is getattr(reading, name), name
