"""``mrscore setups``: list, show, describe, export-map and import, on a small database."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import mrscore.cli.setups as setups_cli
from mrscore.adapters.map_server import read_map
from mrscore.cli.app import app
from mrscore.errors import MrscoreError
from mrscore.maps.ground_truth import load_ground_truth
from mrscore.setups.registry import Registry
from mrscore.spec.hashing import setup_hash
from mrscore.spec.loader import load_setup, parse_document
from mrscore.validate import validate_paths

CORPUS = Path(__file__).parents[1] / "spec" / "corpus" / "v1"
runner = CliRunner()


@pytest.fixture
def registry(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Registry:
    db = tmp_path / "db"
    shutil.copytree(CORPUS, db / "test")
    (db / "test" / "room.setup.yaml").unlink()
    for version in (1, 2):
        office = yaml.safe_load((CORPUS / "room.setup.yaml").read_text())
        office["id"] = f"test/office-v{version}"
        (db / "test" / f"office-v{version}.yaml").write_text(yaml.safe_dump(office))
    reg = Registry(db)
    assert reg.load_errors == []
    monkeypatch.setattr(setups_cli, "default_registry", lambda: reg)
    return reg


def test_list_json_has_every_entry(registry: Registry) -> None:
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


def test_list_table(registry: Registry) -> None:
    result = runner.invoke(app, ["setups", "list"])
    assert result.exit_code == 0
    assert "9 reference entries" in result.output
    (old_row,) = [line for line in result.output.splitlines() if "test/office-v1" in line]
    assert "deprecated: use test/office-v2" in old_row
    only = runner.invoke(app, ["setups", "list", "--json", "--family", "none"])
    assert json.loads(only.output) == []


def test_show_prints_the_resolved_setup_and_its_hash(registry: Registry) -> None:
    result = runner.invoke(app, ["setups", "show", "test/hall-n2-v1"])
    assert result.exit_code == 0, result.output
    first, rest = result.output.split("\n", 1)
    setup = registry.get("test/hall-n2-v1")
    assert first == f"# setup_hash: {setup_hash(setup)}"
    shown = parse_document(yaml.safe_load(rest), "shown")
    assert shown.model_dump() == setup.model_dump()
    sweep = runner.invoke(app, ["setups", "show", "test/room-sweep-v1"])
    assert sweep.exit_code == 0 and "id_template: test/{terrain}-n{n}-v1" in sweep.output
    by_path = runner.invoke(app, ["setups", "show", str(CORPUS / "room.setup.yaml")])
    assert by_path.exit_code == 0 and "id: test/room-n2-v1" in by_path.output


def test_describe_table_and_json(registry: Registry) -> None:
    result = runner.invoke(app, ["setups", "describe", "test/room-n1-v1", "--json"])
    assert result.exit_code == 0, result.output
    values = json.loads(result.output)
    assert values["setup_id"] == "test/room-n1-v1"
    # 10 m x 10 m room, 0.2 m walls, a 2 m x 2 m box: about 92.16 - 4 m² free inside.
    assert 80 < values["free_area_m2"] < 92
    assert 0 < values["obstacle_density"] < 0.2
    table = runner.invoke(app, ["setups", "describe", "test/room-n1-v1"])
    assert table.exit_code == 0 and "explorable_area_m2" in table.output


def test_describe_a_sweep_is_a_one_line_error(registry: Registry) -> None:
    result = runner.invoke(app, ["setups", "describe", "test/room-sweep-v1"])
    assert result.exit_code != 0
    assert isinstance(result.exception, MrscoreError)
    assert str(result.exception) == (
        "id = 'test/room-sweep-v1': is a sweep of 6 setups; name one of its setups, e.g. "
        "test/room-n1-v1"
    )


def test_export_map_writes_the_ground_truth_grid(registry: Registry, tmp_path: Path) -> None:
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
        ["setups", "import", "houseexpo", str(house), "--id", "lab/house-v1", "--out",
         str(tmp_path / "h")],
    )
    assert result.exit_code == 0, result.output
    written = Path(result.output.strip().removeprefix("wrote "))
    assert load_setup(written).id == "lab/house-v1"
    assert validate_paths([tmp_path / "h"]).ok
