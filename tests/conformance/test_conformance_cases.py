"""Every shipped conformance case, scored with the installed scorer; and the cases themselves,
checked for form and for their explorable areas by an independent count on their pictures."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import pytest
import yaml

from mrscore.scoring.conformance import CASE_FILE, default_cases_dir, find_cases, run_case
from mrscore.spec.scorecard import PAPER_METRICS

CASES = find_cases(default_cases_dir())
IDS = [p.name for p in CASES]


@pytest.mark.parametrize("case_dir", CASES, ids=IDS)
def test_case_scores_as_derived_by_hand(case_dir: Path) -> None:
    result = run_case(case_dir)
    assert result.ok, result.line()
    assert result.checked >= 1


def test_the_suite_has_twenty_cases_with_unique_ids_named_as_their_folders() -> None:
    assert len(CASES) >= 20
    ids = [yaml.safe_load((p / CASE_FILE).read_text())["id"] for p in CASES]
    assert ids == IDS


@pytest.mark.parametrize("case_dir", CASES, ids=IDS)
def test_case_states_every_paper_metric_and_a_derivation(case_dir: Path) -> None:
    doc = yaml.safe_load((case_dir / CASE_FILE).read_text())
    assert len(doc["derivation"].split()) >= 20
    expected = doc["expected"]
    if expected.get("error"):
        return
    assert expected["status"] in ("success", "failed", "unknown")
    assert set(PAPER_METRICS) <= set(expected["metrics"])


@pytest.mark.parametrize("case_dir", CASES, ids=IDS)
def test_case_files_are_written_as_map_saver_writes_them(case_dir: Path) -> None:
    for pgm in case_dir.glob("*.pgm"):
        head = pgm.read_bytes().split(b"\n", 4)
        assert head[0] == b"P5"
        assert head[1].startswith(b"# CREATOR: map_saver.cpp ")
        cols, rows = (int(v) for v in head[2].split())
        assert head[3] == b"255"
        assert len(head[4]) == cols * rows
        assert set(head[4]) <= {0, 205, 254}
        text = pgm.with_suffix(".yaml").read_text()
        assert text.startswith(f"image: {pgm.name}\nresolution: ")
        assert "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n" in text
    for tum in case_dir.glob("*.tum"):
        rows = [ln.split() for ln in tum.read_text().splitlines() if not ln.startswith("#")]
        assert rows and all(len(r) == 8 for r in rows)


# ------------------------------------------------------------- independent count of |E|


def _cells(picture: str) -> dict[tuple[int, int], str]:
    lines = picture.split()
    return {(x, len(lines) - 1 - r): c for r, ln in enumerate(lines) for x, c in enumerate(ln)}


def _max_pool(cells: dict[tuple[int, int], str], k: int) -> dict[tuple[int, int], str]:
    """Scoring cells of k x k pixels: a wall when any pixel is one (the suite's reading)."""
    out: dict[tuple[int, int], str] = {}
    for (x, y), c in cells.items():
        key = (x // k, y // k)
        out[key] = "#" if c == "#" or out.get(key) == "#" else "."
    return out


def _explorable_count(cells: dict[tuple[int, int], str], start: tuple[int, int], free: bool) -> int:
    seen = {start} if cells.get(start) == "." else set()
    todo = deque(seen)
    while todo:
        x, y = todo.popleft()
        for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if cells.get(n) == "." and n not in seen:
                seen.add(n)
                todo.append(n)
    if free:
        return len(seen)
    walls = {
        (x + dx, y + dy)
        for x, y in seen
        for dx in (-1, 0, 1)
        for dy in (-1, 0, 1)
        if cells.get((x + dx, y + dy)) == "#"
    }
    return len(seen) + len(walls)


def _picture_cases() -> list[Path]:
    out = []
    for p in CASES:
        doc = yaml.safe_load((p / CASE_FILE).read_text())
        if "ground_truth_picture" in doc["inputs"] and "explorable_area" in doc["expected"].get(
            "metrics", {}
        ):
            out.append(p)
    return out


@pytest.mark.parametrize("case_dir", _picture_cases(), ids=lambda p: p.name)
def test_explorable_area_matches_a_count_on_the_picture(case_dir: Path) -> None:
    doc = yaml.safe_load((case_dir / CASE_FILE).read_text())
    setup = yaml.safe_load((case_dir / "setup.yaml").read_text())
    gt = yaml.safe_load((case_dir / "gt.yaml").read_text())
    scoring = setup["protocol"]["scoring_resolution_m"]
    k = round(scoring / gt["resolution"])
    picture = doc["inputs"]["ground_truth_picture"]
    # The picture shown in the case is the ground-truth image itself.
    pixels = (case_dir / gt["image"]).read_bytes().split(b"\n", 4)[4]
    shown = "".join({0: "#", 254: ".", 205: "?"}[b] for b in pixels)
    assert shown == "".join(picture.split())
    cells = _cells(picture)
    if k > 1:
        cells = _max_pool(cells, k)
    pose = setup["fleet"]["start"]["poses"][0]
    start = (int(pose["x_m"] // scoring), int(pose["y_m"] // scoring))
    free = setup["protocol"].get("area_basis") == "free"
    area = _explorable_count(cells, start, free) * scoring**2
    assert area == doc["expected"]["metrics"]["explorable_area"]
