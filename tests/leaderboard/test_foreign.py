"""Bundles of foreign logs (a map_server map and TUM trajectories read through an adapter
profile), and files named inside foreign logs that point out of the bundle."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from report_world import Sweep
from typer.testing import CliRunner

import mrscore.setups.registry as registry_module
from mrscore.cli import _load_verbs, app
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
    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.adapters.ingest import ingest
    from mrscore.adapters.map_server import write_map
    from mrscore.adapters.profile import load_profile
    from mrscore.adapters.trajectory_files import write_tum
    from mrscore.maps.grid import OccupancyGrid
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


# --------------------------------------------------------------------------- pack of foreign logs


@pytest.fixture()
def cli(sweep: Sweep, monkeypatch: pytest.MonkeyPatch) -> CliRunner:
    monkeypatch.setattr(registry_module, "default_registry", lambda: sweep.registry)
    _load_verbs()
    return CliRunner()


def _pack_args(source: Path, out: Path) -> list[str]:
    return ["leaderboard", "pack", str(source), "--out", str(out), "--algorithm", "Lab stack",
            "--version", "2", "--authors", "C. Lab"]


def _lab_logs(sweep: Sweep, folder: Path) -> Path:
    """What a team brings: per run a map_server map and a TUM file, and a runs file."""
    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.adapters.map_server import write_map
    from mrscore.adapters.trajectory_files import write_tum
    from mrscore.maps.grid import OccupancyGrid

    setup = sweep.registry.get("tiny/room-n1-v1")
    gt = load_ground_truth(setup).grid(0.5)
    runs = []
    for i in range(2):
        data = gt.data.copy()
        data[2, 3 + i] = 100
        write_map(OccupancyGrid(data, 0.5, gt.origin), folder / "maps" / f"run{i}.yaml")
        t = np.linspace(0.0, 10.0 + i, 12)
        xy = np.column_stack([2.0 + 0.5 * t, np.full_like(t, 7.0 + 0.2 * i)])
        (folder / f"run{i}").mkdir(parents=True)
        write_tum(Trajectory(t, xy, np.zeros_like(t)), folder / f"run{i}" / "robot_0.tum")
        runs.append({"maps": [f"maps/run{i}.yaml"], "trajectories": [f"run{i}/robot_0.tum"]})
    for r in runs:
        r["setup"] = "tiny/room-n1-v1"
    doc = {"defaults": {"profile": "generic"}, "runs": runs}
    (folder / "runs.yaml").write_text(yaml.safe_dump(doc))
    return folder / "runs.yaml"


def test_pack_takes_foreign_logs_and_check_rescores_them(
    cli: CliRunner, sweep: Sweep, tmp_path: Path
) -> None:
    from mrscore.adapters.ingest import ingest
    from mrscore.adapters.profile import load_profile
    from mrscore.scoring.score import score_run

    runs_file = _lab_logs(sweep, tmp_path / "lab")
    out = tmp_path / "lab.zip"
    result = cli.invoke(app, _pack_args(runs_file, out))
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == str(out)
    result = cli.invoke(app, ["leaderboard", "check", str(out)])
    assert result.exit_code == 0, result.output
    assert "ok (2 runs, 2 rescored, 2 of foreign logs: no seed)" in result.stdout

    folder = tmp_path / "lab-folder"
    assert cli.invoke(app, _pack_args(runs_file, folder)).exit_code == 0
    manifest = BundleManifest.model_validate_json((folder / "manifest.json").read_text())
    setup = sweep.registry.get("tiny/room-n1-v1")
    for i, entry in enumerate(manifest.entries):
        assert entry.run_id == f"tiny__room-n1-v1__foreign__r{i}"
        assert entry.runlog is None and entry.foreign is not None
        assert entry.foreign.profile == "generic"
        # The raw files themselves, byte for byte, map image included.
        traj = entry.foreign.trajectories[0].path
        assert traj.endswith("/robot_0.tum")
        src = tmp_path / "lab" / f"run{i}" / "robot_0.tum"
        assert (folder / traj).read_bytes() == src.read_bytes()
        (map_path,) = entry.foreign.map_files()
        image = (folder / map_path[1]).with_suffix(".pgm")
        assert image.read_bytes() == (tmp_path / "lab" / "maps" / f"run{i}.pgm").read_bytes()
        # The claims are what scoring the team's own files gives.
        card = score_run(ingest(setup, maps=[tmp_path / "lab" / "maps" / f"run{i}.yaml"],
                                trajectories=[(None, src)], profile=load_profile("generic")),
                         setup)
        assert {k: c.value for k, c in entry.claimed.items()} == {
            k: m.value for k, m in card.metrics.items()}

    # The check reads the raw files again: a changed trajectory (re-hashed) is caught.
    traj = folder / manifest.entries[0].foreign.trajectories[0].path  # type: ignore[union-attr]
    traj.write_text(traj.read_text().replace("7.0", "6.0"))
    _rewrite(folder, [e.model_dump(mode="json") for e in manifest.entries])
    report = check_bundle(folder, registry=sweep.registry)
    assert "score_mismatch" in {p.code for p in report.problems}


def test_pack_takes_bags_with_a_profile_file(tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    from bag_factory import two_robot_scene, write_bag
    from map_setup import write_map_setup

    from mrscore.maps.grid import OccupancyGrid
    from mrscore.resources import data_dir
    from mrscore.setups.registry import SetupDatabase

    gt = np.zeros((6, 8), np.int8)
    gt[0, :] = 100
    write_map_setup(tmp_path / "reg", "test/strip-v1", OccupancyGrid(gt, 0.5, (-0.5, 0.0, 0.0)),
                    [(0.25, 1.25), (0.25, 1.75)], {"scoring_resolution_m": 0.5, "runs": 2})
    registry = SetupDatabase(tmp_path / "reg")
    monkeypatch.setattr(registry_module, "default_registry", lambda: registry)
    _load_verbs()
    lab = tmp_path / "lab"
    lab.mkdir()
    scene = two_robot_scene()
    write_bag(lab / "first.bag", scene, "ros1")
    write_bag(lab / "second", two_robot_scene(duration_s=3.0), "sqlite3")
    profile = lab / "our_stack.yaml"
    profile.write_text((data_dir("adapters") / "explore_lite_multirobot_map_merge.yaml")
                       .read_text())
    (lab / "runs.yaml").write_text(yaml.safe_dump({
        "defaults": {"profile": "our_stack.yaml", "clock": "header"},
        "runs": [{"setup": "test/strip-v1", "run_id": "lab-1", "bags": ["first.bag"]},
                 {"setup": "test/strip-v1", "run_id": "lab-2", "bags": ["second"]}],
    }))
    out = tmp_path / "bags.tar.gz"
    runner = CliRunner()
    result = runner.invoke(app, _pack_args(lab / "runs.yaml", out))
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, ["leaderboard", "check", str(out), "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["runs_rescored"] == 2 and report["runs_foreign"] == 2
    folder = tmp_path / "bags"
    assert runner.invoke(app, _pack_args(lab / "runs.yaml", folder)).exit_code == 0
    manifest = BundleManifest.model_validate_json((folder / "manifest.json").read_text())
    a, b = manifest.entries
    assert a.foreign is not None and b.foreign is not None
    assert a.foreign.profile == b.foreign.profile == "profiles/0-our_stack.yaml"
    assert a.foreign.clock == "header"
    assert (folder / a.foreign.bags[0]).read_bytes() == (lab / "first.bag").read_bytes()
    copied = sorted(p.relative_to(folder / b.foreign.bags[0]).as_posix()
                    for p in (folder / b.foreign.bags[0]).rglob("*") if p.is_file())
    assert copied == sorted(p.relative_to(lab / "second").as_posix()
                            for p in (lab / "second").rglob("*") if p.is_file())


@pytest.mark.parametrize(
    ("spoil", "said"),
    [
        ("image", "run0.yaml: image = '/etc/hostname': is not a file in the map's folder"),
        ("link", "robot_0.tum: is a symbolic link"),
        ("missing", "robot_0.tum: is not a file"),
        ("setup", "tiny/nowhere-v1"),
        ("option", "runs[0]"),
        ("unreadable", "run0/robot_0.tum"),
        ("no-folder", "runs[0]: {lab}/nowhere: no such folder"),
        ("no-patterns", "runs[0]: profile = 'stage': has no files section"),
        ("no-profile", "runs[0]: dir = 'run0': is read through an adapter profile"),
    ],
)
def test_pack_of_bad_foreign_logs_is_one_line_and_writes_nothing(
    cli: CliRunner, sweep: Sweep, tmp_path: Path, spoil: str, said: str
) -> None:
    from mrscore.errors import MrscoreError

    runs_file = _lab_logs(sweep, tmp_path / "lab")
    lab = tmp_path / "lab"
    doc = yaml.safe_load(runs_file.read_text())
    if spoil == "image":
        m = yaml.safe_load((lab / "maps" / "run0.yaml").read_text())
        m["image"] = "/etc/hostname"
        (lab / "maps" / "run0.yaml").write_text(yaml.safe_dump(m))
    elif spoil == "link":
        target = lab / "run0" / "robot_0.tum"
        target.rename(lab / "real.tum")
        target.symlink_to(lab / "real.tum")
    elif spoil == "missing":
        (lab / "run0" / "robot_0.tum").unlink()
    elif spoil == "setup":
        doc["runs"][0]["setup"] = "tiny/nowhere-v1"
    elif spoil == "option":
        doc["runs"][0]["clok"] = "header"
    elif spoil == "unreadable":
        (lab / "run0" / "robot_0.tum").write_text("not a trajectory\n")
    elif spoil == "no-folder":  # a folder is read with the profile's patterns: it must exist
        doc["runs"][0]["dir"] = "nowhere"
    elif spoil == "no-patterns":  # ... and the profile must have them
        doc["runs"][0].update(dir="run0", profile="stage")
    elif spoil == "no-profile":
        del doc["defaults"]
        doc["runs"][0]["dir"] = "run0"
    runs_file.write_text(yaml.safe_dump(doc))
    out = tmp_path / "out" / "b.zip"
    result = cli.invoke(app, _pack_args(runs_file, out))
    assert result.exit_code != 0
    assert isinstance(result.exception, MrscoreError), result.exception
    message = str(result.exception)
    said = said.format(lab=lab)
    assert said in message and "\n" not in message.strip()
    assert not out.exists()
    leftovers = list((tmp_path / "out").iterdir()) if (tmp_path / "out").exists() else []
    assert leftovers == []


def test_the_site_marks_foreign_runs_as_seedless(sweep: Sweep, tmp_path: Path) -> None:
    import html

    from mrscore.leaderboard.site import build_site, read_site

    bundle = _foreign_bundle(sweep, tmp_path / "f")
    index = build_site([bundle], tmp_path / "site", registry=sweep.registry)
    (sub,) = read_site(index.parent)["submissions"]
    assert sub["check"]["runs_foreign"] == 2
    listing = html.unescape(index.read_text())
    assert "foreign runs (no seed)" in listing
    page = html.unescape((index.parent / sub["page"]).read_text())
    assert "none: all 2 runs are foreign logs" in page


def test_pack_keeps_robot_maps_and_reader_options(
    cli: CliRunner, sweep: Sweep, tmp_path: Path
) -> None:
    runs_file = _lab_logs(sweep, tmp_path / "lab")
    doc = yaml.safe_load(runs_file.read_text())
    for i, run in enumerate(doc["runs"]):
        run["maps"] = [f"robot_0=maps/run{i}.yaml"]
        run["trajectories"] = [f"run{i}/robot_0.tum"]  # the robot from the file name
    doc["defaults"] |= {"align": "0.5,0,0", "format": "tum", "pose_source": "ground_truth"}
    runs_file.write_text(yaml.safe_dump(doc))
    out = tmp_path / "b"
    result = cli.invoke(app, _pack_args(runs_file, out))
    assert result.exit_code == 0, result.output
    manifest = BundleManifest.model_validate_json((out / "manifest.json").read_text())
    foreign = manifest.entries[0].foreign
    assert foreign is not None
    assert foreign.map_files() == [
        ("robot_0", "foreign/tiny__room-n1-v1__foreign__r0/map0/run0.yaml")]
    assert foreign.trajectories[0].robot is None
    assert foreign.align == (0.5, 0.0, 0.0)
    assert (foreign.trajectory_format, foreign.pose_source) == ("tum", "ground_truth")
    report = check_bundle(out, registry=sweep.registry)
    assert report.problems == [] and report.runs_rescored == 2
    # Read without the shift, the maps give other scores: check reads with the entry's options.
    data = json.loads((out / "manifest.json").read_text())
    for e in data["entries"]:
        e["foreign"]["align"] = "none"
    (out / "manifest.json").write_text(json.dumps(data))
    report = check_bundle(out, registry=sweep.registry)
    assert "score_mismatch" in {p.code for p in report.problems}


def test_pack_reads_a_folder_with_the_profiles_patterns(
    cli: CliRunner, sweep: Sweep, tmp_path: Path
) -> None:
    from mrscore.adapters.ingest import ingest
    from mrscore.adapters.profile import load_profile
    from mrscore.scoring.score import score_run

    _lab_logs(sweep, tmp_path / "lab")
    lab = tmp_path / "lab"
    runs = []
    for i in range(2):  # the generic profile's layout: map.yaml and poses/<robot>.tum
        folder = lab / f"dir{i}"
        (folder / "poses").mkdir(parents=True)
        (folder / "map.yaml").write_bytes((lab / "maps" / f"run{i}.yaml").read_bytes())
        (folder / f"run{i}.pgm").write_bytes((lab / "maps" / f"run{i}.pgm").read_bytes())
        (folder / "poses" / "robot_0.tum").write_bytes((lab / f"run{i}" / "robot_0.tum")
                                                       .read_bytes())
        runs.append({"setup": "tiny/room-n1-v1", "dir": f"dir{i}"})
    doc = {"defaults": {"profile": "generic"}, "runs": runs}
    (lab / "dirs.yaml").write_text(yaml.safe_dump(doc))
    out = tmp_path / "b"
    result = cli.invoke(app, _pack_args(lab / "dirs.yaml", out))
    assert result.exit_code == 0, result.output
    report = check_bundle(out, registry=sweep.registry)
    assert report.problems == [] and report.runs_rescored == 2
    manifest = BundleManifest.model_validate_json((out / "manifest.json").read_text())
    setup = sweep.registry.get("tiny/room-n1-v1")
    for i, entry in enumerate(manifest.entries):
        assert entry.foreign is not None
        assert [r for r, _ in entry.foreign.map_files()] == ["merged"]
        assert [t.robot for t in entry.foreign.trajectories] == ["robot_0"]
        card = score_run(ingest(setup, files_dir=lab / f"dir{i}", profile=load_profile("generic")),
                         setup)
        assert {k: c.value for k, c in entry.claimed.items()} == {
            k: m.value for k, m in card.metrics.items()}
