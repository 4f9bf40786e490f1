"""``validate_paths``: schema problems, lints for the known traps, folders, RunLogs, bundles."""

from __future__ import annotations

import copy
import json
import shutil
import tempfile
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from mrscore.validate import ValidationReport, nominal_laser, validate_paths

CORPUS = Path(__file__).parents[1] / "spec" / "corpus" / "v1"
ROOM_DOC = yaml.safe_load((CORPUS / "room.setup.yaml").read_text())
SWEEP_DOC = yaml.safe_load((CORPUS / "room.sweep.yaml").read_text())


@pytest.fixture
def world(tmp_path: Path) -> Path:
    shutil.copytree(CORPUS, tmp_path / "w")
    return tmp_path / "w"


def room(**edits: Any) -> dict[str, Any]:
    """The valid room setup with ``edits`` applied at dotted paths."""
    doc = copy.deepcopy(ROOM_DOC)
    for path, value in edits.items():
        node = doc
        *head, last = path.split("__")
        for seg in head:
            node = node[int(seg)] if seg.isdigit() else node[seg]
        node[last] = value
    return doc


def check(
    world: Path, doc: dict[str, Any], name: str = "s.yaml", strict: bool = False
) -> ValidationReport:
    path = world / name
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return validate_paths([path], strict=strict)


def lines(report: ValidationReport) -> list[str]:
    return [f"{p.severity}: {p.line()}" for p in report.problems]


def test_the_valid_corpus_has_no_problems(world: Path) -> None:
    report = validate_paths([world])
    assert report.problems == []
    assert report.ok
    assert report.summary() == "4 files, 0 errors, 0 warnings"


def test_schema_problems_are_errors(world: Path) -> None:
    report = check(world, room(protocol={"runs": 0}))
    assert not report.ok
    assert lines(report) == [
        f"error: {world / 's.yaml'}: protocol.runs = 0: input should be greater than or equal "
        "to 1; "
        "give a value of at least 1"
    ]


def test_more_robots_than_start_poses_is_an_error(world: Path) -> None:
    doc = room()
    doc["fleet"]["start"] = {"kind": "explicit", "poses": [{"x_m": -4, "y_m": 4}]}
    report = check(world, doc)
    assert [p.line() for p in report.errors] == [
        f"{world / 's.yaml'}: fleet.start: 2 robots but only 1 start poses (fleet size 2); "
        "list one "
        "pose per robot, or reduce fleet.groups counts"
    ]
    doc["fleet"]["start"] = {"kind": "line", "first": {"x_m": -4, "y_m": 4}, "max_robots": 1}
    assert "the start line holds at most 1" in check(world, doc).errors[0].message


def test_a_start_inside_a_wall_is_an_error_near_or_outside_are_warnings(world: Path) -> None:
    doc = room()
    doc["fleet"]["groups"][0]["count"] = 3
    doc["fleet"]["start"] = {
        "kind": "explicit",
        "poses": [{"x_m": 0, "y_m": 0}, {"x_m": 9, "y_m": 0}, {"x_m": 1.1, "y_m": 0}],
    }
    report = check(world, doc)
    assert not report.ok
    assert [(p.field, p.message) for p in report.errors] == [
        ("fleet.start[robot_0]", "start pose is inside an obstacle")
    ]
    found = {(p.field, p.message) for p in report.warnings}
    assert found == {
        ("fleet.start[robot_1]", "start pose is outside the terrain extent [-5, 5] x [-5, 5]"),
        (
            "fleet.start[robot_2]",
            "start pose is closer to an obstacle than the robot's radius 0.25 m",
        ),
    }
    strict = check(world, doc, strict=True)
    assert not strict.ok and len(strict.errors) == 3 and strict.warnings == []


@pytest.mark.parametrize(
    ("path", "value", "expected"),
    [
        (
            "robot_types__0__laser__max_range_m",
            3000,
            "it looks like millimetres (3 metres?) or centimetres (30 metres?)",
        ),
        ("robot_types__0__laser__max_range_m", 0.03, "it looks like kilometres (30 metres?)"),
        ("robot_types__0__locomotion__max_linear_speed_m_s", 1200, "it looks like mm/s (1.2 m/s?)"),
        (
            "robot_types__0__locomotion__max_angular_speed_rad_s",
            300,
            "it looks like degrees per second (5.236 rad/s?)",
        ),
        (
            "robot_types__0__locomotion__footprint_radius_m",
            250,
            "it looks like millimetres (0.25 metres?)",
        ),
        (
            "robot_types__0__laser__field_of_view_deg",
            3.14159,
            "a field of view of 3.14159 degrees is tiny; it looks like radians",
        ),
        ("robot_types__0__laser__rate_hz", 5000, "5000 is implausibly large for Hz (above 1000)"),
        ("protocol__scoring_resolution_m", 5, "or centimetres (0.05 metres?)"),
        (
            "protocol__scoring_resolution_m",
            0.002,
            "0.002 is implausibly small for metres (below 0.005)",
        ),
        ("protocol__timeout_s", 5, "it looks like minutes (300 seconds?)"),
        ("protocol__sampling_rate_hz", 2000, "2000 is implausibly large for Hz"),
        ("fleet__communication__range_m", 2e7, "it looks like millimetres"),
        ("fleet__communication__bandwidth_mbit_s", 1e6, "it looks like kbit/s (1000 Mbit/s?)"),
        ("fleet__communication__latency_s", 100, "it looks like milliseconds (0.1 seconds?)"),
        ("environment__obstacle_height_m", 2000, "it looks like millimetres (2 metres?)"),
    ],
)
def test_unit_slips_are_warned_with_the_likely_unit(
    world: Path, path: str, value: float, expected: str
) -> None:
    report = check(world, room(**{path: value}))
    messages = [p.message for p in report.warnings if p.field == path.replace("__", ".")]
    assert any(expected in m for m in messages), lines(report)


def test_terrain_size_in_millimetres(world: Path) -> None:
    doc = room()
    doc["environment"]["extent"] = {"x_min_m": 0, "y_min_m": 0, "x_max_m": 80000, "y_max_m": 10}
    doc["environment"]["ground_truth"] = {"kind": "geometry", "file": "terrains/big.geometry.yaml"}
    (world / "terrains" / "big.geometry.yaml").write_text(
        "kind: geometry\nspec_version: 1\n"
        "extent: {x_min_m: 0, y_min_m: 0, x_max_m: 80000, y_max_m: 10}\n"
    )
    doc["fleet"]["start"] = {"kind": "line", "first": {"x_m": 1, "y_m": 9}}
    report = check(world, doc)
    assert any(
        p.field == "environment.extent" and "terrain width: 80000 is implausibly large" in p.message
        for p in report.warnings
    ), lines(report)


def test_laser_range_above_the_models_nominal_range(world: Path) -> None:
    report = check(world, room(robot_types__0__laser__max_range_m=100))
    assert [p.line() for p in report.warnings] == [
        f"{world / 's.yaml'}: robot_types.0.laser.max_range_m = 100.0: exceeds the nominal maximum "
        "range of the SICK LMS500 (80 m); set max_range_m to at most 80, or correct "
        "laser.model_name"
    ]
    assert nominal_laser("Hokuyo UTM-30LX-EW") == ("Hokuyo UTM-30LX", 30.0)
    assert nominal_laser("hokuyo_urg_04lx") == ("Hokuyo URG-04LX", 5.6)
    assert nominal_laser("Velodyne") is None


def test_a_laser_missing_from_the_range_table_is_reported_unchecked(world: Path) -> None:
    doc = room(robot_types__0__laser__model_name="Velodyne VLP-16")
    report = check(world, doc)
    assert report.ok and report.warnings == []
    assert [p.line() for p in report.problems] == [
        f"{world / 's.yaml'}: robot_types.0.laser.max_range_m = 30.0: not checked: the laser "
        "'Velodyne VLP-16' is not in the table of nominal ranges; compare max_range_m with the "
        "laser's data sheet yourself"
    ]
    assert [p.severity for p in report.problems] == ["info"]
    # --strict has nothing to turn into an error: nothing was found wrong.
    strict = check(world, doc, strict=True)
    assert strict.ok and [p.severity for p in strict.problems] == ["info"]
    # A laser of the table is checked, and an unnamed one is not claimed to be.
    assert check(world, room()).problems == []
    assert check(world, room(robot_types__0__laser__model_name="")).problems == []


def test_missing_ground_truth_files_are_errors(world: Path) -> None:
    report = check(world, room(environment__ground_truth={"kind": "geometry", "file": "nope.yaml"}))
    assert [p.line() for p in report.errors] == [
        f"{world / 's.yaml'}: environment.ground_truth.file = 'nope.yaml': the geometry file "
        "does not "
        "exist; fix the path; it is relative to the setup file's folder"
    ]
    report = check(
        world, room(environment__ground_truth={"kind": "occupancy_map", "yaml": "m.yaml"})
    )
    assert (
        "environment.ground_truth.yaml = 'm.yaml': the map YAML does not exist"
        in report.errors[0].line()
    )


def _map(folder: Path, free_thresh: float, image: str = "m.pgm", write_image: bool = True) -> Path:
    (folder / "m.yaml").write_text(
        f"image: {image}\nresolution: 0.1\norigin: [-5.0, -5.0, 0.0]\nnegate: 0\n"
        f"occupied_thresh: 0.65\nfree_thresh: {free_thresh}\nmode: trinary\n"
    )
    if write_image:
        # 100 x 100 pixels, mostly map_saver's unknown grey 205, a free square round the starts.
        pixels = bytearray([205] * 100 * 100)
        for row in range(0, 40):
            for col in range(0, 40):
                pixels[row * 100 + col] = 254
        (folder / image).write_bytes(b"P5\n100 100\n255\n" + bytes(pixels))
    return folder / "m.yaml"


def test_map_yaml_naming_a_missing_image(world: Path) -> None:
    _map(world, 0.196, image="gone.pgm", write_image=False)
    via_setup = check(
        world, room(environment__ground_truth={"kind": "occupancy_map", "yaml": "m.yaml"})
    )
    assert not via_setup.ok
    assert any("image = 'gone.pgm': names a missing file" in p.line() for p in via_setup.errors), (
        lines(via_setup)
    )
    direct = validate_paths([world / "m.yaml"])
    assert not direct.ok and "names a missing file" in direct.errors[0].message
    # In a folder, a map YAML that a setup there names is linted through it, once.
    in_folder = validate_paths([world])
    assert len(in_folder.errors) == 1, lines(in_folder)
    assert "names a missing file" in in_folder.errors[0].message
    assert str(world / "m.yaml") not in in_folder.files
    # A map no setup names is linted on its own.
    (world / "s.yaml").unlink()
    alone = validate_paths([world])
    assert [p.file for p in alone.errors] == [str(world / "m.yaml")], lines(alone)
    assert "names a missing file" in alone.errors[0].message
    assert str(world / "m.yaml") in alone.files


def test_grey_205_loaded_as_free_is_caught(world: Path) -> None:
    _map(world, 0.25)
    report = check(
        world, room(environment__ground_truth={"kind": "occupancy_map", "yaml": "m.yaml"})
    )
    assert any("grey level 205" in p.message for p in report.problems), lines(report)
    _map(world, 0.196)
    clean = check(
        world, room(environment__ground_truth={"kind": "occupancy_map", "yaml": "m.yaml"})
    )
    assert not any("205" in p.message for p in clean.problems), lines(clean)


def test_sweep_patch_changing_the_laser_is_warned(world: Path) -> None:
    doc = copy.deepcopy(SWEEP_DOC)
    robots = copy.deepcopy(doc["base"]["robot_types"])
    robots[0]["laser"]["max_range_m"] = 8
    doc["axes"][0]["values"]["hall"]["robot_types"] = robots
    report = check(world, doc, "sw.yaml")
    assert [p.line() for p in report.warnings] == [
        f"{world / 'sw.yaml'}: axes.0.values.hall = 8: axis terrain value 'hall' changes "
        "robot_types.0.laser.max_range_m from 30 to 8; make it a separate axis with a path if "
        "intended; otherwise remove robot_types from the patch"
    ]
    doc = copy.deepcopy(SWEEP_DOC)
    doc["id_template"] = "test/{terrain}-n{n}-r{range}-v1"
    doc["axes"].append(
        {"name": "range", "path": "robot_types.0.laser.max_range_m", "values": [10, 20]}
    )
    assert check(world, doc, "sw.yaml").problems == []


def test_sweep_concrete_setups_are_linted_once_per_problem(world: Path) -> None:
    doc = copy.deepcopy(SWEEP_DOC)
    doc["base"]["fleet"]["start"]["first"] = {"x_m": 0, "y_m": 0}
    report = check(world, doc, "sw.yaml")
    inside = [p for p in report.errors if "inside an obstacle" in p.message]
    assert [p.message for p in inside] == [
        "start pose is inside an obstacle (in test/room-n1-v1 and 2 more)"
    ]
    doc["axes"][1]["range"] = {"start": 1, "stop": 1001}
    too_big = check(world, doc, "sw.yaml")
    assert any("input should be less than or equal to 1000" in p.message for p in too_big.errors)


def test_runlog_folder(world: Path) -> None:
    run = world / "runs" / "r0"
    run.mkdir(parents=True)
    (run / "runlog.json").write_text(
        json.dumps(
            {
                "kind": "runlog",
                "spec_version": 1,
                "run_id": "r0",
                "setup_id": "a/b-v1",
                "setup_hash": "ab",
            }
        )
    )
    (run / "trajectories.csv").write_text("not a document\n")
    report = validate_paths([world / "runs"])
    assert report.ok and report.files == [str(run)]
    (run / "runlog.json").write_text(
        json.dumps({"kind": "runlog", "spec_version": 1, "run_id": "r0"})
    )
    bad = validate_paths([run])
    assert [p.line() for p in bad.errors] == [
        f"{run}/runlog.json: setup_id: field required; add setup_id",
        f"{run}/runlog.json: setup_hash: field required; add setup_hash",
    ]
    (run / "runlog.json").write_text(json.dumps({"kind": "scorecard", "spec_version": 1}))
    assert "must be of kind 'runlog'" in validate_paths([run]).errors[0].message


def test_bundle_folder_is_checked_without_tracebacks(world: Path) -> None:
    bundle = world / "bundle"
    bundle.mkdir()
    (bundle / "manifest.json").write_text(json.dumps({"kind": "bundle", "spec_version": 1}))
    report = validate_paths([bundle])
    assert not report.ok
    assert report.files == [str(bundle)]
    assert not any("internal error" in p.message for p in report.problems), lines(report)


def test_missing_paths_and_kindless_documents(world: Path) -> None:
    report = validate_paths([world / "nope"])
    assert [p.line() for p in report.problems] == [
        f"{world / 'nope'}: no such file or directory; check the path"
    ]
    (world / "notes.yaml").write_text("hello: world\n")
    report = validate_paths([world])
    assert [p.field for p in report.errors] == ["kind"]
    assert report.summary() == "5 files, 1 error, 0 warnings"


def test_json_form_of_problems(world: Path) -> None:
    report = check(world, room(protocol={"runs": 0}))
    (item,) = report.to_json()
    assert item == {
        "file": str(world / "s.yaml"),
        "field": "protocol.runs",
        "value": 0,
        "severity": "error",
        "message": "input should be greater than or equal to 1",
        "fix": "give a value of at least 1",
    }


junk = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats()
    | st.text(max_size=6)
    | st.lists(st.integers(), max_size=3)
)
PATHS = [
    ("fleet", "start"),
    ("fleet", "groups", 0, "count"),
    ("environment", "extent"),
    ("environment", "extent", "x_max_m"),
    ("environment", "ground_truth"),
    ("environment", "ground_truth", "file"),
    ("robot_types", 0, "laser", "max_range_m"),
    ("robot_types", 0, "locomotion"),
    ("protocol", "scoring_resolution_m"),
    ("protocol", "seeds"),
    ("fleet", "start", "first", "x_m"),
]


@settings(max_examples=60, derandomize=True, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(PATHS), junk, st.booleans()), min_size=1, max_size=3))
def test_validate_never_crashes(edits: list[tuple[tuple[Any, ...], Any, bool]]) -> None:
    doc = copy.deepcopy(ROOM_DOC)
    for path, value, delete in edits:
        node: Any = doc
        for seg in path[:-1]:
            if not isinstance(node, dict | list):
                break
            try:
                node = node[seg]
            except (KeyError, IndexError, TypeError):
                break
        else:
            if isinstance(node, dict):
                if delete:
                    node.pop(path[-1], None)
                else:
                    node[path[-1]] = value
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "w"
        shutil.copytree(CORPUS, folder)
        (folder / "s.yaml").write_text(yaml.safe_dump(doc))
        report = validate_paths([folder / "s.yaml"])
    assert not any("internal error" in p.message for p in report.problems), lines(report)
    for p in report.problems:
        assert "\n" not in p.line()


def test_ground_truth_mismatches_are_reported(world: Path) -> None:
    doc = room()
    doc["environment"]["events"] = [{"kind": "door", "t_s": 5, "door": "front", "action": "open"}]
    report = check(world, doc)
    assert not report.ok
    assert any(
        "environment.events.0.door = 'front': is not a door obstacle of room.geometry.yaml"
        in p.message
        for p in report.errors
    ), lines(report)
    doc = room()
    doc["environment"]["extent"]["x_max_m"] = 6
    assert any("extent" in p.message for p in check(world, doc).errors)


def test_scorecard_beside_a_runlog_is_validated(world: Path) -> None:
    run = world / "r1"
    run.mkdir()
    meta = {
        "kind": "runlog",
        "spec_version": 1,
        "run_id": "r1",
        "setup_id": "a/b-v1",
        "setup_hash": "ab",
    }
    (run / "runlog.json").write_text(json.dumps(meta))
    (run / "scorecard.json").write_text(json.dumps({"kind": "scorecard", "spec_version": 1}))
    report = validate_paths([run])
    assert not report.ok
    assert all(p.file == f"{run}/scorecard.json" for p in report.errors)


def test_the_shipped_adapter_profiles_are_valid() -> None:
    from mrscore.resources import data_dir

    folder = data_dir("adapters")
    assert len(list(folder.glob("*.yaml"))) >= 5  # the shipped profiles
    report = validate_paths([folder], strict=True)
    assert report.problems == [], lines(report)
    assert len(report.files) == len(list(folder.glob("*.yaml")))
