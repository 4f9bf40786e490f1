"""The robot type's ``scan_matching`` block and its localisation mode: absent from the dump when
not given (every setup written before it keeps its hash), its defaults when the mode is set
without it, present when given, refused without the mode, and checked like the other fields."""

from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Any

import pytest
import yaml

from mrscore.errors import MrscoreError
from mrscore.setups.registry import default_registry, load_setup
from mrscore.spec.hashing import canonical_json, setup_hash
from mrscore.spec.loader import load_setup as load_setup_file
from mrscore.spec.problems import problems_of
from mrscore.spec.setup import ScanMatching, Setup

CORPUS = Path(__file__).parent / "corpus" / "v1"

#: The hashes of setups before robot types had a scan-matching mode and block, taken on the
#: tree without them (``room`` and ``room-dead-reckoning`` are the corpus's room setup, the
#: second with ``localization: dead_reckoning``).
HASHES_BEFORE_SCAN_MATCHING = {
    "paper2015/maze-n4-v1": "429a645a1e258c4d2785e8845b1c1648ba076d6947d168b659ed28d29c095365",
    "hetero/cross-2scout-2mapper-v1": (
        "c542de1b3e3fde586fe0720d309656c37ed9a78c5cdd8379de099191ccaeb3d7"
    ),
    "fields/d12-n8-v1": "d022a2c4b5e0a1ca97253765eac029859fbbad2e10fe53149f706c4614d1c229",
    "mazes/maze-8x8-s1-n2-v1": "14f3f8a8f395fff74819109ee8b518318e70822ab54fce73fee9938bc2542c86",
}
ROOM_HASHES_BEFORE_SCAN_MATCHING = {
    "perfect": "6318e7b5e303df87d8e6dbf839f7d74353427bb87778a4f61b1d5960a02a1f39",
    "dead_reckoning": "465028527755a0f31a6cc137857f9e5d49bc9d10d2c4c35e148670c17a96e436",
}


@pytest.mark.parametrize("setup_id", sorted(HASHES_BEFORE_SCAN_MATCHING))
def test_reference_setups_keep_their_hash(setup_id: str) -> None:
    assert setup_hash(load_setup(setup_id)) == HASHES_BEFORE_SCAN_MATCHING[setup_id]


def _room(tmp_path: Path, robot: dict[str, Any] | None = None) -> Path:
    """The corpus's room setup with ``robot`` merged into its robot type."""
    shutil.copytree(CORPUS, tmp_path / "w")
    path = tmp_path / "w" / "room.setup.yaml"
    doc = yaml.safe_load(path.read_text())
    if robot is not None:
        doc["robot_types"][0].update(robot)
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize("localization", sorted(ROOM_HASHES_BEFORE_SCAN_MATCHING))
def test_a_setup_of_the_older_modes_keeps_its_hash(tmp_path: Path, localization: str) -> None:
    robot = None if localization == "perfect" else {"localization": localization}
    setup = load_setup_file(_room(tmp_path, robot))
    assert setup_hash(setup) == ROOM_HASHES_BEFORE_SCAN_MATCHING[localization]
    assert "scan_matching" not in setup.model_dump(mode="json")["robot_types"][0]


def test_only_the_testbed_family_dumps_a_scan_matching_key() -> None:
    # Every other reference setup keeps the hash it had before the block existed;
    # paper2015-testbed writes its drift out (docs/simulator.md, "The defaults and why").
    db = default_registry()
    testbed = 0
    for setup_id in db.ids():
        if setup_id in db.sweep_ids():
            continue
        setup = db.get(setup_id)
        dumped = setup.model_dump(mode="json")["robot_types"]
        if setup_id.startswith("paper2015-testbed/"):
            testbed += 1
            assert [r["scan_matching"] for r in dumped] == [ScanMatching().model_dump()]
            continue
        for robot in dumped:
            assert "scan_matching" not in robot, setup_id
        assert '"scan_matching":' not in canonical_json(setup), setup_id
    assert testbed == 120


def test_the_mode_without_the_block_uses_the_documented_defaults(tmp_path: Path) -> None:
    setup = load_setup_file(_room(tmp_path, {"localization": "scan_matching"}))
    robot = setup.robot_types[0]
    assert robot.scan_matching is None
    assert robot.scan_matching_model == ScanMatching()
    assert "scan_matching" not in setup.model_dump(mode="json")["robot_types"][0]
    defaults = ScanMatching()
    assert defaults.drift_std_m_per_sqrt_s == 0.0125
    assert defaults.drift_std_rad_per_sqrt_s == 0.004375
    assert defaults.correction_time_s == 32.0
    # docs/simulator.md: a stationary error of 5 cm per axis and about a degree of heading.
    assert defaults.position_std_m == pytest.approx(0.05)
    assert math.degrees(defaults.heading_std_rad) == pytest.approx(1.0, abs=0.01)


def test_the_block_is_dumped_and_hashed_when_given(tmp_path: Path) -> None:
    mode = load_setup_file(_room(tmp_path / "a", {"localization": "scan_matching"}))
    block = {"drift_std_m_per_sqrt_s": 0.02, "correction_time_s": 8.0}
    given = load_setup_file(
        _room(tmp_path / "b", {"localization": "scan_matching", "scan_matching": block})
    )
    sm = given.robot_types[0].scan_matching
    assert sm == ScanMatching(drift_std_m_per_sqrt_s=0.02, correction_time_s=8.0)
    assert given.robot_types[0].scan_matching_model is sm
    assert sm is not None and sm.position_std_m == pytest.approx(0.04)
    dumped = given.model_dump(mode="json")["robot_types"][0]["scan_matching"]
    assert dumped == {
        "drift_std_m_per_sqrt_s": 0.02,
        "drift_std_rad_per_sqrt_s": 0.004375,
        "correction_time_s": 8.0,
    }
    assert Setup.model_validate(given.model_dump(mode="json")) == given.with_base_dir(None)
    assert setup_hash(given) != setup_hash(mode)
    plain = load_setup_file(_room(tmp_path / "c"))
    assert setup_hash(mode) != setup_hash(plain)
    assert plain.robot_types[0].scan_matching_model is None


def _problems(tmp_path: Path, robot: dict[str, Any]) -> list[str]:
    path = _room(tmp_path, robot)
    with pytest.raises(MrscoreError) as info:
        load_setup_file(path)
    return [p.line() for p in problems_of(info.value, str(path))]


@pytest.mark.parametrize(
    ("block", "field", "words"),
    [
        ({"drift_std_m_per_sqrt_s": -0.1}, "drift_std_m_per_sqrt_s = -0.1", "at least 0 m/√s"),
        ({"drift_std_rad_per_sqrt_s": -1e-3}, "drift_std_rad_per_sqrt_s = -0.001", "rad/√s"),
        ({"drift_std_m_per_sqrt_s": "0.05"}, "drift_std_m_per_sqrt_s = '0.05'", "a number"),
        ({"correction_time_s": 0.0}, "correction_time_s = 0.0", "above 0 seconds"),
        ({"correction_time_s": -5}, "correction_time_s = -5", "greater than 0"),
        ({"correction_time_s": math.inf}, "correction_time_s = inf", "finite"),
        ({"correction_tim_s": 2.0}, "correction_tim_s = 2.0", "did you mean 'correction_"),
    ],
)
def test_bad_scan_matching_values_are_one_line_problems_naming_the_field(
    tmp_path: Path, block: dict[str, Any], field: str, words: str
) -> None:
    lines = _problems(tmp_path, {"localization": "scan_matching", "scan_matching": block})
    assert len(lines) == 1, lines
    assert f"robot_types.0.scan_matching.{field}: " in lines[0]
    assert words in lines[0]
    assert "\n" not in lines[0]


@pytest.mark.parametrize("localization", ["perfect", "dead_reckoning", None])
def test_the_block_without_its_mode_is_one_line_naming_it(
    tmp_path: Path, localization: str | None
) -> None:
    robot: dict[str, Any] = {"scan_matching": {"correction_time_s": 2.0}}
    if localization is not None:
        robot["localization"] = localization
    lines = _problems(tmp_path, robot)
    assert len(lines) == 1, lines
    shown = localization or "perfect"
    assert "robot_types.0.scan_matching: used only with localization: scan_matching, " in lines[0]
    assert f"localization is {shown!r}; set localization: scan_matching" in lines[0]


def test_an_unknown_mode_names_the_three_modes(tmp_path: Path) -> None:
    lines = _problems(tmp_path, {"localization": "slam"})
    assert len(lines) == 1, lines
    assert "robot_types.0.localization = 'slam': " in lines[0]
    for mode in ("perfect", "dead_reckoning", "scan_matching"):
        assert mode in lines[0]
