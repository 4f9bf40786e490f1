"""Bundles of foreign logs (a map_server map and TUM trajectories read through an adapter
profile), and files named inside foreign logs that point out of the bundle."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from report_world import Sweep

from mrscore.leaderboard.bundle import (
    BundleFile,
    BundleManifest,
    BundleMetadata,
    check_bundle,
    file_sha256,
    write_manifest,
)
from mrscore.trajectories.trajectory import Trajectory


def _foreign_bundle(sweep: Sweep, root: Path) -> Path:
    from mrscore.adapters.ingest import ingest
    from mrscore.adapters.map_server import write_map
    from mrscore.adapters.profile import load_profile
    from mrscore.adapters.trajectory_files import write_tum
    from mrscore.maps.grid import OccupancyGrid
    from mrscore.maps.ground_truth import load_ground_truth
    from mrscore.scoring.score import score_run
    from mrscore.spec.hashing import setup_hash

    setup = sweep.registry.get("tiny/room-n1-v1")
    gt = load_ground_truth(setup).grid(0.5)
    entries = []
    for i in range(setup.protocol.runs):
        logs = root / "logs" / f"r{i}"
        logs.mkdir(parents=True)
        data = gt.data.copy()
        data[4, 4 + i] = 100  # one wrong cell, another in every run
        write_map(OccupancyGrid(data, 0.5, gt.origin), logs / "map.yaml")
        t = np.linspace(0.0, 20.0, 21)
        xy = np.column_stack([2.5 + 0.3 * t, np.full_like(t, 7.5 - 0.5 * i)])
        write_tum(Trajectory(t, xy, np.zeros_like(t)), logs / "robot_0.tum")
        runlog = ingest(
            setup,
            maps=[logs / "map.yaml"],
            trajectories=[("robot_0", logs / "robot_0.tum")],
            profile=load_profile("generic"),
        )
        card = score_run(runlog, setup)
        entries.append({
            "run_id": f"r{i}",
            "setup_id": setup.id,
            "setup_hash": setup_hash(setup),
            "status": card.status,
            "foreign": {
                "profile": "generic",
                "maps": [f"logs/r{i}/map.yaml"],
                "trajectories": [{"robot": "robot_0", "path": f"logs/r{i}/robot_0.tum"}],
            },
            "claimed": {
                k: {"value": v.value, "version": v.version, "unit": v.unit}
                for k, v in card.metrics.items()
            },
        })
    _rewrite(root, entries)
    return root


def _rewrite(root: Path, entries: list[dict]) -> None:  # type: ignore[type-arg]
    files = [
        BundleFile(
            path=p.relative_to(root).as_posix(), sha256=file_sha256(p), size_bytes=p.stat().st_size
        )
        for p in sorted(root.rglob("*"))
        if p.is_file() and p.name != "manifest.json"
    ]
    write_manifest(
        BundleManifest(
            metadata=BundleMetadata(algorithm="my stack", version="1", authors=("X",)),
            entries=tuple(entries),  # type: ignore[arg-type]
            files=tuple(files),
        ),
        root,
    )


def test_a_bundle_of_foreign_logs_checks_ok(sweep: Sweep, tmp_path: Path) -> None:
    bundle = _foreign_bundle(sweep, tmp_path / "b")
    report = check_bundle(bundle, registry=sweep.registry)
    assert report.problems == []
    assert report.ok and report.runs_rescored == 2


@pytest.mark.parametrize("image", ["/etc/hostname", "../../outside.pgm", "missing.pgm"])
def test_a_map_image_outside_the_bundle_is_refused(
    sweep: Sweep, tmp_path: Path, image: str
) -> None:
    bundle = _foreign_bundle(sweep, tmp_path / "b")
    (tmp_path / "outside.pgm").write_bytes((bundle / "logs" / "r0" / "map.pgm").read_bytes())
    doc = yaml.safe_load((bundle / "logs" / "r0" / "map.yaml").read_text())
    doc["image"] = image
    (bundle / "logs" / "r0" / "map.yaml").write_text(yaml.safe_dump(doc))
    manifest = json.loads((bundle / "manifest.json").read_text())
    _rewrite(bundle, manifest["entries"])
    report = check_bundle(bundle, registry=sweep.registry)
    assert not report.ok
    codes = {p.code for p in report.problems}
    assert codes == {"unsafe_reference"}
    assert "logs/r0/map.yaml: image = " in report.problems[0].message
    assert report.runs_rescored == 1  # the other run is intact
