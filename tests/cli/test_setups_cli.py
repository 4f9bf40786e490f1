"""``mrscore setups``: list, show, describe, export-map and import, on a small database."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import mrscore.cli.setups as setups_cli
from mrscore.adapters.ground_truth import load_ground_truth
from mrscore.adapters.map_server import read_map
from mrscore.cli.app import app
from mrscore.errors import MrscoreError
from mrscore.setups.registry import SetupDatabase
from mrscore.spec.hashing import setup_hash
from mrscore.spec.loader import load_setup, parse_document
from mrscore.validate import validate_paths

CORPUS = Path(__file__).parents[1] / "spec" / "corpus" / "v1"
runner = CliRunner()


@pytest.fixture
def registry(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> SetupDatabase:
    db = tmp_path / "db"
    shutil.copytree(CORPUS, db / "test")
    (db / "test" / "room.setup.yaml").unlink()
    for version in (1, 2):
        office = yaml.safe_load((CORPUS / "room.setup.yaml").read_text())
        office["id"] = f"test/office-v{version}"
        (db / "test" / f"office-v{version}.yaml").write_text(yaml.safe_dump(office))
    reg = SetupDatabase(db)
    assert reg.load_errors == []
    monkeypatch.setattr(setups_cli, "default_registry", lambda: reg)
    return reg


def test_list_json_has_every_entry(registry: SetupDatabase) -> None:
    result = runner.invoke(app, ["setups", "list", "--json"])
    assert result.exit_code == 0, result.output
    rows = {r["id"]: r for r in json.loads(result.output)}
    assert len(rows) == 9
    assert rows["test/hall-n3-v1"] == {
        "id": "test/hall-n3-v1",
        "kind": "setup",
        "title": "Rooms (terrain=hall, n=3)",
        "family": "test",
        "fleet_size": 3,
        "terrain": "hall",
        "deprecated": False,
        "superseded_by": None,
    }
    assert rows["test/office-v1"]["superseded_by"] == "test/office-v2"
    assert rows["test/office-v1"]["deprecated"] is True
    assert rows["test/room-sweep-v1"]["kind"] == "sweep"


def test_list_table(registry: SetupDatabase) -> None:
    # A wide terminal, so that no cell wraps (the table fits COLUMNS; 80 wraps this row).
    result = runner.invoke(app, ["setups", "list"], env={"COLUMNS": "200"})
    assert result.exit_code == 0
    assert "9 reference entries" in result.output
    (old_row,) = [line for line in result.output.splitlines() if "test/office-v1" in line]
    assert "deprecated: use test/office-v2" in old_row
    only = runner.invoke(app, ["setups", "list", "--json", "--family", "none"])
    assert json.loads(only.output) == []


def test_show_prints_the_resolved_setup_and_its_hash(registry: SetupDatabase) -> None:
    result = runner.invoke(app, ["setups", "show", "test/hall-n2-v1"])
    assert result.exit_code == 0, result.output
    first, rest = result.output.split("\n", 1)
    setup = registry.get("test/hall-n2-v1")
    assert first == f"# setup_hash: {setup_hash(setup)}"
    shown = parse_document(yaml.safe_load(rest), "shown")
    # the same setup but for its terrain's path: absolute (this database is not the shipped
    # one, so no database reference names it)
    terrain = registry.file_of("test/room-sweep-v1").parent / "terrains/hall.geometry.yaml"
    expected = setup.model_dump()
    expected["environment"]["ground_truth"]["file"] = str(terrain.resolve())
    assert shown.model_dump() == expected
    sweep = runner.invoke(app, ["setups", "show", "test/room-sweep-v1"])
    assert sweep.exit_code == 0 and "id_template: test/{terrain}-n{n}-v1" in sweep.output
    by_path = runner.invoke(app, ["setups", "show", str(CORPUS / "room.setup.yaml")])
    assert by_path.exit_code == 0 and "id: test/room-n2-v1" in by_path.output


def test_describe_table_and_json(registry: SetupDatabase) -> None:
    result = runner.invoke(app, ["setups", "describe", "test/room-n1-v1", "--json"])
    assert result.exit_code == 0, result.output
    values = json.loads(result.output)
    assert values["setup_id"] == "test/room-n1-v1"
    # 10 m x 10 m room, 0.2 m walls, a 2 m x 2 m box: about 92.16 - 4 m² free inside.
    assert 80 < values["free_area_m2"] < 92
    assert 0 < values["obstacle_density"] < 0.2
    table = runner.invoke(app, ["setups", "describe", "test/room-n1-v1"])
    assert table.exit_code == 0 and "explorable_area_m2" in table.output


def test_describe_a_sweep_is_a_one_line_error(registry: SetupDatabase) -> None:
    result = runner.invoke(app, ["setups", "describe", "test/room-sweep-v1"])
    assert result.exit_code != 0
    assert isinstance(result.exception, MrscoreError)
    assert str(result.exception) == (
        "id = 'test/room-sweep-v1': is a sweep of 6 setups; name one of its setups, e.g. "
        "test/room-n1-v1"
    )


def test_export_map_writes_the_ground_truth_grid(registry: SetupDatabase, tmp_path: Path) -> None:
    out = tmp_path / "maps"
    result = runner.invoke(
        app, ["setups", "export-map", "test/room-n1-v1", "--resolution", "0.5", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    yaml_path = out / "test_room-n1-v1.yaml"
    assert result.output == f"wrote {yaml_path}\n"
    grid = read_map(yaml_path)
    expected = load_ground_truth(registry.get("test/room-n1-v1")).grid(0.5)
    assert grid.resolution_m == 0.5
    assert np.array_equal(grid.trinary(), expected.trinary())


def test_export_map_refuses_a_grid_too_large_to_allocate(tmp_path: Path) -> None:
    import subprocess

    out = tmp_path / "maps"
    cmd = ["setups", "export-map", "paper2015/loop-n1-v1", "--resolution", "1e-6", "--out"]
    done = subprocess.run(
        [sys.executable, "-m", "mrscore", *cmd, str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 1
    assert "more than the limit of 100,000,000" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_import_movingai_and_map_server(tmp_path: Path) -> None:
    grid_file = tmp_path / "tiny.map"
    grid_file.write_text("type octile\nheight 4\nwidth 6\nmap\n@@@@@@\n@....@\n@....@\n@@@@@@\n")
    result = runner.invoke(
        app,
        [
            "setups",
            "import",
            "movingai",
            str(grid_file),
            "--id",
            "lab/tiny-v1",
            "--out",
            str(tmp_path / "a"),
        ],
    )
    assert result.exit_code == 0, result.output
    written = Path(result.output.strip().removeprefix("wrote "))
    assert load_setup(written).id == "lab/tiny-v1"
    assert validate_paths([tmp_path / "a"]).ok
    map_yaml = next((tmp_path / "a").glob("*_map.yaml"))
    again = runner.invoke(
        app,
        [
            "setups",
            "import",
            "map-server",
            str(map_yaml),
            "--id",
            "lab/again-v1",
            "--out",
            str(tmp_path / "b"),
        ],
    )
    assert again.exit_code == 0, again.output
    assert load_setup(Path(again.output.strip().removeprefix("wrote "))).id == "lab/again-v1"


def test_import_houseexpo(tmp_path: Path) -> None:
    house = tmp_path / "house.json"
    house.write_text('{"id": "house", "verts": [[0, 0], [0, 3], [4, 3], [4, 6], [10, 6], [10, 0]]}')
    result = runner.invoke(
        app,
        [
            "setups",
            "import",
            "houseexpo",
            str(house),
            "--id",
            "lab/house-v1",
            "--out",
            str(tmp_path / "h"),
        ],
    )
    assert result.exit_code == 0, result.output
    written = Path(result.output.strip().removeprefix("wrote "))
    assert load_setup(written).id == "lab/house-v1"
    assert validate_paths([tmp_path / "h"]).ok


def _shown_text(output: str) -> str:
    return "".join(line + "\n" for line in output.splitlines() if not line.startswith("#"))


def test_a_shown_setup_is_valid_from_another_folder(
    registry: SetupDatabase, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    result = runner.invoke(app, ["setups", "show", "test/hall-n2-v1"])
    assert result.exit_code == 0, result.output
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "mine.yaml").write_text(_shown_text(result.output))
    monkeypatch.chdir(elsewhere)
    report = validate_paths([Path("mine.yaml")])
    assert report.ok, report


def test_a_shown_reference_setup_names_its_terrain_in_the_database(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from mrscore.resources import data_dir
    from mrscore.setups.registry import default_registry

    setup_id = default_registry().ids()[0]
    setup = default_registry().get(setup_id)
    result = runner.invoke(app, ["setups", "show", setup_id])
    assert result.exit_code == 0, result.output
    (tmp_path / "shown.yaml").write_text(_shown_text(result.output))
    monkeypatch.chdir(tmp_path)
    shown = load_setup(Path("shown.yaml"))
    ref = shown.environment.ground_truth.model_dump()["file"]
    assert ref.startswith("mrscore:")
    database_file = data_dir("reference_setups") / ref.removeprefix("mrscore:")
    original = setup.base_dir / setup.environment.ground_truth.model_dump()["file"]
    assert database_file.resolve() == original.resolve()
    assert validate_paths([Path("shown.yaml")]).ok
    assert (
        load_ground_truth(shown).grid(1.0).data.shape
        == load_ground_truth(setup).grid(1.0).data.shape
    )
    # The same setup: a score against the shown file is a score against the reference.
    assert setup_hash(shown) == setup_hash(setup)


def test_copy_writes_an_editable_setup_that_is_the_reference_until_edited(
    registry: SetupDatabase, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import mrscore.cli.score  # noqa: F401  (registers the score verb)

    folder = tmp_path / "variant"
    result = runner.invoke(app, ["setups", "copy", "test/hall-n2-v1", str(folder)])
    assert result.exit_code == 0, result.output
    copied = folder / "hall-n2-v1.yaml"
    assert result.output == f"wrote {copied}\n"
    assert (folder / "terrains" / "hall.geometry.yaml").read_bytes() == (
        CORPUS / "terrains" / "hall.geometry.yaml"
    ).read_bytes()
    reference = registry.get("test/hall-n2-v1")
    # not edited: the same setup, the same hash, wherever it is
    assert setup_hash(load_setup(copied)) == setup_hash(reference)
    assert validate_paths([folder]).ok
    # edited: another setup, still valid, and it scores
    doc = yaml.safe_load(copied.read_text())
    doc["id"] = "mine/hall-n2-v1"
    doc["protocol"]["timeout_s"] = 300.0
    copied.write_text(yaml.safe_dump(doc, sort_keys=False))
    variant = load_setup(copied)
    assert setup_hash(variant) != setup_hash(reference)
    assert validate_paths([folder]).ok
    # its own ground truth as the map, and a robot that drives 1 m along y inside the hall
    exported = runner.invoke(app, ["setups", "export-map", str(copied), "--out", str(tmp_path)])
    assert exported.exit_code == 0, exported.output
    (tmp_path / "robot_0.tum").write_text("0 -4 3 0 0 0 0 1\n1 -4 4 0 0 0 0 1\n")
    monkeypatch.chdir(tmp_path)
    scored = runner.invoke(
        app,
        [
            "score",
            "--setup",
            str(copied),
            "--map",
            "mine_hall-n2-v1.yaml",
            "--trajectory",
            "robot_0.tum",
            "--json",
        ],
    )
    assert scored.exit_code == 0, scored.output
    doc = json.loads(scored.output)
    assert doc["setup_hash"] == setup_hash(variant)
    assert doc["metrics"]["exploration_cost"] == pytest.approx(1.0)
    assert doc["metrics"]["map_quality"] == pytest.approx(1.0)


def test_copy_with_a_new_id_and_never_over_files(registry: SetupDatabase, tmp_path: Path) -> None:
    folder = tmp_path / "variant"
    result = runner.invoke(
        app, ["setups", "copy", "test/room-n1-v1", str(folder), "--id", "lab/room-v3"]
    )
    assert result.exit_code == 0, result.output
    assert load_setup(folder / "room-v3.yaml").id == "lab/room-v3"
    before = {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()}
    again = runner.invoke(
        app, ["setups", "copy", "test/room-n1-v1", str(folder), "--id", "lab/room-v3"]
    )
    assert again.exit_code != 0
    assert isinstance(again.exception, MrscoreError)
    assert "exists already and is never overwritten" in str(again.exception)
    assert {p: p.read_bytes() for p in folder.rglob("*") if p.is_file()} == before
    bad = runner.invoke(
        app, ["setups", "copy", "test/room-n1-v1", str(tmp_path / "x"), "--id", "no"]
    )
    assert isinstance(bad.exception, MrscoreError) and "--id" in str(bad.exception)
    assert not (tmp_path / "x").exists()


def test_export_map_into_a_read_only_folder_is_one_line(tmp_path: Path) -> None:
    # Run as a child that honours mode bits (as root: without the capabilities that override
    # them); see the permission tests of the score command.
    import ctypes
    import os
    import subprocess
    import sys

    import mrscore

    def drop_override() -> None:
        if os.geteuid() == 0:
            libc = ctypes.CDLL(None, use_errno=True)
            for cap in (1, 2):  # CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH
                if libc.prctl(24, cap, 0, 0, 0) != 0:  # PR_CAPBSET_DROP
                    raise OSError(ctypes.get_errno(), "prctl")

    tree = str(Path(mrscore.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([tree, os.environ.get("PYTHONPATH", "")])}
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    probe = subprocess.run(
        [sys.executable, "-c", f"open({str(locked / 'x')!r}, 'w')"],
        preexec_fn=drop_override,
        capture_output=True,
        check=False,
    )
    if probe.returncode == 0:
        pytest.skip("file permissions are not enforced for this user (root that keeps them)")
    setup = CORPUS / "room.setup.yaml"
    done = subprocess.run(
        [sys.executable, "-m", "mrscore", "setups", "export-map", str(setup), "--out", str(locked)],
        preexec_fn=drop_override,
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    assert done.returncode == 1, done.stdout + done.stderr
    assert done.stderr == (
        f"mrscore: error: {locked}: --out: it cannot be written (no write permission, or a "
        "read-only file system); give a folder you may write to\n"
    )
    assert list(locked.iterdir()) == []


def test_write_map_writes_both_files_or_neither(tmp_path: Path) -> None:
    from mrscore.adapters.map_server import write_map
    from mrscore.errors import AdapterError
    from mrscore.maps.grid import OccupancyGrid

    grid = OccupancyGrid(np.zeros((2, 2), np.int8), 1.0)
    (tmp_path / "m.yaml").mkdir()  # the YAML cannot be written: a folder is in its place
    with pytest.raises(AdapterError, match=r"m\.yaml: cannot be written \(Is a directory\)"):
        write_map(grid, tmp_path / "m.yaml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.yaml"]


def test_copy_takes_a_map_server_terrain_and_its_image(tmp_path: Path) -> None:
    from map_setup import write_map_setup

    from mrscore.maps.grid import OccupancyGrid

    room = np.zeros((6, 6), np.int8)
    room[0, :] = room[-1, :] = room[:, 0] = room[:, -1] = 100
    source = tmp_path / "source"
    setup_file = write_map_setup(
        source, "lab/box-v1", OccupancyGrid(room, 1.0), [(2.5, 2.5)], {"scoring_resolution_m": 1}
    )
    folder = tmp_path / "copy"
    result = runner.invoke(app, ["setups", "copy", str(setup_file), str(folder)])
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in folder.iterdir()) == ["box-v1.yaml", "gt.pgm", "gt.yaml"]
    for name in ("gt.pgm", "gt.yaml"):
        assert (folder / name).read_bytes() == (source / name).read_bytes()
    copied = load_setup(folder / "box-v1.yaml")
    assert setup_hash(copied) == setup_hash(load_setup(setup_file))
    # the walls of the room are where they were
    assert np.array_equal(
        load_ground_truth(copied).grid(1.0).trinary(),
        load_ground_truth(load_setup(setup_file)).grid(1.0).trinary(),
    )
    assert validate_paths([folder]).ok


def test_shown_setups_of_every_family_keep_the_references_hash() -> None:
    from mrscore.setups.registry import default_registry, portable_setup

    registry = default_registry()
    first_of_family: dict[str, str] = {}
    for setup_id in registry.ids():
        first_of_family.setdefault(setup_id.split("/")[0], setup_id)
    assert len(first_of_family) >= 5
    for setup_id in first_of_family.values():
        setup = registry.get(setup_id)
        shown = portable_setup(setup)
        ref = shown.environment.ground_truth.model_dump()
        assert str(ref.get("file") or ref.get("yaml")).startswith("mrscore:"), setup_id
        assert setup_hash(shown) == setup_hash(setup), setup_id


def _with_v10(registry: SetupDatabase) -> SetupDatabase:
    office = yaml.safe_load((CORPUS / "room.setup.yaml").read_text())
    office["id"] = "test/office-v10"
    (registry.root / "test" / "office-v10.yaml").write_text(yaml.safe_dump(office))
    return SetupDatabase(registry.root)


def test_list_sorts_numbers_in_ids_by_value(
    registry: SetupDatabase, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(setups_cli, "default_registry", lambda: _with_v10(registry))
    result = runner.invoke(app, ["setups", "list", "--json"])
    assert result.exit_code == 0, result.output
    assert [r["id"] for r in json.loads(result.output)] == [
        "test/hall-n1-v1",
        "test/hall-n2-v1",
        "test/hall-n3-v1",
        "test/office-v1",
        "test/office-v2",
        "test/office-v10",
        "test/room-n1-v1",
        "test/room-n2-v1",
        "test/room-n3-v1",
        "test/room-sweep-v1",
    ]
    table = runner.invoke(app, ["setups", "list"], env={"COLUMNS": "80"})
    # Rows start with the id; folded cells of other columns start further right.
    firsts = [line.split()[0] for line in table.output.splitlines() if line[:2].strip()]
    rows = [first for first in firsts if first.startswith("test/office-v")]
    assert rows == ["test/office-v1", "test/office-v2", "test/office-v10"]


def test_natural_key_orders_digits_by_value() -> None:
    ids = ["a/n10-v1", "a/n2-v10", "a/n2-v2", "b/n1-v1", "a/n1-v1"]
    assert sorted(ids, key=setups_cli.natural_key) == [
        "a/n1-v1",
        "a/n2-v2",
        "a/n2-v10",
        "a/n10-v1",
        "b/n1-v1",
    ]


def _header(output: str) -> list[str]:
    (header,) = [line for line in output.splitlines() if line.split()[:1] == ["id"]]
    return header.split()


def test_list_drops_empty_columns_and_fits_80_columns(
    registry: SetupDatabase, monkeypatch: pytest.MonkeyPatch
) -> None:
    result = runner.invoke(app, ["setups", "list"], env={"COLUMNS": "80"})
    assert result.exit_code == 0, result.output
    assert max(len(line) for line in result.output.splitlines()) <= 80
    # The family is the id's namespace; the status column holds office-v1's replacement.
    assert _header(result.output) == ["id", "kind", "title", "robots", "terrain", "status"]
    assert "test/hall-n3-v1" in result.output  # ids are never folded
    for name in ("office-v1.yaml", "office-v2.yaml"):
        (registry.root / "test" / name).unlink()
    monkeypatch.setattr(setups_cli, "default_registry", lambda: SetupDatabase(registry.root))
    current = runner.invoke(app, ["setups", "list"], env={"COLUMNS": "80"})
    assert _header(current.output) == ["id", "kind", "title", "robots", "terrain"]
