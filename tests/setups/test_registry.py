"""The reference setup database: discovery, ids, version history, misses, and every entry."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import pytest
import yaml

from mrscore.errors import RegistryError, SpecError
from mrscore.setups.registry import SetupDatabase, default_registry, split_version
from mrscore.spec.setup import Setup
from mrscore.validate import validate_setup

CORPUS = Path(__file__).parents[1] / "spec" / "corpus" / "v1"


def _room(**changes: Any) -> dict[str, Any]:
    data = yaml.safe_load((CORPUS / "room.setup.yaml").read_text())
    data.update(changes)
    return data


@pytest.fixture
def root(tmp_path: Path) -> Path:
    """A database: the room sweep (6 setups), one setup in two versions, and a map YAML."""
    db = tmp_path / "db"
    shutil.copytree(CORPUS, db / "test")
    (db / "test" / "room.setup.yaml").unlink()
    lab = db / "lab"
    lab.mkdir()
    shutil.copytree(CORPUS / "terrains", lab / "terrains")
    for version in (1, 2):
        data = _room(id=f"lab/office-v{version}", title=f"Office v{version}")
        (lab / f"office-v{version}.yaml").write_text(yaml.safe_dump(data))
    (lab / "map.yaml").write_text("image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    return db


def test_ids_sweeps_and_get(root: Path) -> None:
    reg = SetupDatabase(root)
    assert reg.ids() == [
        "lab/office-v1",
        "lab/office-v2",
        "test/hall-n1-v1",
        "test/hall-n2-v1",
        "test/hall-n3-v1",
        "test/room-n1-v1",
        "test/room-n2-v1",
        "test/room-n3-v1",
    ]
    assert reg.sweep_ids() == ["test/room-sweep-v1"]
    assert [s.id for s in reg.sweeps()] == ["test/room-sweep-v1"]
    setup = reg.get("test/hall-n2-v1")
    assert setup.fleet.size == 2 and setup.labels == {"terrain": "hall", "n": "2"}
    assert setup.base_dir == (root / "test").resolve()
    assert reg.load_errors == []
    assert reg.file_of("lab/office-v1") == root / "lab" / "office-v1.yaml"


def test_entries_mark_old_versions_deprecated(root: Path) -> None:
    entries = {e.id: e for e in SetupDatabase(root).entries()}
    assert entries["lab/office-v1"].deprecated
    assert entries["lab/office-v1"].superseded_by == "lab/office-v2"
    assert not entries["lab/office-v2"].deprecated
    sweep = entries["test/room-sweep-v1"]
    assert (sweep.kind, sweep.fleet_size, sweep.terrain) == ("sweep", None, "room, hall")
    hall = entries["test/hall-n3-v1"]
    assert (hall.kind, hall.family, hall.fleet_size, hall.terrain) == ("setup", "test", 3, "hall")
    assert entries["lab/office-v1"].terrain == "room"
    # The old version still loads, so old results stay reproducible.
    assert SetupDatabase(root).get("lab/office-v1").title == "Office v1"


def test_resolve_by_id_sweep_id_and_path(root: Path) -> None:
    reg = SetupDatabase(root)
    one = reg.resolve("lab/office-v2")
    assert isinstance(one, Setup) and one.id == "lab/office-v2"
    many = reg.resolve("test/room-sweep-v1")
    assert isinstance(many, list) and len(many) == 6
    from_file = reg.resolve(str(root / "test" / "room.sweep.yaml"))
    assert isinstance(from_file, list) and [s.id for s in from_file] == [s.id for s in many]
    assert isinstance(reg.resolve(str(root / "lab" / "office-v1.yaml")), Setup)
    with pytest.raises(RegistryError, match=r"nope\.yaml: no such file; check the path"):
        reg.resolve(str(root / "nope.yaml"))
    with pytest.raises(SpecError, match=r"map\.yaml: kind: missing"):
        reg.resolve(str(root / "lab" / "map.yaml"))


def test_a_miss_suggests_the_closest_ids(root: Path) -> None:
    with pytest.raises(
        RegistryError,
        match=r"^id = 'test/hal-n2-v1': is not in the reference database; did you mean "
        r"'test/hall-n2-v1'",
    ):
        SetupDatabase(root).get("test/hal-n2-v1")
    with pytest.raises(
        RegistryError, match=r"'zzz/qqq-v1': .*; list the ids with: mrscore setups list"
    ):
        SetupDatabase(root).get("zzz/qqq-v1")


def test_version_hints(root: Path) -> None:
    reg = SetupDatabase(root)
    with pytest.raises(
        RegistryError,
        match=r"id = 'lab/office-v3': does not exist; the newest version is lab/office-v2; use "
        r"lab/office-v2 \(all versions: lab/office-v1, lab/office-v2\)",
    ):
        reg.get("lab/office-v3")
    with pytest.raises(
        RegistryError,
        match=r"id = 'test/hall-n1-v7': does not exist; the newest version is test/hall-n1-v1",
    ):
        reg.get("test/hall-n1-v7")
    with pytest.raises(
        RegistryError,
        match=r"id = 'lab/office': has no version; add one: lab/office-v1, lab/office-v2",
    ):
        reg.get("lab/office")
    (root / "lab" / "office-v1.yaml").unlink()
    with pytest.raises(
        RegistryError,
        match=r"id = 'lab/office-v1': is not in the reference database; it has been replaced by "
        r"lab/office-v2; use lab/office-v2",
    ):
        SetupDatabase(root).get("lab/office-v1")
    # Versions start at 1: a v0 was never replaced by anything.
    with pytest.raises(
        RegistryError,
        match=r"id = 'lab/office-v0': does not exist; the newest version is lab/office-v2",
    ):
        SetupDatabase(root).get("lab/office-v0")
    assert split_version("a/b-c-v12") == ("a/b-c", 12)
    assert split_version("a/b") == ("a/b", None)


def test_asking_a_sweep_id_for_one_setup(root: Path) -> None:
    reg = SetupDatabase(root)
    with pytest.raises(
        RegistryError, match=r"'test/room-sweep-v1': is a sweep of 6 setups, not one setup"
    ):
        reg.get("test/room-sweep-v1")
    with pytest.raises(RegistryError, match=r"'lab/office-v1': is not in the reference database"):
        reg.sweep("lab/office-v1")


def test_broken_and_duplicate_files_are_reported_without_hiding_the_rest(root: Path) -> None:
    (root / "lab" / "broken.yaml").write_text("kind: setup\nspec_version: 1\nid: lab/broken-v1\n")
    (root / "lab" / "dup.yaml").write_text(yaml.safe_dump(_room(id="lab/office-v2")))
    reg = SetupDatabase(root)
    errors = reg.load_errors
    assert len(errors) == 2
    assert any("broken.yaml: robot_types: field required" in e for e in errors)
    assert any(
        e.startswith(
            f"{root / 'lab' / 'office-v2.yaml'}: id = 'lab/office-v2': is already defined in "
        )
        for e in errors
    )
    assert "lab/office-v1" in reg.ids()
    with pytest.raises(
        RegistryError, match=r"\(2 reference file\(s\) failed to load; run mrscore validate\)"
    ):
        reg.get("lab/broken-v1")


def test_empty_or_missing_root(tmp_path: Path) -> None:
    assert SetupDatabase(tmp_path / "none").ids() == []
    assert SetupDatabase(tmp_path).entries() == []


def test_the_shipped_database_loads_without_errors() -> None:
    assert default_registry() is default_registry()
    assert default_registry().load_errors == []


@pytest.mark.parametrize("setup_id", default_registry().ids())
def test_every_reference_setup_loads_and_validates(setup_id: str) -> None:
    setup = default_registry().get(setup_id)
    assert setup.id == setup_id
    errors = [p.line() for p in validate_setup(setup, setup_id) if p.severity == "error"]
    assert errors == []


def test_every_database_setup_names_its_terrain_portably(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from mrscore.resources import data_dir
    from mrscore.setups.registry import portable_setup
    from mrscore.spec.hashing import ground_truth_files

    database = data_dir("reference_setups").resolve()
    registry = default_registry()
    monkeypatch.chdir(tmp_path)  # nowhere near the database
    for setup_id in registry.ids():
        setup = registry.get(setup_id)
        portable = portable_setup(setup).with_base_dir(None)
        ref = portable.environment.ground_truth.model_dump()
        name = ref.get("file") or ref["yaml"]
        assert name.startswith("mrscore:"), (setup_id, name)
        original = ground_truth_files(setup)
        found = ground_truth_files(portable)
        assert sorted(found) == sorted(original)
        for role, path in found.items():
            assert path.resolve() == original[role].resolve()
            assert path.resolve().is_relative_to(database)


def test_a_setup_looked_up_alone_is_the_one_the_whole_database_builds() -> None:
    """get() builds one setup of a sweep without expanding the database; the shipped database's
    every id must come out equal to its setup in the full expansion, content hash included."""
    from mrscore.spec.hashing import setup_hash

    whole, one_by_one = SetupDatabase(), SetupDatabase()
    ids = whole.ids()
    assert len(ids) > 200
    for setup_id in ids:
        alone = one_by_one.get(setup_id)  # built alone: this database never expands a sweep
        built = whole.get(setup_id)
        assert alone == built, setup_id
        assert setup_hash(alone) == setup_hash(built), setup_id


def test_one_sweep_with_a_bad_setup_does_not_stop_looking_up_the_others(root: Path) -> None:
    sweep = yaml.safe_load((CORPUS / "room.sweep.yaml").read_text())
    sweep["id"] = "lab/big-sweep-v1"
    sweep["id_template"] = "lab/big-n{n}-v1"
    sweep["axes"] = [{"name": "n", "path": "protocol.timeout_s", "values": {"1": 600, "2": -5}}]
    (root / "lab" / "big.yaml").write_text(yaml.safe_dump(sweep))
    reg = SetupDatabase(root)
    assert reg.get("test/room-n2-v1").fleet.size == 2
    assert reg.get("lab/big-n1-v1").protocol.timeout_s == 600
    with pytest.raises(SpecError, match=r"big\.yaml: axes\.0\.values\.2.*lab/big-n2-v1"):
        reg.get("lab/big-n2-v1")
    assert reg.sweep_ids() == ["lab/big-sweep-v1", "test/room-sweep-v1"]
    # The whole database expands every sweep: the bad one gives its error and none of its ids.
    assert [e for e in reg.load_errors if "big.yaml" in e] != []
    assert not any(i.startswith("lab/big-n") for i in reg.ids())
