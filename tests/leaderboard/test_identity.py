"""What ``check`` guarantees about run identity and seeds: a run counted twice is refused
however it was copied, simulated runs must be the protocol's (run index and seed), foreign logs
are exempt from seeds and counted as such; and the score comparison's boundaries."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path
from typing import Any

import pytest
import yaml
from report_world import GEOMETRY, Sweep, make_runlog, setup_doc
from typer.testing import CliRunner

import mrscore.setups.registry as registry_module
from mrscore.cli import _load_verbs, app
from mrscore.leaderboard.bundle import (
    BundleManifest,
    BundleMetadata,
    check_bundle,
    file_sha256,
    pack,
    write_manifest,
)
from mrscore.runlog.model import RunLog
from mrscore.setups.registry import SetupDatabase

NOISY = "tiny/noisy-n1-v1"
SEEDED = "tiny/seeded-n1-v1"


@pytest.fixture(scope="module")
def registry(tmp_path_factory: pytest.TempPathFactory) -> SetupDatabase:
    """Three one-robot setups of the tiny room: noise-free with 5 runs, noisy (the seed
    changes every run), and one listing its own seeds."""
    root = tmp_path_factory.mktemp("registry")
    (root / "room.geometry.yaml").write_text(yaml.safe_dump(GEOMETRY))
    plain = setup_doc("room", 1, runs=5)
    noisy = setup_doc("noisy", 1, runs=5)
    noisy["robot_types"][0]["laser"]["range_noise_std_m"] = 0.01  # type: ignore[index]
    seeded = setup_doc("seeded", 1, runs=2)
    seeded["protocol"]["seeds"] = [11, 12]  # type: ignore[index]
    for name, doc in (("room", plain), ("noisy", noisy), ("seeded", seeded)):
        (root / f"{name}.yaml").write_text(yaml.safe_dump(doc))
    return SetupDatabase(root)


@pytest.fixture()
def cli(registry: SetupDatabase, monkeypatch: pytest.MonkeyPatch) -> CliRunner:
    monkeypatch.setattr(registry_module, "default_registry", lambda: registry)
    _load_verbs()
    return CliRunner()


def _with(log: RunLog, **meta: Any) -> RunLog:
    return dataclasses.replace(log, meta=log.meta.model_copy(update=meta))


def _run_folder(out: Path, registry: SetupDatabase, logs: list[RunLog]) -> Path:
    """A ``mrscore run``-shaped folder of the given RunLogs, scored by the library."""
    from mrscore.runlog.io import write_runlog
    from mrscore.scoring.score import score_run, write_scorecard

    for log in logs:
        run_dir = out / "runs" / log.meta.run_id
        write_runlog(log, run_dir)
        write_scorecard(score_run(log, registry.get(log.meta.setup_id)),
                        run_dir / "scorecard.json")
    return out


def _runs(registry: SetupDatabase, setup_id: str, indices: range) -> list[RunLog]:
    setup = registry.get(setup_id)
    return [make_runlog(setup, explorer="frontier", merger="greedy", run_index=i)
            for i in indices]


def _bundle(tmp_path: Path, registry: SetupDatabase, logs: list[RunLog], name: str = "b") -> Path:
    meta = BundleMetadata(algorithm="A", version="1", authors=("X",))
    return pack(_run_folder(tmp_path / f"{name}-src", registry, logs), tmp_path / name, meta)


def _relist(bundle: Path, entries: list[dict[str, Any]]) -> None:
    """Rewrite the manifest with ``entries`` and every file re-hashed (a careful cheat)."""
    manifest = BundleManifest.model_validate_json((bundle / "manifest.json").read_text())
    files = [
        {"path": p.relative_to(bundle).as_posix(), "sha256": file_sha256(p),
         "size_bytes": p.stat().st_size}
        for p in sorted(bundle.rglob("*")) if p.is_file() and p.name != "manifest.json"
    ]
    data = manifest.model_dump(mode="json") | {"entries": entries, "files": files}
    write_manifest(BundleManifest.model_validate(data), bundle)


def _entries(bundle: Path) -> list[dict[str, Any]]:
    entries: list[dict[str, Any]] = json.loads((bundle / "manifest.json").read_text())["entries"]
    return entries


def _codes(report: Any) -> list[str]:
    return [p.code for p in report.problems]


# --------------------------------------------------------------------------- one run, five times


def test_one_entry_listed_five_times_is_refused(
    cli: CliRunner, registry: SetupDatabase, tmp_path: Path
) -> None:
    bundle = _bundle(tmp_path, registry, _runs(registry, "tiny/room-n1-v1", range(1)))
    (entry,) = _entries(bundle)
    _relist(bundle, [entry | {"run_id": f"copy{k}"} for k in range(5)])
    result = cli.invoke(app, ["leaderboard", "check", str(bundle)])
    assert result.exit_code == 1
    assert "ok (" not in result.stdout
    lines = result.stderr.strip().splitlines()
    assert [line.split(":", 1)[0] for line in lines] == ["duplicate_run"] * 4
    assert "entries[copy1]" in lines[0] and "is run 'copy0' again" in lines[0]
    assert "seed 1000 and run index 0" in lines[0]


def test_one_folder_copied_five_times_is_refused(
    cli: CliRunner, registry: SetupDatabase, tmp_path: Path
) -> None:
    bundle = _bundle(tmp_path, registry, _runs(registry, "tiny/room-n1-v1", range(1)))
    (entry,) = _entries(bundle)
    for k in range(1, 5):
        shutil.copytree(bundle / entry["runlog"], bundle / "runs" / f"copy{k}")
    entries = [entry] + [entry | {"run_id": f"copy{k}", "runlog": f"runs/copy{k}"}
                         for k in range(1, 5)]
    _relist(bundle, entries)
    result = cli.invoke(app, ["leaderboard", "check", str(bundle)])
    assert result.exit_code == 1
    codes = [line.split(":", 1)[0] for line in result.stderr.strip().splitlines()]
    assert codes == ["duplicate_run"] * 4
    # ... and the site refuses it rather than publishing five successes.
    good = _bundle(tmp_path, registry, _runs(registry, "tiny/room-n1-v1", range(5)), "good")
    result = cli.invoke(app, ["leaderboard", "build", str(good), str(bundle),
                              "--out", str(tmp_path / "site")])
    assert result.exit_code == 1
    site = json.loads((tmp_path / "site" / "site.json").read_text())
    assert [s["check"]["runs"] for s in site["submissions"]] == [5]
    assert [r["bundle"] for r in site["refused"]] == ["b"]
    assert "is run" in site["refused"][0]["problems"][0]


def test_a_copy_given_the_next_seeds_is_refused_on_a_noisy_setup(
    registry: SetupDatabase, tmp_path: Path
) -> None:
    # The careful cheat: every copy gets its own run id, run index and protocol seed in
    # runlog.json. With noise, another seed cannot give the same data.
    bundle = _bundle(tmp_path, registry, _runs(registry, NOISY, range(1)))
    (entry,) = _entries(bundle)
    entries = [entry]
    for k in range(1, 5):
        folder = bundle / "runs" / f"copy{k}"
        shutil.copytree(bundle / entry["runlog"], folder)
        meta = json.loads((folder / "runlog.json").read_text())
        meta.update(run_id=f"copy{k}", run_index=k, seed=1000 + k)
        (folder / "runlog.json").write_text(json.dumps(meta))
        entries.append(entry | {"run_id": f"copy{k}", "runlog": f"runs/copy{k}"})
    _relist(bundle, entries)
    report = check_bundle(bundle, registry=registry)
    assert _codes(report) == ["duplicate_run"] * 4
    assert "the same data files" in report.problems[0].message


def test_the_same_trajectories_under_another_map_are_refused_on_a_noisy_setup(
    registry: SetupDatabase, tmp_path: Path
) -> None:
    from mrscore.runlog.model import InMemoryMaps, MapSnapshot

    (log,) = _runs(registry, NOISY, range(1))
    snaps = [log.maps.snapshot(r, 0) for r in log.maps.robots()]
    data = snaps[0].grid.data.copy()
    data[5, 5] = 100 - data[5, 5]
    other_snaps = [MapSnapshot(s.t_s, s.robot, dataclasses.replace(s.grid, data=data.copy()),
                               s.first_known_s) for s in snaps]
    other = dataclasses.replace(
        _with(log, run_id="other", run_index=1, seed=1001), maps=InMemoryMaps(other_snaps))
    bundle = _bundle(tmp_path, registry, [log, other])
    report = check_bundle(bundle, registry=registry, min_runs=2)
    assert _codes(report) == ["duplicate_run"]
    assert "the same trajectories" in report.problems[0].message


def test_identical_data_under_distinct_seeds_passes_on_a_noise_free_setup(
    registry: SetupDatabase, tmp_path: Path
) -> None:
    # Without noise a deterministic algorithm repeats itself under every seed: such runs are
    # the protocol's runs, not copies (what the simulator gives on the tiny room).
    (log,) = _runs(registry, "tiny/room-n1-v1", range(1))
    twins = [_with(log, run_id=f"r{k}", run_index=k, seed=1000 + k) for k in range(5)]
    report = check_bundle(_bundle(tmp_path, registry, twins), registry=registry)
    assert report.problems == []
    assert report.ok and report.runs_rescored == 5


# --------------------------------------------------------------------------- seeds


@pytest.mark.parametrize(
    ("setup_id", "index", "seed", "field", "said"),
    [
        ("tiny/room-n1-v1", 0, 7, "seed = 7", "is not the protocol's seed 1000 of run 0"),
        ("tiny/room-n1-v1", 3, 1000, "seed = 1000", "is not the protocol's seed 1003 of run 3"),
        ("tiny/room-n1-v1", 0, None, "seed", "is not the protocol's seed 1000"),
        ("tiny/room-n1-v1", 5, 1005, "run_index = 5", "is not one of the 5 runs"),
        ("tiny/room-n1-v1", None, 1000, "run_index", "is not one of the 5 runs"),
        (SEEDED, 1, 1001, "seed = 1001", "is not the protocol's seed 12 of run 1"),
    ],
)
def test_a_simulated_run_must_use_the_protocols_seed(
    registry: SetupDatabase,
    tmp_path: Path,
    setup_id: str,
    index: int | None,
    seed: int | None,
    field: str,
    said: str,
) -> None:
    (log,) = _runs(registry, setup_id, range(1))
    bundle = _bundle(tmp_path, registry, [_with(log, run_index=index, seed=seed)])
    report = check_bundle(bundle, registry=registry, min_runs=1)
    assert _codes(report) == ["seed_mismatch"]
    msg = report.problems[0].message
    assert f"runlog.json: {field}: {said}" in msg and "\n" not in msg


def test_listed_seeds_pass_and_many_seeds_need_a_stated_minimum(
    registry: SetupDatabase, tmp_path: Path
) -> None:
    logs = [_with(log, seed=11 + log.meta.run_index)
            for log in _runs(registry, SEEDED, range(2))]
    assert check_bundle(_bundle(tmp_path, registry, logs), registry=registry).ok
    # Run indices beyond the protocol's runs are refused, unless --min-runs asks for more.
    logs = _runs(registry, "tiny/room-n1-v1", range(7))
    bundle = _bundle(tmp_path, registry, logs, "seven")
    report = check_bundle(bundle, registry=registry)
    assert _codes(report) == ["seed_mismatch"] * 2
    assert check_bundle(bundle, registry=registry, min_runs=7).ok


def test_check_cli_states_foreign_runs_have_no_seed(
    cli: CliRunner, sweep: Sweep, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from test_foreign import _foreign_bundle

    monkeypatch.setattr(registry_module, "default_registry", lambda: sweep.registry)
    bundle = _foreign_bundle(sweep, tmp_path / "f")
    result = cli.invoke(app, ["leaderboard", "check", str(bundle)])
    assert result.exit_code == 0, result.output
    assert "ok (2 runs, 2 rescored, 2 of foreign logs: no seed)" in result.stdout
    result = cli.invoke(app, ["leaderboard", "check", str(bundle), "--json"])
    assert json.loads(result.stdout)["runs_foreign"] == 2


# --------------------------------------------------------------------------- score comparison


def _claim_edit(bundle: Path, run: int, metric: str, value: float | None) -> None:
    path = bundle / "manifest.json"
    data = json.loads(path.read_text())
    data["entries"][run]["claimed"][metric]["value"] = value
    path.write_text(json.dumps(data))


@pytest.mark.parametrize(
    ("factor", "ok"),
    [(1 + 1e-7, False), (1 - 1e-7, False), (1 + 1e-12, True), (1 - 1e-12, True)],
)
def test_claims_must_agree_to_a_relative_1e_9(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata, factor: float, ok: bool
) -> None:
    bundle = pack(sweep.out, tmp_path / "b", metadata, select="frontier+greedy")
    true = sweep.cards[0].metrics["exploration_cost"].value
    assert true is not None and true > 1  # a value where relative and absolute differ
    _claim_edit(bundle, 0, "exploration_cost", true * factor)
    report = check_bundle(bundle, registry=sweep.registry)
    assert report.ok is ok
    assert _codes(report) == ([] if ok else ["score_mismatch"])


def test_a_null_claim_against_a_value_fails(
    sweep: Sweep, tmp_path: Path, metadata: BundleMetadata
) -> None:
    bundle = pack(sweep.out, tmp_path / "b", metadata, select="frontier+greedy")
    _claim_edit(bundle, 0, "exploration_time", None)
    report = check_bundle(bundle, registry=sweep.registry)
    assert _codes(report) == ["score_mismatch"]
    msg = report.problems[0].message
    assert "claimed.exploration_time.value: differs from the value recomputed" in msg
    true = sweep.cards[0].metrics["exploration_time"].value
    assert true is not None
    assert msg.endswith(f"raw logs, {true!r}; claim the scores 'mrscore score' computes")


def test_a_value_claimed_for_an_undefined_score_fails(sweep: Sweep, tmp_path: Path) -> None:
    from test_foreign import _foreign_bundle

    # Foreign logs without a trajectory: the scorer cannot compute the path metrics.
    bundle = _foreign_bundle(sweep, tmp_path / "f")
    entries = _entries(bundle)
    for e in entries:
        e["foreign"]["trajectories"] = []
        e["claimed"] = {k: v for k, v in e["claimed"].items() if not k.startswith("robot_")}
    for p in (bundle / "logs").rglob("*.tum"):
        p.unlink()
    _relist(bundle, entries)
    from mrscore.leaderboard.bundle import verify_bundle

    card = next(iter(verify_bundle(bundle, registry=sweep.registry).cards.values()), None)
    report = check_bundle(bundle, registry=sweep.registry)
    undefined = [p for p in report.problems if "claimed.exploration_cost.value" in p.message]
    assert card is None  # the check failed, so no card is kept ...
    assert [p.code for p in undefined] == ["score_mismatch"] * 2  # ... because of these
    assert "recomputed from the raw logs, None" in undefined[0].message
    # A null claim for it passes.
    for e in entries:
        for name in ("exploration_cost", "exploration_efficiency"):
            e["claimed"][name]["value"] = None
    _relist(bundle, entries)
    report = check_bundle(bundle, registry=sweep.registry)
    assert [p for p in report.problems if p.code == "score_mismatch"] == [], report.problems


def test_null_and_nan_claims_equal_only_themselves() -> None:
    from mrscore.leaderboard.rescore import same_score

    assert same_score(None, None) and same_score(float("nan"), float("nan"))
    assert not same_score(None, 1.0) and not same_score(1.0, None)
    assert not same_score(None, 0.0) and not same_score(0.0, None)
    assert not same_score(float("nan"), 1.0) and not same_score(1.0, float("nan"))
    assert same_score(0.0, 1e-13) and not same_score(0.0, 1e-11)


# --------------------------------------------------------------------------- foreign copies


def test_foreign_logs_listed_twice_or_with_the_same_trajectories_are_refused(
    sweep: Sweep, tmp_path: Path
) -> None:
    from test_foreign import _foreign_bundle

    bundle = _foreign_bundle(sweep, tmp_path / "f")
    first, second = _entries(bundle)
    _relist(bundle, [first, second, first | {"run_id": "again"}])
    report = check_bundle(bundle, registry=sweep.registry)
    assert _codes(report) == ["duplicate_run"]
    assert "entries[again]" in report.problems[0].message
    assert "is run 'r0' again (the same data files, foreign logs)" in report.problems[0].message
    # The same trajectory file under the other run's map: the same trajectories.
    shutil.copyfile(bundle / "logs" / "r0" / "robot_0.tum", bundle / "logs" / "r1" / "robot_0.tum")
    _relist(bundle, [first, second])
    report = check_bundle(bundle, registry=sweep.registry)
    dup = [p for p in report.problems if p.code == "duplicate_run"]
    assert len(dup) == 1 and "entries[r1]" in dup[0].message
    assert "(the same trajectories, foreign logs)" in dup[0].message
    # (The path is as long as r1's own was, so r1's claims still hold: only the copy shows.)
    assert _codes(report) == ["duplicate_run"]


def test_a_runlog_converted_from_foreign_logs_is_not_a_simulated_run(
    registry: SetupDatabase, tmp_path: Path
) -> None:
    (log,) = _runs(registry, "tiny/room-n1-v1", range(1))
    bundle = _bundle(tmp_path, registry, [_with(log, status="foreign", seed=None)])
    report = check_bundle(bundle, registry=registry, min_runs=1)
    assert _codes(report) == ["seed_mismatch"]
    assert "runlog.json: status = 'foreign': is a RunLog converted from foreign logs" in (
        report.problems[0].message)
