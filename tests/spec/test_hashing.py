"""Canonical JSON and the setup hash: stable, and sensitive to the ground-truth bytes."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from mrscore.errors import GroundTruthError
from mrscore.spec.hashing import canonical_json, ground_truth_files, hashed_dump, setup_hash
from mrscore.spec.loader import load_setup, parse_document
from mrscore.spec.setup import Setup

CORPUS = Path(__file__).parent / "corpus" / "v1"


@pytest.fixture
def room(tmp_path: Path) -> Path:
    shutil.copytree(CORPUS, tmp_path / "room")
    return tmp_path / "room" / "room.setup.yaml"


def test_canonical_json_is_sorted_compact_and_complete(room: Path) -> None:
    setup = load_setup(room)
    text = canonical_json(setup)
    assert " " not in text.replace("Two robots in a room", "").replace("Pioneer 3-DX", "").replace(
        "SICK LMS500", ""
    )
    data = json.loads(text)
    assert list(data) == sorted(data)
    # Defaults are part of it; the folder it was loaded from is not.
    assert data["protocol"]["sampling_rate_hz"] == 5.0
    assert str(room.parent) not in text
    assert '"max_range_m":30.0' in text


def test_hash_is_hex_sha256_and_stable_across_folders(room: Path, tmp_path: Path) -> None:
    digest = setup_hash(load_setup(room))
    assert len(digest) == 64 and int(digest, 16) >= 0
    shutil.copytree(room.parent, tmp_path / "moved")
    assert setup_hash(load_setup(tmp_path / "moved" / "room.setup.yaml")) == digest


def test_hash_changes_when_the_geometry_bytes_change(room: Path) -> None:
    before = setup_hash(load_setup(room))
    geometry = room.parent / "terrains" / "room.geometry.yaml"
    geometry.write_text(geometry.read_text().replace("[-1, -1], [1, -1]", "[-1.5, -1], [1, -1]"))
    assert setup_hash(load_setup(room)) != before
    dump = hashed_dump(load_setup(room))
    assert len(dump["environment"]["ground_truth"]["file_sha256"]) == 64


def test_hash_changes_with_any_field(room: Path) -> None:
    setup = load_setup(room)
    data = setup.model_dump(mode="json")
    data["protocol"]["runs"] = 3
    other = parse_document(data, "x")
    assert isinstance(other, Setup)
    assert setup_hash(other.with_base_dir(setup.base_dir)) != setup_hash(setup)


def test_map_server_ground_truth_hashes_yaml_and_image(tmp_path: Path) -> None:
    maps = tmp_path / "maps"
    maps.mkdir()
    (maps / "office.yaml").write_text(
        "image: office.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    (maps / "office.pgm").write_bytes(b"P5\n2 2\n255\n" + bytes([254, 254, 0, 254]))
    setup = load_setup(Path(__file__).parent / "corpus" / "v0_expected" / "holonomic_poses.yaml")
    setup = setup.with_base_dir(tmp_path)
    files = ground_truth_files(setup)
    assert files == {"yaml": maps / "office.yaml", "image": maps / "office.pgm"}
    before = setup_hash(setup)
    (maps / "office.pgm").write_bytes(b"P5\n2 2\n255\n" + bytes([254, 0, 0, 254]))
    assert setup_hash(setup) != before


def test_missing_ground_truth_file_is_a_one_line_error(tmp_path: Path) -> None:
    setup = load_setup(CORPUS / "room.setup.yaml").with_base_dir(tmp_path)
    with pytest.raises(
        GroundTruthError,
        match=r"^test/room-n2-v1: environment\.ground_truth\.file = "
        r"'terrains/room\.geometry\.yaml': "
        r"cannot read .* \(No such file or directory\); fix the path",
    ):
        setup_hash(setup)


def test_map_yaml_without_image_is_an_error(tmp_path: Path) -> None:
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "office.yaml").write_text("resolution: 0.1\n")
    setup = load_setup(Path(__file__).parent / "corpus" / "v0_expected" / "holonomic_poses.yaml")
    with pytest.raises(
        GroundTruthError, match=r"image: a map_server YAML must name its image file"
    ):
        setup_hash(setup.with_base_dir(tmp_path))
