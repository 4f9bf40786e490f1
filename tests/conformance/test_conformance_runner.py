"""The conformance runner: how a case becomes a RunLog, and how mismatches are reported."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from mrscore.scoring.conformance import (
    CASE_FILE,
    CaseError,
    ascii_grid,
    build_runlog,
    default_cases_dir,
    find_cases,
    load_case,
    run_case,
)

BASIC = "basic_room_success"


def _copy(tmp_path: Path, name: str = BASIC) -> Path:
    dst = tmp_path / name
    shutil.copytree(default_cases_dir() / name, dst)
    return dst


def _edit(case_dir: Path, change: dict[str, object]) -> None:
    path = case_dir / CASE_FILE
    doc = yaml.safe_load(path.read_text())
    for dotted, value in change.items():
        *head, last = dotted.split(".")
        node = doc
        for k in head:
            node = node[int(k)] if isinstance(node, list) else node[k]
        node[last] = value
    path.write_text(yaml.safe_dump(doc, sort_keys=False))


def test_ascii_grid_puts_the_top_line_at_the_highest_row() -> None:
    grid = ascii_grid("#.\n?.\n", 0.5, [1.0, 2.0, 0.0], "here")
    assert grid.data.tolist() == [[-1, 0], [100, 0]]
    assert grid.resolution_m == 0.5
    assert grid.origin == (1.0, 2.0, 0.0)


def test_ascii_grid_of_no_line_is_a_map_of_zero_cells() -> None:
    assert ascii_grid("", 1.0, [0, 0, 0], "here").data.shape == (0, 0)


@pytest.mark.parametrize(
    ("text", "words"), [("#x\n..\n", "'x'"), ("##\n.\n", "has 1 cells, not 2")]
)
def test_ascii_grid_refuses_bad_pictures(text: str, words: str) -> None:
    with pytest.raises(CaseError, match=words):
        ascii_grid(text, 1.0, [0, 0, 0], "case.yaml")


def test_the_runlog_holds_the_case_files() -> None:
    runlog, setup = build_runlog(load_case(default_cases_dir() / BASIC))
    assert setup.id == "conformance/basic-room-success-v1"
    tr = runlog.trajectories["robot_0"]["ground_truth"]
    assert tr.t_s.tolist() == [0.0, 5.0, 15.0, 25.0]
    assert tr.xy_m[:, 0].tolist() == [1.5, 1.5, 5.5, 8.5]
    assert list(runlog.maps.times("merged")) == [10.0, 20.0]
    first = runlog.maps.snapshot("merged", 0).grid
    # Columns x = 0..4 known at 10 s: 50 cells, 18 of them walls (the hand count: x = 0 is 10
    # walls, x = 1..4 have 2 each).
    assert int(np.count_nonzero(first.data >= 0)) == 50
    assert int(np.count_nonzero(first.data == 100)) == 18
    assert runlog.meta.robots == ("robot_0",)


def test_a_wrong_expected_value_fails_naming_the_metric(tmp_path: Path) -> None:
    case_dir = _copy(tmp_path)
    _edit(case_dir, {"expected.metrics.exploration_cost": 5.0})
    result = run_case(case_dir)
    assert not result.ok
    assert result.line() == (
        f"FAIL {BASIC}: exploration_cost: expected 5, got 5.5 (tolerance 1e-06)"
    )


def test_a_value_within_the_tolerance_passes(tmp_path: Path) -> None:
    case_dir = _copy(tmp_path)
    _edit(case_dir, {"expected.metrics.exploration_cost": {"value": 5.4, "tolerance": 0.2}})
    assert run_case(case_dir).ok


def test_a_null_expectation_refuses_a_number(tmp_path: Path) -> None:
    case_dir = _copy(tmp_path)
    _edit(case_dir, {"expected.metrics.map_quality": None, "expected.status": "failed"})
    result = run_case(case_dir)
    assert [m.metric for m in result.mismatches] == ["status", "map_quality"]
    assert "must be null with a reason" in result.line()


def test_an_expected_error_fails_when_the_scorer_returns_a_card(tmp_path: Path) -> None:
    case_dir = _copy(tmp_path)
    _edit(case_dir, {"expected": {"error": True}})
    result = run_case(case_dir)
    assert not result.ok
    assert "error: expected an error, got success" in result.line()


def test_a_scoring_error_fails_the_case_with_its_message(tmp_path: Path) -> None:
    case_dir = _copy(tmp_path)
    _edit(case_dir, {"inputs.trajectories.0.file": "missing.tum"})
    result = run_case(case_dir)
    assert not result.ok
    assert result.error is not None and "missing.tum" in result.error


def test_a_malformed_case_is_a_broken_suite_not_a_failure(tmp_path: Path) -> None:
    case_dir = _copy(tmp_path)
    _edit(case_dir, {"inputs.maps.0.grid": "##\n#x\n"})
    with pytest.raises(CaseError, match="grid line 2"):
        run_case(case_dir)


def test_find_cases_takes_one_case_or_a_folder_of_them(tmp_path: Path) -> None:
    one = _copy(tmp_path)
    assert find_cases(one) == [one]
    assert find_cases(tmp_path) == [one]
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(CaseError, match=r"holds no case\.yaml"):
        find_cases(empty)
    with pytest.raises(CaseError, match="is not a folder"):
        find_cases(tmp_path / "nowhere")


def test_a_missing_field_is_named_with_its_path(tmp_path: Path) -> None:
    case_dir = _copy(tmp_path)
    path = case_dir / CASE_FILE
    doc = yaml.safe_load(path.read_text())
    del doc["inputs"]["trajectories"][0]["robot"]
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    with pytest.raises(CaseError) as err:
        run_case(case_dir)
    assert str(err.value) == (
        f"{path}: inputs.trajectories.0.robot: is missing; see the suite's README"
    )
