"""``mrscore run``: a real run through the command line, and bad arguments as one line, exit 1."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from mrscore.cli import main

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "runner"))
from runner_helpers import write_setup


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
    code = _main(monkeypatch, str(setup_file), "--runs", "2", "--workers", "1", "--no-progress")
    out = capsys.readouterr().out
    assert code == 0
    default_out = tmp_path / "mrscore-out" / "test__room-v1"  # the setup id, made safe
    assert (default_out / "results.parquet").is_file()
    assert "test/room-v1" in out and "nearest_frontier+greedy" in out
    assert "2 runs: 0 already done, 2 run now" in out
    assert f"results: {default_out / 'results.parquet'}" in out
    assert f"summary: {default_out / 'summary.csv'}" in out
    assert f"report:  {default_out / 'report.html'}" in out

    # Resuming a finished sweep runs nothing.
    code = _main(
        monkeypatch, str(setup_file), "--runs", "2", "--workers", "1", "--resume", "--no-progress"
    )
    assert code == 0
    assert "2 runs: 2 already done, 0 run now" in capsys.readouterr().out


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
    import re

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
