"""``mrscore run``: a real run through the command line, bad arguments and output folders that
cannot be written (read-only, full disk) as one line and exit 1, and the command that continues
an interrupted run."""

from __future__ import annotations

import json
import os
import re
import shlex
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

from mrscore.cli import main
from mrscore.scoring.results import read_results

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "runner"))
from runner_helpers import wait_for, write_setup, write_sweep
from unprivileged import read_only, require_mode_bits, run_unprivileged


def _main(monkeypatch: pytest.MonkeyPatch, *args: str) -> int:
    monkeypatch.setattr(sys, "argv", ["mrscore", "run", *args])
    with pytest.raises(SystemExit) as exit_info:
        main()
    code = exit_info.value.code
    return 0 if code is None else int(code)


def test_the_continue_command_repeats_every_option_given_and_no_default() -> None:
    from mrscore.cli.run import continue_command
    from mrscore.runner import RunOptions

    assert continue_command("test/room-v1", RunOptions()) == "mrscore run test/room-v1 --resume"
    given = RunOptions(
        out_dir=Path("my out"), explorers=["a", "b"], mergers=["m"], runs=3, seed=7,
        where=["n=1..4", "terrain=maze"], executor="dask", workers=4,
        scheduler="tcp://h:8786", retries=0, max_wall_s=30.0, laser_backend="compiled",
        progress=False, report=False, resume=True,
    )
    assert continue_command("s.yaml", given) == (
        "mrscore run s.yaml --explorer a --explorer b --merger m --runs 3 --seed 7 "
        "--where n=1..4 --where terrain=maze --laser compiled --executor dask --workers 4 "
        "--scheduler tcp://h:8786 --retries 0 --max-wall-s 30.0 --out 'my out' --no-report "
        "--no-progress --resume"
    )
    # --extend resumes too: it is repeated instead of --resume.
    assert continue_command("s.yaml", RunOptions(runs=5, extend=True)) == (
        "mrscore run s.yaml --runs 5 --extend"
    )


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
    # What a finished run leaves: its results, nothing of its own machinery (no lock file).
    assert sorted(p.name for p in default_out.iterdir()) == [
        "plan.json", "report.html", "results.parquet", "runs", "summary.csv"
    ]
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
    args = [str(sweep_file), "--where", "n=2", "--laser", "pybullet", "--out", str(out)]
    code = _main(monkeypatch, *args, "--workers", "1", "--no-progress", "--no-report")
    assert code == 0, capsys.readouterr().err
    assert "1 runs: 0 already done, 1 run now, 1 successful" in capsys.readouterr().out
    plan = json.loads((out / "plan.json").read_text())
    assert plan["options"]["where"] == {"n": ["2"]}
    assert plan["options"]["laser_backend"] == "pybullet"
    assert sorted(p.name for p in (out / "runs").iterdir()) == [
        "test__room-n2-v1__nearest_frontier__greedy__r0"
    ]
    # The compiled caster of earlier versions is refused in one line that says why.
    code = _main(monkeypatch, *args[:-4], "--laser", "compiled", "--out", str(out), "--resume")
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1
    assert "--laser = 'compiled': the compiled caster is a test oracle, not a caster of runs" in err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--where", "size=2"], r"--where = 'size': is not an axis of this sweep; use one of n\n"),
        (["--where", "n=7"], r"--where n = '7': selects no setup; the values of n are 1, 2\n"),
        (["--where", "n=1..x"], r"--where n = '1..x': a range needs a number at each end"),
        (
            ["--laser", "gpu"],
            r"--laser = 'gpu': unknown laser backend; use one of pybullet\n",
        ),
        (["--laser", "compiled"], r"--laser = 'compiled': the compiled caster is a test oracle"),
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


# --------------------------------------------------------------------------- output folders


def _cli(*args: str | Path) -> list[str]:
    return [sys.executable, "-m", "mrscore", "run", *map(str, args)]


def _denied(folder: Path) -> str:
    return (
        f"mrscore: error: {folder}: cannot be written (Permission denied); give --out a "
        "folder you can write, or change its permissions\n"
    )


@pytest.fixture
def read_only_folder(tmp_path: Path) -> Iterator[Path]:
    folder = read_only(tmp_path / "ro")
    require_mode_bits(folder)
    yield folder
    folder.chmod(0o755)


@pytest.mark.parametrize("where", ["the folder", "a new folder in it", "the working folder"])
def test_a_read_only_output_folder_is_one_line_and_exit_1(
    tmp_path: Path, read_only_folder: Path, where: str
) -> None:
    setup_file = write_setup(tmp_path / "in")
    if where == "the working folder":  # the default mrscore-out/<id> would go there
        proc = run_unprivileged(_cli(setup_file, "--workers", "1"), cwd=read_only_folder)
    else:
        out = read_only_folder if where == "the folder" else read_only_folder / "new" / "out"
        proc = run_unprivileged(_cli(setup_file, "--out", out, "--workers", "1"))
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr == _denied(read_only_folder)
    assert proc.stdout == ""
    assert list(read_only_folder.iterdir()) == []


def test_resuming_a_read_only_sweep_is_one_line_and_changes_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = tmp_path / "out"
    args = [str(setup_file), "--out", str(out), "--workers", "1", "--no-report", "--no-progress"]
    assert _main(monkeypatch, *args) == 0
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*")}
    read_only(out)
    try:
        require_mode_bits(out)
        proc = run_unprivileged(_cli(setup_file, "--out", out, "--workers", "1", "--resume"))
        assert proc.returncode == 1, proc.stderr
        assert proc.stderr == _denied(out)
        assert {p: p.stat().st_mtime_ns for p in out.rglob("*")} == before
    finally:
        out.chmod(0o755)


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Path]:
    """A real file system of 1 MiB (tmpfs), mounted for the test."""
    if not sys.platform.startswith("linux"):
        pytest.skip("a small file system is mounted with Linux tmpfs")
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    disk = tmp_path / "disk"
    disk.mkdir()
    mount = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(disk)],
        capture_output=True,
        text=True,
        check=False,
    )
    if mount.returncode != 0:
        pytest.skip(f"mounting a tmpfs is not permitted here: {mount.stderr.strip()}")
    try:
        yield disk
    finally:
        # Lazy: detached even while a failed test still holds a file open on it.
        subprocess.run(["umount", "--lazy", str(disk)], check=True)


def _fill(disk: Path, leave: int) -> Path:
    """Fill ``disk`` up to ``leave`` free bytes with a file; returns the file."""
    stat = os.statvfs(disk)
    filler = disk / "filler"
    filler.write_bytes(b"\0" * (stat.f_bavail * stat.f_frsize - leave))
    return filler


def _hidden(folder: Path) -> list[str]:
    """Names under ``folder`` that belong to no result: hidden or temporary files."""
    return sorted(
        str(p.relative_to(folder))
        for p in folder.rglob("*")
        if p.name.startswith(".") or p.name.endswith(".tmp")
    )


def test_a_full_disk_is_one_line_and_the_printed_command_completes_the_run(
    small_disk: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    setup_file = write_setup(tmp_path / "in")
    out = small_disk / "out"
    # Room for the plan, not for a run.
    filler = _fill(small_disk, leave=16 * 1024)
    code = _main(monkeypatch, str(setup_file), "--runs", "2", "--out", str(out),
                 "--workers", "1", "--no-progress", "--no-report")
    err = capsys.readouterr().err
    assert code == 1
    match = re.fullmatch(
        rf"mrscore: error: {re.escape(str(out))}: cannot be written \(No space left on "
        r"device\); free some space on it \(or give another --out\), then continue with: "
        r"(mrscore run .*)\n",
        err,
    )
    assert match, err
    # Nothing half-written: no temporary or staging file, the plan whole.
    assert _hidden(out) == []
    assert [r["run_id"] for r in json.loads((out / "plan.json").read_text())["runs"]] == [
        f"test__room-v1__nearest_frontier__greedy__r{i}" for i in (0, 1)
    ]
    # What a SIGKILL during a write leaves: a staging folder, a RunLog writer's temporary
    # folder beside it, a replaced run's trash folder.
    stale = [
        out / "runs" / ".staging-test__room-v1__nearest_frontier__greedy__r0-a1-0badc0",
        out / "runs" / "..staging-test__room-v1__nearest_frontier__greedy__r0-a1-0badc0.x1.tmp",
        out / "runs" / ".trash-.staging-test__room-v1__nearest_frontier__greedy__r1-a1-0badc0",
    ]
    filler.unlink()
    for folder in stale:
        folder.mkdir(parents=True)
        (folder / "maps.parquet").write_bytes(b"PAR1")

    command = shlex.split(match.group(1))
    assert command[:3] == ["mrscore", "run", str(setup_file)] and command[-1] == "--resume"
    code = _main(monkeypatch, *command[2:])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "2 runs: 0 already done, 2 run now, 2 successful" in captured.out
    assert sorted(p.name for p in (out / "runs").iterdir()) == [
        f"test__room-v1__nearest_frontier__greedy__r{i}" for i in (0, 1)
    ]
    assert _hidden(out) == []  # the stale folders are gone, and no lock file stays
    assert len(set(read_results(out / "results.parquet").column("run_id").to_pylist())) == 2


def _slow_sweep(folder: Path) -> Path:
    """A sweep of the tiny room whose runs go to a 30 s timeout (a second or two each) and
    whose protocol asks for 5 runs."""
    sweep_file = write_sweep(folder, sizes=(1, 2), timeout_s=30.0)
    doc = yaml.safe_load(sweep_file.read_text())
    doc["base"]["protocol"]["target_explored_fraction"] = 0.999
    doc["base"]["protocol"]["runs"] = 5
    sweep_file.write_text(yaml.safe_dump(doc))
    return sweep_file


def test_an_interrupted_run_prints_the_whole_command_and_a_changed_run_count_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep_file = _slow_sweep(tmp_path / "in")
    out = tmp_path / "out"
    given = ["--runs", "3", "--where", "n=1", "--workers", "1", "--out", str(out),
             "--no-report", "--no-progress"]
    proc = subprocess.Popen(
        _cli(sweep_file, *given), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    try:
        wait_for(lambda: list(out.glob("runs/*/scorecard.json")), "a run finishing", proc=proc)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate()
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == 130
    printed = shlex.join(["mrscore", "run", str(sweep_file), *given, "--resume"])
    assert err == f"mrscore: interrupted; finished runs are kept, continue with: {printed}\n"
    assert not (out / ".lock").exists()
    finished = len(list(out.glob("runs/*/scorecard.json")))
    assert 1 <= finished < 3

    # Resuming without --runs would plan the protocol's 5 runs: refused, in one line.
    code = _main(monkeypatch, str(sweep_file), "--where", "n=1", "--out", str(out), "--resume")
    err = capsys.readouterr().err
    assert code == 1
    assert err == (
        f"mrscore: error: {out / 'plan.json'}: runs per setup and algorithm = 3: these runs "
        "were planned with 3 runs of each setup and algorithm, now 5; resume with --runs 3, "
        "or add --extend to grow the folder's plan to 5 runs (finished runs are kept)\n"
    )
    # The printed command finishes the three runs, and no more.
    code = _main(monkeypatch, *shlex.split(printed)[2:])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert f"3 runs: {finished} already done, {3 - finished} run now" in captured.out
    assert len(list(out.glob("runs/*/scorecard.json"))) == 3

    # --extend grows the plan to the protocol's five runs, keeping the three.
    code = _main(monkeypatch, str(sweep_file), "--where", "n=1", "--out", str(out),
                 "--workers", "1", "--no-report", "--no-progress", "--extend")
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "5 runs: 3 already done, 2 run now" in captured.out
