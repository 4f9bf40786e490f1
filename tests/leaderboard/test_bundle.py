"""pack → check, and every way a tampered bundle fails the check."""

from __future__ import annotations

import json
import os
import shutil
import zipfile
from pathlib import Path

import pytest
from report_world import Sweep

from mrscore.errors import BundleError
from mrscore.leaderboard.bundle import (
    BundleManifest,
    BundleMetadata,
    check_bundle,
    pack,
    verify_bundle,
)


def _packed(sweep: Sweep, tmp_path: Path, metadata: BundleMetadata, name: str = "b") -> Path:
    return pack(sweep.out, tmp_path / name, metadata, select="frontier+greedy")


def _codes(report: object) -> list[str]:
    return [p.code for p in report.problems]  # type: ignore[attr-defined]


@pytest.mark.parametrize("name", ["b", "b.zip", "b.tar.gz"])
def test_pack_then_check_is_ok(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata, name: str
) -> None:
    bundle = _packed(sweep, tmp_path, metadata, name)
    report = check_bundle(bundle, registry=sweep.registry)
    assert report.problems == []
    assert report.ok
    assert report.runs == 4 and report.runs_rescored == 4
    assert report.setups == {"tiny/room-n1-v1": 2, "tiny/room-n2-v1": 2}
    assert report.algorithm == "frontier+greedy"


def test_manifest_lists_every_file_with_its_hash(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = _packed(sweep, tmp_path, metadata)
    manifest = BundleManifest.model_validate_json((bundle / "manifest.json").read_text())
    files = sorted(p.relative_to(bundle).as_posix() for p in bundle.rglob("*") if p.is_file())
    assert sorted(f.path for f in manifest.files) == [f for f in files if f != "manifest.json"]
    assert all(len(f.sha256) == 64 for f in manifest.files)
    entry = manifest.entries[0]
    assert entry.claimed["exploration_time"].unit == "s"
    assert not any(f.endswith("scorecard.json") for f in files)


def test_pack_refuses_mixed_algorithms_existing_output_and_empty_source(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    with pytest.raises(BundleError, match=r"holds runs of several algorithms .*--select"):
        pack(sweep.out, tmp_path / "x", metadata)
    with pytest.raises(BundleError, match=r"select = 'nope': matches no run"):
        pack(sweep.out, tmp_path / "x", metadata, select="nope")
    (tmp_path / "exists").mkdir()
    with pytest.raises(BundleError, match="already exists"):
        pack(sweep.out, tmp_path / "exists", metadata)
    (tmp_path / "empty").mkdir()
    with pytest.raises(BundleError, match="holds no scored run"):
        pack(tmp_path / "empty", tmp_path / "y", metadata)


def _edit_manifest(bundle: Path, edit: object) -> None:
    path = bundle / "manifest.json"
    data = json.loads(path.read_text())
    edit(data)  # type: ignore[operator]
    path.write_text(json.dumps(data))


def test_changed_claimed_score_fails(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = _packed(sweep, tmp_path, metadata)

    def cheat(d: dict) -> None:  # type: ignore[type-arg]
        d["entries"][0]["claimed"]["exploration_time"]["value"] *= 0.5

    _edit_manifest(bundle, cheat)
    report = check_bundle(bundle, registry=sweep.registry)
    assert not report.ok
    assert _codes(report) == ["score_mismatch"]
    msg = report.problems[0].message
    assert "claimed.exploration_time.value" in msg and "recomputed from the raw logs" in msg
    assert "\n" not in msg


def test_tiny_float_noise_in_a_claim_is_accepted(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = _packed(sweep, tmp_path, metadata)

    def noise(d: dict) -> None:  # type: ignore[type-arg]
        d["entries"][0]["claimed"]["exploration_cost"]["value"] *= 1 + 1e-12

    _edit_manifest(bundle, noise)
    assert check_bundle(bundle, registry=sweep.registry).ok


def test_changed_file_byte_fails(sweep: Sweep, tmp_path: Path, metadata: BundleMetadata) -> None:
    bundle = _packed(sweep, tmp_path, metadata)
    target = sorted((bundle / "runs").rglob("trajectories.parquet"))[0]
    raw = bytearray(target.read_bytes())
    raw[len(raw) // 2] ^= 0xFF
    target.write_bytes(bytes(raw))
    report = check_bundle(bundle, registry=sweep.registry)
    assert _codes(report) == ["hash_mismatch"]
    assert report.problems[0].file == target.relative_to(bundle).as_posix()
    assert "differs from the manifest's" in report.problems[0].message
    assert report.runs_rescored == 3  # the tampered run is not scored


def test_changed_setup_hash_fails(sweep: Sweep, tmp_path: Path, metadata: BundleMetadata) -> None:
    bundle = _packed(sweep, tmp_path, metadata)

    def rehash(d: dict) -> None:  # type: ignore[type-arg]
        d["entries"][1]["setup_hash"] = "0" * 64

    _edit_manifest(bundle, rehash)
    report = check_bundle(bundle, registry=sweep.registry)
    assert _codes(report) == ["setup_hash_mismatch"]
    assert "differs from the reference setup's" in report.problems[0].message


def test_extra_missing_and_unknown_setup(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = _packed(sweep, tmp_path, metadata)
    (bundle / "notes.txt").write_text("hi")
    victim = sorted((bundle / "runs").rglob("maps.parquet"))[0]
    victim.unlink()
    report = check_bundle(bundle, registry=sweep.registry)
    assert sorted(_codes(report)) == ["file_extra", "file_missing"]

    other = _packed(sweep, tmp_path, metadata, "c")

    def unknown(d: dict) -> None:  # type: ignore[type-arg]
        for e in d["entries"]:
            e["setup_id"] = "tiny/nowhere-v1"

    _edit_manifest(other, unknown)
    report = check_bundle(other, registry=sweep.registry)
    assert _codes(report) == ["unknown_setup"]
    assert "tiny/nowhere-v1" in report.problems[0].message


def test_too_few_runs(sweep: Sweep, tmp_path: Path, metadata: BundleMetadata) -> None:
    bundle = _packed(sweep, tmp_path, metadata)
    report = check_bundle(bundle, registry=sweep.registry, min_runs=3)
    assert _codes(report) == ["too_few_runs", "too_few_runs"]
    assert "has 2 runs, fewer than the 3 required" in report.problems[0].message


def test_metric_version_and_status_claims(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = _packed(sweep, tmp_path, metadata)

    def old(d: dict) -> None:  # type: ignore[type-arg]
        d["entries"][0]["claimed"]["map_quality"]["version"] = 7
        d["entries"][0]["status"] = "failed"

    _edit_manifest(bundle, old)
    report = check_bundle(bundle, registry=sweep.registry)
    assert sorted(_codes(report)) == ["metric_version_mismatch", "status_mismatch"]

    def first_definition(d: dict) -> None:  # type: ignore[type-arg]
        d["entries"][0]["claimed"]["map_quality"]["version"] = 1
        d["entries"][0]["status"] = "success"

    _edit_manifest(bundle, first_definition)
    report = check_bundle(bundle, registry=sweep.registry)
    assert _codes(report) == ["metric_version_mismatch"]
    assert "was computed under an older definition" in report.problems[0].message


def test_bad_manifest_and_unsafe_archive_are_reported(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = _packed(sweep, tmp_path, metadata)
    (bundle / "manifest.json").write_text('{"kind": "bundle", "spec_version": 1}')
    report = check_bundle(bundle, registry=sweep.registry)
    assert not report.ok and set(_codes(report)) == {"manifest_invalid"}
    shutil.rmtree(bundle)
    z = tmp_path / "evil.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("manifest.json", "{}")
        zf.writestr("../evil", "x")
    report = check_bundle(z, registry=sweep.registry)
    assert _codes(report) == ["unsafe_path"]
    assert "climbs out of the bundle" in report.problems[0].message


def test_a_manifest_path_outside_the_bundle_is_refused(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = _packed(sweep, tmp_path, metadata)

    def escape(d: dict) -> None:  # type: ignore[type-arg]
        d["entries"][0]["runlog"] = "../../etc"

    _edit_manifest(bundle, escape)
    report = check_bundle(bundle, registry=sweep.registry)
    assert "unsafe_path" in _codes(report)


def test_links_must_be_web_links() -> None:
    with pytest.raises(ValueError, match="is not an http"):
        BundleMetadata(algorithm="a", version="1", authors=("x",), link="javascript:alert(1)")


def test_verified_bundle_keeps_recomputed_cards(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = _packed(sweep, tmp_path, metadata)
    verified = verify_bundle(bundle, registry=sweep.registry)
    assert verified.report.ok
    assert len(verified.cards) == 4
    assert set(verified.setups) == {"tiny/room-n1-v1", "tiny/room-n2-v1"}


def test_pack_tells_runs_of_one_name_apart(tmp_path: Path, metadata: BundleMetadata) -> None:
    from report_world import make_sweep

    world = make_sweep(tmp_path / "w", fleets=(1,), runs=1, name="mrscore-sim")
    with pytest.raises(BundleError, match="holds runs of several algorithms"):
        pack(world.out, tmp_path / "a", metadata)
    with pytest.raises(BundleError, match="matches several algorithms"):
        pack(world.out, tmp_path / "a", metadata, select="mrscore-sim")
    bundle = pack(world.out, tmp_path / "a", metadata, select="frontier+probabilistic")
    manifest = BundleManifest.model_validate_json((bundle / "manifest.json").read_text())
    assert [e.run_id.split("__")[-2] for e in manifest.entries] == ["probabilistic"]


def test_missing_or_foreign_manifest(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = _packed(sweep, tmp_path, metadata)
    (bundle / "manifest.json").unlink()
    report = check_bundle(bundle, registry=sweep.registry)
    assert _codes(report) == ["manifest_missing"]
    assert "manifest.json: is missing" in report.problems[0].message
    (bundle / "manifest.json").write_text(
        json.dumps(
            {
                "kind": "scorecard",
                "spec_version": 1,
                "run_id": "r",
                "setup_id": "tiny/room-n1-v1",
                "setup_hash": "0" * 64,
                "status": "success",
                "metrics": {},
            }
        )
    )
    report = check_bundle(bundle, registry=sweep.registry)
    assert _codes(report) == ["manifest_invalid"]
    assert "is not a bundle manifest" in report.problems[0].message


def test_manifest_paths_must_be_plain_and_runlogs_listed(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = _packed(sweep, tmp_path, metadata)

    def bad_paths(d: dict) -> None:  # type: ignore[type-arg]
        d["files"][0]["path"] = "./" + d["files"][0]["path"]
        d["entries"][1]["runlog"] = "runs"

    _edit_manifest(bundle, bad_paths)
    report = check_bundle(bundle, registry=sweep.registry)
    codes = _codes(report)
    assert "unsafe_path" in codes and "file_extra" in codes
    assert any("is not a RunLog folder of the bundle" in p.message for p in report.problems)


def test_unreadable_raw_data_and_wrong_setup_in_the_runlog(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    from mrscore.leaderboard.bundle import file_sha256, write_manifest

    bundle = _packed(sweep, tmp_path, metadata)
    manifest = BundleManifest.model_validate_json((bundle / "manifest.json").read_text())
    maps = sorted((bundle / "runs").rglob("maps.parquet"))[0]
    maps.write_bytes(b"not parquet")
    runlog = sorted((bundle / "runs").rglob("runlog.json"))[1]
    meta = json.loads(runlog.read_text())
    meta["setup_id"] = "tiny/other-v1"
    runlog.write_text(json.dumps(meta))
    # A careful cheat re-hashes the files: the check must still catch the content.
    files = []
    for f in manifest.files:
        p = bundle / f.path
        files.append(
            f.model_copy(update={"sha256": file_sha256(p), "size_bytes": p.stat().st_size})
        )
    write_manifest(manifest.model_copy(update={"files": tuple(files)}), bundle)
    report = check_bundle(bundle, registry=sweep.registry)
    assert sorted(_codes(report)) == ["raw_data_invalid", "run_mismatch"]
    assert all("\n" not in p.message for p in report.problems)


def test_a_claim_of_an_unknown_metric(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = _packed(sweep, tmp_path, metadata)

    def extra(d: dict) -> None:  # type: ignore[type-arg]
        d["entries"][0]["claimed"]["happiness"] = {"value": 1.0, "version": 1, "unit": "%"}

    _edit_manifest(bundle, extra)
    report = check_bundle(bundle, registry=sweep.registry)
    assert _codes(report) == ["score_missing"]
    assert "is not a metric the scorer computes" in report.problems[0].message


def test_pack_refuses_a_file_source_and_links_in_run_folders(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    with pytest.raises(BundleError, match="is not a folder"):
        pack(sweep.out / "results.parquet", tmp_path / "x", metadata)
    copy = tmp_path / "copy"
    shutil.copytree(sweep.out, copy)
    run = sorted((copy / "runs").iterdir())[0]
    (run / "link.txt").symlink_to(tmp_path)
    with pytest.raises(BundleError, match=r"link.txt: is a symbolic link"):
        pack(copy, tmp_path / "y", metadata, select="frontier+greedy")
    assert not (tmp_path / "y").exists()


def test_pack_refuses_a_pipe_in_a_run_folder_in_one_line(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    copy = tmp_path / "copy"
    shutil.copytree(sweep.out, copy)
    run = sorted((copy / "runs").iterdir())[0]
    os.mkfifo(run / "pipe")  # copying it would wait for a writer forever
    with pytest.raises(BundleError, match=r"pipe: is not a regular file or folder") as exc:
        pack(copy, tmp_path / "y", metadata, select="frontier+greedy")
    assert "\n" not in str(exc.value)
    assert not (tmp_path / "y").exists()
