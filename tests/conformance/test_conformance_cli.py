"""``mrscore spec conformance``: one line per case, exit 1 naming the case and the metric when
the scorer is wrong, and well-formed ``--json`` output. Run as real processes."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

from mrscore.scoring.conformance import default_cases_dir

#: Cases the current scorer passes whatever the definition version (see test_cases.V1_FAILS).
PASSING = ("basic_room_success", "t0_rotation_only")

#: Runs the CLI after replacing one metric's evaluation in the registry: the value of
#: ``map_completeness`` is halved, as a wrong implementation would.
_BROKEN = """
import dataclasses, sys
from mrscore.metrics import catalog, registry

spec = catalog.get_metric("map_completeness")
def halved(inputs, _f=spec.function):
    out = _f(inputs)
    return dataclasses.replace(out, value=None if out.value is None else out.value / 2)
registry._REGISTRY.unregister("map_completeness")
registry._REGISTRY.register("map_completeness", dataclasses.replace(spec, function=halved))
sys.argv = ["mrscore", *sys.argv[1:]]
from mrscore.cli import main
main()
"""


def _suite(tmp_path: Path) -> Path:
    for name in PASSING:
        shutil.copytree(default_cases_dir() / name, tmp_path / name)
    return tmp_path


def _cli(
    *args: str,
    code: str = "from mrscore.cli import main; import sys; "
    "sys.argv = ['mrscore', *sys.argv[1:]]; main()",
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", code, "spec", "conformance", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_passing_cases_print_ok_and_exit_0(tmp_path: Path) -> None:
    out = _cli(str(_suite(tmp_path)))
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == [
        "ok   basic_room_success",
        "ok   t0_rotation_only",
        "2 cases: 2 ok, 0 failed",
    ]


def test_a_broken_metric_fails_naming_case_and_metric(tmp_path: Path) -> None:
    out = _cli(str(_suite(tmp_path)), code=_BROKEN)
    assert out.returncode == 1, out.stderr
    lines = out.stdout.splitlines()
    # Both cases expect a complete map (1.0); the broken metric says 0.5.
    assert lines[0] == (
        "FAIL basic_room_success: map_completeness: expected 1, got 0.5 (tolerance 1e-06)"
    )
    assert lines[1].startswith("FAIL t0_rotation_only: map_completeness: expected 1, got 0.5")
    assert lines[2] == "2 cases: 0 ok, 2 failed"


def test_json_output_is_one_well_formed_document(tmp_path: Path) -> None:
    out = _cli("--json", str(_suite(tmp_path)), code=_BROKEN)
    assert out.returncode == 1, out.stderr
    doc = json.loads(out.stdout)
    assert (doc["passed"], doc["failed"]) == (0, 2)
    assert [c["id"] for c in doc["cases"]] == list(PASSING)
    first = doc["cases"][0]
    assert first["ok"] is False and first["error"] is None
    assert first["mismatches"] == [
        {"metric": "map_completeness", "expected": 1.0, "got": 0.5, "detail": "tolerance 1e-06"}
    ]
    assert first["checked"] == 10  # status and the nine metrics the case lists


def test_a_folder_without_cases_is_a_one_line_error(tmp_path: Path) -> None:
    out = _cli(str(tmp_path))
    assert out.returncode == 1
    assert out.stdout == ""
    assert out.stderr.strip().splitlines() == [
        f"mrscore: error: {tmp_path}: holds no case.yaml; give a folder of conformance cases"
    ]


def test_the_shipped_suite_is_found_without_an_argument() -> None:
    out = _cli("--json")
    doc = json.loads(out.stdout)
    assert doc["passed"] + doc["failed"] == len(doc["cases"]) >= 20
    assert out.returncode == (1 if doc["failed"] else 0)
