"""``mrscore leaderboard pack | check | build``: exit codes, one line per problem, --json."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from report_world import Sweep
from typer.testing import CliRunner

import mrscore.setups.registry as registry_module
from mrscore.cli import _load_verbs, app


@pytest.fixture()
def cli(sweep: Sweep, monkeypatch: pytest.MonkeyPatch) -> CliRunner:
    # The CLI checks against the default registry; point it at the tiny one.
    monkeypatch.setattr(registry_module, "default_registry", lambda: sweep.registry)
    _load_verbs()
    return CliRunner()


def _pack(cli: CliRunner, sweep: Sweep, out: Path, select: str = "frontier+greedy") -> Path:
    result = cli.invoke(
        app,
        [
            "leaderboard",
            "pack",
            str(sweep.out),
            "--out",
            str(out),
            "--algorithm",
            "Greedy",
            "--version",
            "1.2",
            "--authors",
            "A. One, B. Two",
            "--link",
            "https://example.org",
            "--hardware",
            "laptop",
            "--select",
            select,
        ],
    )
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == str(out)
    return out


def test_pack_check_build(cli: CliRunner, sweep: Sweep, tmp_path: Path) -> None:
    a = _pack(cli, sweep, tmp_path / "a.tar.gz")
    b = _pack(cli, sweep, tmp_path / "b.zip", "frontier+probabilistic")
    result = cli.invoke(app, ["leaderboard", "check", str(a)])
    assert result.exit_code == 0, result.output
    assert "ok (4 runs, 4 rescored)" in result.stdout
    result = cli.invoke(app, ["leaderboard", "check", str(a), "--json"])
    report = json.loads(result.stdout)
    assert report["ok"] is True and report["problems"] == []
    assert report["algorithm"] == "Greedy"
    result = cli.invoke(
        app,
        [
            "leaderboard",
            "build",
            str(a),
            str(b),
            "--out",
            str(tmp_path / "site"),
            "--baselines",
            str(sweep.out / "results.parquet"),
        ],
    )
    assert result.exit_code == 0, result.output
    assert result.stdout.strip().endswith("index.html")


def test_check_failure_prints_one_line_per_problem(
    cli: CliRunner, sweep: Sweep, tmp_path: Path
) -> None:
    a = _pack(cli, sweep, tmp_path / "a")
    (a / "junk.bin").write_bytes(b"1")
    next((a / "runs").rglob("maps.parquet")).write_bytes(b"x")
    result = cli.invoke(app, ["leaderboard", "check", str(a), "--min-runs", "3"])
    assert result.exit_code == 1
    lines = result.stderr.strip().splitlines()
    codes = sorted(line.split(":", 1)[0] for line in lines)
    assert codes == ["file_extra", "size_mismatch", "too_few_runs", "too_few_runs"]
    result = cli.invoke(app, ["leaderboard", "check", str(a), "--json"])
    assert result.exit_code == 1
    assert json.loads(result.stdout)["ok"] is False


def test_build_reports_refused_bundles(cli: CliRunner, sweep: Sweep, tmp_path: Path) -> None:
    a = _pack(cli, sweep, tmp_path / "a")
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "manifest.json").write_text("{not json")
    result = cli.invoke(
        app, ["leaderboard", "build", str(a), str(broken), "--out", str(tmp_path / "site")]
    )
    assert result.exit_code == 1
    assert result.stderr.startswith("refused broken: ")
    assert (tmp_path / "site" / "index.html").is_file()


def test_bad_metadata_is_one_error(cli: CliRunner, sweep: Sweep, tmp_path: Path) -> None:
    from mrscore.errors import MrscoreError

    result = cli.invoke(
        app,
        [
            "leaderboard",
            "pack",
            str(sweep.out),
            "--out",
            str(tmp_path / "x"),
            "--algorithm",
            "A",
            "--version",
            "1",
            "--authors",
            "A",
            "--link",
            "javascript:alert(1)",
            "--select",
            "frontier+greedy",
        ],
    )
    assert result.exit_code != 0
    assert isinstance(result.exception, MrscoreError)
    assert "is not an http(s) URL" in str(result.exception)
    assert "\n" not in str(result.exception)
