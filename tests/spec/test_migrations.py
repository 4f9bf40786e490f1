"""Migration: every file of the v0 corpus migrates to a valid v1 setup, step by step."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml

from mrscore.spec.loader import load_setup, parse_document
from mrscore.spec.migrations import MIGRATIONS, migrate, oldest_version
from mrscore.spec.problems import DocumentError
from mrscore.spec.setup import Setup

CORPUS = Path(__file__).parent / "corpus"
V0_FILES = sorted((CORPUS / "v0").glob("*.yaml"))


def v0(name: str) -> dict[str, Any]:
    data = yaml.safe_load((CORPUS / "v0" / name).read_text())
    assert isinstance(data, dict)
    return data


def test_the_corpus_is_not_empty() -> None:
    assert len(V0_FILES) >= 3


@pytest.mark.parametrize("path", V0_FILES, ids=lambda p: p.name)
def test_every_v0_file_migrates_to_a_valid_v1_setup(path: Path) -> None:
    setup = load_setup(path)
    assert isinstance(setup, Setup)
    assert setup.spec_version == 1
    assert setup.base_dir == path.parent.resolve()


@pytest.mark.parametrize(
    "path", sorted((CORPUS / "v0_expected").glob("*.yaml")), ids=lambda p: p.name
)
def test_v0_file_migrates_to_its_hand_written_v1_twin(path: Path) -> None:
    expected = load_setup(path)
    migrated = load_setup(CORPUS / "v0" / path.name)
    assert migrated.model_dump() == expected.model_dump()


def test_v0_defaults() -> None:
    setup = load_setup(CORPUS / "v0" / "minimal.yaml")
    assert setup.fleet.communication.model == "unlimited"
    assert setup.environment.extent.x_min_m == -5.0
    assert setup.fleet.start.kind == "line"
    assert setup.start_poses()[0].y_m == 0.0
    assert setup.protocol.timeout_s == 2000.0


def test_migration_is_pure() -> None:
    data = v0("paper_maze.yaml")
    before = copy.deepcopy(data)
    out = migrate("setup", data, 0, 1)
    assert data == before
    assert out["kind"] == "setup" and out["spec_version"] == 1
    assert oldest_version("setup", 1) == 0
    assert oldest_version("sweep", 1) == 1
    assert set(MIGRATIONS) == {"setup"}


def test_unknown_v0_key_is_carried_and_reported_not_dropped() -> None:
    data = v0("paper_maze.yaml")
    data["robot"]["max_sped"] = data["robot"].pop("max_speed")
    with pytest.raises(DocumentError) as info:
        parse_document(data, "old.yaml")
    lines = str(info.value).splitlines()
    assert (
        "old.yaml: robot_types.0.max_sped = 1.2: unknown field (after migrating from version 0); "
        "remove it; known fields here: computing, laser, localization, locomotion, model_name, "
        "name, navigation, odometry_noise, scan_matching"
    ) in lines
    assert any("locomotion.max_linear_speed_m_s: field required" in line for line in lines)


def test_malformed_v0_names_the_v0_field() -> None:
    data = v0("paper_maze.yaml")
    data["robot"] = "pioneer"
    with pytest.raises(
        DocumentError,
        match=r"^old\.yaml: robot = 'pioneer': must be a mapping \(while migrating setup v0 to "
        r"v1\); write key: value pairs$",
    ):
        parse_document(data, "old.yaml")
    data = v0("paper_maze.yaml")
    data["start"] = {"poses": [[1, 2, 3, 4]]}
    with pytest.raises(DocumentError, match=r"start\.poses\.0 = \[1, 2, 3, 4\]: a v0 pose is"):
        parse_document(data, "old.yaml")
    data = v0("paper_maze.yaml")
    data["terrain"]["extent"] = [0, 0, 1]
    with pytest.raises(DocumentError, match=r"terrain\.extent = \[0, 0, 1\]: must be \[x_min"):
        parse_document(data, "old.yaml")


def test_v0_is_recognised_by_version_zero_only() -> None:
    data = v0("minimal.yaml")
    del data["version"]
    with pytest.raises(DocumentError, match=r"kind: missing"):
        parse_document(data, "old.yaml")
