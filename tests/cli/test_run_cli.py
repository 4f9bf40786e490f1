"""``mrscore run``: a real run through the command line, and bad arguments as one line, exit 1."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest

from mrscore.cli import main

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "runner"))
from runner_helpers import write_setup, write_sweep


def _main(monkeypatch: pytest.MonkeyPatch, *args: str) -> int:
    monkeypatch.setattr(sys, "argv", ["mrscore", "run", *args])
    with pytest.raises(SystemExit) as exit_info:
        main()
    code = exit_info.value.code
    return 0 if code is None else int(code)


def test_run_prints_the_summary_and_the_paths(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    setup_file = write_setup(tmp_path / "in")
    monkeypatch.chdir(tmp_path)
    # --resume on a folder that does not exist yet simply starts the run.
    args = [str(setup_file), "--runs", "2", "--workers", "1", "--resume", "--no-progress"]
    code = _main(monkeypatch, *args)
    out = capsys.readouterr().out
    assert code == 0
    default_out = tmp_path / "mrscore-out" / "test__room-v1"  # the setup id, made safe
    assert (default_out / "results.parquet").is_file()
    assert "test/room-v1" in out and "nearest_frontier+greedy" in out
    assert "2 runs: 0 already done, 2 run now" in out
    assert f"results: {default_out / 'results.parquet'}" in out
    assert f"summary: {default_out / 'summary.csv'}" in out
    assert f"report:  {default_out / 'report.html'}" in out
    # Two runs: the report links a page per run.
    pages = sorted(p.name for p in (default_out / "runs").glob("*.html"))
    assert pages == [f"test__room-v1__nearest_frontier__greedy__r{i}.html" for i in (0, 1)]
    assert 'href="runs/test__room-v1__nearest_frontier__greedy__r1.html"' in (
        (default_out / "report.html").read_text()
    )
    stamps = [p.stat().st_mtime_ns for p in sorted(default_out.glob("runs/*/scorecard.json"))]

    # The same command again runs nothing and prints the finished summary again.
    code = _main(monkeypatch, *args)
    again = capsys.readouterr().out
    assert code == 0
    assert "2 runs: 2 already done, 0 run now" in again
    assert "nearest_frontier+greedy" in again
    assert f"report:  {default_out / 'report.html'}" in again
    assert [p.stat().st_mtime_ns for p in sorted(default_out.glob("runs/*/scorecard.json"))] == (
        stamps
    )


def test_list_prints_the_plan_of_a_subset_and_runs_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep_file = write_sweep(tmp_path / "in", sizes=(1, 2, 3, 4))
    monkeypatch.chdir(tmp_path)
    code = _main(
        monkeypatch, str(sweep_file), "--where", "n=2..3", "--runs", "2", "--seed", "40", "--list"
    )
    out = capsys.readouterr().out
    assert code == 0
    ids = [f"test__room-n{n}-v1__nearest_frontier__greedy__r{i}" for n in (2, 3) for i in (0, 1)]
    lines = [line for line in out.splitlines() if "__greedy__r" in line]
    assert [next(w for w in ids if w in line) for line in lines] == ids  # in plan order
    assert all("test/room-n" in line and "nearest_frontier" in line for line in lines)
    assert [line.split()[-2] for line in lines] == ["40", "41", "40", "41"]  # the seeds
    assert "4 runs of 2 setups (--where n=2..3) with the pybullet laser; nothing was run" in out
    assert not (tmp_path / "mrscore-out").exists()


def test_where_and_laser_through_the_command_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep_file = write_sweep(tmp_path / "in", sizes=(1, 2))
    out = tmp_path / "out"
    args = [str(sweep_file), "--where", "n=2", "--laser", "compiled", "--out", str(out)]
    code = _main(monkeypatch, *args, "--workers", "1", "--no-progress", "--no-report")
    assert code == 0, capsys.readouterr().err
    assert "1 runs: 0 already done, 1 run now, 1 successful" in capsys.readouterr().out
    plan = json.loads((out / "plan.json").read_text())
    assert plan["options"]["where"] == {"n": ["2"]}
    assert plan["options"]["laser_backend"] == "compiled"
    assert sorted(p.name for p in (out / "runs").iterdir()) == [
        "test__room-n2-v1__nearest_frontier__greedy__r0"
    ]
    # Resuming with the other backend is refused in one line.
    code = _main(monkeypatch, str(sweep_file), "--where", "n=2", "--out", str(out), "--resume")
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1
    assert "options.laser_backend = 'compiled': these runs were simulated with this" in err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--where", "size=2"], r"--where = 'size': is not an axis of this sweep; use one of n\n"),
        (["--where", "n=7"], r"--where n = '7': selects no setup; the values of n are 1, 2\n"),
        (["--where", "n=1..x"], r"--where n = '1..x': a range needs a number at each end"),
        (
            ["--laser", "gpu"],
            r"--laser = 'gpu': unknown laser backend; use one of pybullet, compiled",
        ),
    ],
)
@pytest.mark.parametrize("listing", [False, True])
def test_bad_filters_and_backends_are_one_line_and_exit_1(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    args: list[str],
    message: str,
    listing: bool,
) -> None:
    sweep_file = write_sweep(tmp_path / "in")
    extra = ["--list"] if listing else []
    code = _main(monkeypatch, str(sweep_file), "--out", str(tmp_path / "out"), *args, *extra)
    captured = capsys.readouterr()
    assert code == 1
    assert captured.err.count("\n") == 1 and captured.err.startswith("mrscore: error: ")
    assert re.search(message, captured.err), captured.err
    assert captured.out == ""
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--explorer", "nope"],
            r"--explorer = 'nope': unknown explorer; use one of .*nearest_frontier",
        ),
        (["--merger", "nope"], r"--merger = 'nope': unknown merger; use one of .*greedy"),
        (["--workers", "0"], r"--workers = 0: must be at least 1"),
        (["--runs", "0"], r"--runs = 0: must be at least 1"),
        (["--retries", "-1"], r"--retries = -1: must be 0 or more"),
        (
            ["--executor", "slurm"],
            r"--executor = 'slurm': unknown executor; use one of local, dask",
        ),
        (["--scheduler", "tcp://h:1"], r"--scheduler = 'tcp://h:1': is only used by the dask"),
    ],
)
def test_bad_arguments_are_one_line_and_exit_1(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    args: list[str],
    message: str,
) -> None:
    setup_file = write_setup(tmp_path / "in")
    code = _main(monkeypatch, str(setup_file), "--out", str(tmp_path / "out"), *args)
    err = capsys.readouterr().err
    assert code == 1
    assert err.count("\n") == 1, err
    assert err.startswith("mrscore: error: ")
    assert re.search(message, err), err
    assert not (tmp_path / "out").exists()


def test_a_missing_file_and_an_unknown_id_are_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _main(monkeypatch, str(tmp_path / "missing.yaml")) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "missing.yaml: no such setup or sweep file" in err
    assert _main(monkeypatch, "nosuch/setup-v1") == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("mrscore: error: ") and "nosuch/setup-v1" in err


def test_an_existing_results_folder_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = tmp_path / "out"
    (out / "runs" / "somerun").mkdir(parents=True)
    assert _main(monkeypatch, str(setup_file), "--out", str(out)) == 1
    err = capsys.readouterr().err
    assert err == (
        f"mrscore: error: {out}: already holds the results of a sweep and is never "
        "overwritten; add --resume to continue it, or give another --out folder\n"
    )
