"""The whole chain on the real simulator: ``mrscore run`` on a tiny room → report → pack →
check → site."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from report_world import make_registry

from mrscore.leaderboard.bundle import BundleMetadata, check_bundle, pack
from mrscore.leaderboard.site import build_site, read_site
from mrscore.report import build_report


@pytest.mark.slow
def test_simulated_runs_report_pack_check_and_site(tmp_path: Path) -> None:
    from mrscore.runner.sweep import run

    registry = make_registry(tmp_path / "registry", fleets=(2,), runs=2, resolution_m=0.2)
    out = tmp_path / "out"
    run(
        str(tmp_path / "registry" / "room-n2.yaml"),
        out_dir=out,
        explorers=["nearest_frontier"],
        mergers=["greedy", "probabilistic"],
        runs=2,
        workers=1,
        progress=False,
        report=False,
    )
    assert len(list((out / "runs").iterdir())) == 4
    cards = [json.loads(p.read_text()) for p in sorted(out.rglob("scorecard.json"))]
    assert all(c["metrics"]["exploration_cost"]["value"] > 0 for c in cards)  # robots moved

    html = build_report(out, tmp_path / "report", registry=registry).read_text()
    # One setup: five metrics over the runs, distances per robot, the maps side by side and
    # one coverage figure.
    assert html.count("<img ") == 5 + 1 + 1 + 1
    # The simulator names every run alike; the series are told apart by merger.
    assert "nearest_frontier+greedy" in html and "nearest_frontier+probabilistic" in html

    bundles = []
    for merger in ("greedy", "probabilistic"):
        b = pack(
            out,
            tmp_path / f"{merger}.zip",
            BundleMetadata(algorithm=f"NF {merger}", version="1", authors=("T",)),
            select=f"nearest_frontier+{merger}",
        )
        report = check_bundle(b, registry=registry)
        assert report.ok, report.problems
        assert report.runs_rescored == 2
        bundles.append(b)
    index = build_site(
        bundles, tmp_path / "site", baselines=out / "results.parquet", registry=registry
    )
    assert [s["label"] for s in read_site(index.parent)["submissions"]] == [
        "NF greedy 1",
        "NF probabilistic 1",
    ]
