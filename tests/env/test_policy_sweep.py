"""A learned policy is an explorer: registered in Python it runs in a sweep, and installed as
an entry point ``mrscore run --explorer NAME`` sweeps it on worker processes; its bundle passes
``leaderboard check`` (scores recomputed from the raw RunLogs)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "report"))

from report_world import make_registry

from mrscore.env import RandomFrontier, register_policy
from mrscore.leaderboard.bundle import BundleMetadata, check_bundle, pack
from mrscore.sim import unregister_explorer

ROOT = Path(__file__).resolve().parents[2]


def test_a_registered_policy_runs_in_a_sweep_and_its_bundle_checks(tmp_path: Path) -> None:
    from mrscore.runner.options import RunOptions
    from mrscore.runner.sweep import run

    registry = make_registry(tmp_path / "registry", fleets=(2,), runs=2, resolution_m=0.2)
    register_policy("test_env/random_policy", RandomFrontier, factory=True, crop_cells=16)
    try:
        out = tmp_path / "out"
        options = RunOptions(
            out_dir=out,
            explorers=["test_env/random_policy"],
            mergers=["greedy"],
            runs=2,
            workers=1,
            progress=False,
            report=False,
        )
        run(str(tmp_path / "registry" / "room-n2.yaml"), options)
    finally:
        unregister_explorer("test_env/random_policy")
    cards = [json.loads(p.read_text()) for p in sorted(out.rglob("scorecard.json"))]
    assert len(cards) == 2
    assert all(c["metrics"]["exploration_cost"]["value"] > 0 for c in cards)
    bundle = pack(
        out,
        tmp_path / "b.zip",
        BundleMetadata(algorithm="Random policy", version="1", authors=("T",)),
    )
    report = check_bundle(bundle, registry=registry)
    assert report.ok, report.problems
    assert report.runs_rescored == 2


def test_an_entry_point_policy_is_swept_by_mrscore_run(tmp_path: Path) -> None:
    registry = make_registry(tmp_path / "registry", fleets=(2,), runs=2, resolution_m=0.2)
    site = tmp_path / "site"
    (site / "envpol-0.1.dist-info").mkdir(parents=True)
    (site / "envpol-0.1.dist-info" / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: envpol\nVersion: 0.1\n"
    )
    (site / "envpol-0.1.dist-info" / "entry_points.txt").write_text(
        "[mrscore.explorers]\nenvpol_greedy = envpol:explorer\n"
    )
    (site / "envpol.py").write_text(
        textwrap.dedent(
            """
            from mrscore.env import greedy_frontier, policy_explorer

            explorer = policy_explorer(greedy_frontier, crop_cells=16)
            """
        )
    )
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    done = subprocess.run(
        [
            sys.executable, "-m", "mrscore", "run", str(tmp_path / "registry" / "room-n2.yaml"),
            "--explorer", "envpol_greedy", "--runs", "2", "--workers", "1", "--out", str(out),
            "--no-report",
        ],
        env=env, capture_output=True, text=True, check=False, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    runs = sorted((out / "runs").iterdir())
    assert len(runs) == 2 and all("__envpol_greedy__greedy__" in p.name for p in runs)
    bundle = pack(
        out, tmp_path / "b", BundleMetadata(algorithm="Greedy policy", version="1", authors=("T",))
    )
    report = check_bundle(bundle, registry=registry)
    assert report.ok, report.problems


@pytest.mark.parametrize("name", ["bad name!", "nearest_frontier"])
def test_a_policy_cannot_take_a_bad_or_taken_name(name: str) -> None:
    from mrscore.errors import SimulationError

    with pytest.raises(SimulationError, match=name.replace("!", ".")):
        register_policy(name, RandomFrontier, factory=True)
