"""RunOptions, the keywords run() took before it, and the notes a sweep prints on stderr."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import pyarrow as pa
import pytest
from runner_helpers import seed_task, write_setup

from mrscore.errors import MrscoreError
from mrscore.runner import RunOptions, run
from mrscore.scoring.results import read_results

QUIET: dict[str, Any] = {"workers": 1, "progress": False, "report": False}


def _sorted(table: pa.Table) -> list[dict[str, Any]]:
    return sorted(table.to_pylist(), key=lambda r: (r["run_id"], r["metric"]))


def test_lists_are_kept_as_tuples_and_an_empty_list_as_not_given() -> None:
    options = RunOptions(
        out_dir="out",  # type: ignore[arg-type]  # a text path, as older callers give it
        explorers=["nearest_frontier", "random"],
        mergers=[],
        where=["n=1..4"],
    )
    assert options.explorers == ("nearest_frontier", "random")
    assert options.mergers is None
    assert options.where == ("n=1..4",)
    assert options.out_dir == Path("out")
    same = RunOptions(
        out_dir=Path("out"), explorers=("nearest_frontier", "random"), where=("n=1..4",)
    )
    assert options == same and hash(options) == hash(same)


def test_the_defaults_are_those_of_mrscore_run() -> None:
    options = RunOptions()
    assert (options.executor, options.retries, options.laser_backend) == ("local", 2, "pybullet")
    assert options.progress and options.report
    assert not options.resuming
    assert RunOptions(extend=True).resuming and RunOptions(resume=True).resuming


def test_check_refuses_what_no_run_could_use() -> None:
    RunOptions(retries=0, laser_backend="pybullet").check()
    with pytest.raises(MrscoreError, match=r"^--laser = 'compiled': the compiled caster is a test"):
        RunOptions(laser_backend="compiled").check()
    with pytest.raises(MrscoreError, match=r"^--retries = -1: must be 0 or more; give --retries"):
        RunOptions(retries=-1).check()
    with pytest.raises(
        MrscoreError,
        match=r"^--laser = 'optix': unknown laser backend; use one of pybullet$",
    ):
        RunOptions(laser_backend="optix").check()


def test_the_old_keywords_run_the_same_runs_with_a_deprecation_warning(tmp_path: Path) -> None:
    setup_file = str(write_setup(tmp_path / "in"))
    with pytest.warns(DeprecationWarning, match=r"pass the options as one RunOptions"):
        old = run(setup_file, out_dir=tmp_path / "old", runs=2, task=seed_task, **QUIET)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        new = run(setup_file, RunOptions(out_dir=tmp_path / "new", runs=2, **QUIET), task=seed_task)
    assert (old.planned, old.executed) == (new.planned, new.executed) == (2, 2)
    assert _sorted(read_results(old.results_path)) == _sorted(read_results(new.results_path))


def test_a_keyword_overrides_the_field_of_the_options(tmp_path: Path) -> None:
    setup_file = str(write_setup(tmp_path / "in"))
    options = RunOptions(out_dir=tmp_path / "out", runs=1, **QUIET)
    with pytest.warns(DeprecationWarning):
        summary = run(setup_file, options, runs=3, task=seed_task)
    assert summary.planned == 3
    assert options.runs == 1  # frozen: the caller's options are not changed


def test_an_unknown_keyword_is_refused_before_anything_is_written(tmp_path: Path) -> None:
    setup_file = str(write_setup(tmp_path / "in"))
    with pytest.raises(TypeError, match=r"^run\(\) got an unexpected keyword argument 'out'$"):
        run(setup_file, out=tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_the_start_and_resume_notes_go_to_stderr_only_with_progress(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    setup_file = str(write_setup(tmp_path / "in"))
    out = tmp_path / "out"
    shown = {**QUIET, "progress": True}
    run(setup_file, RunOptions(out_dir=out, runs=1, **shown), task=seed_task)
    first = capsys.readouterr()
    assert "running 1 runs in this process" in first.err
    assert "running" not in first.out

    run(setup_file, RunOptions(out_dir=out, runs=3, extend=True, **shown), task=seed_task)
    assert "resuming: 1 of 3 runs already finished, 2 to run" in capsys.readouterr().err

    run(setup_file, RunOptions(out_dir=out, runs=3, resume=True, **QUIET), task=seed_task)
    assert capsys.readouterr().err == ""


def test_the_names_sweep_held_are_still_importable_from_it() -> None:
    from mrscore.runner import display, execution, options, reference, sweep

    moved = {
        "LASER_BACKENDS": options,
        "check_laser_backend": options,
        "RunOptions": options,
        "ResolvedReference": reference,
        "PlannedSweep": reference,
        "resolve_reference": reference,
        "default_out_dir": reference,
        "plan_sweep": reference,
        "stdout_console": display,
        "RESULTS_EVERY_S": execution,
    }
    for name, home in moved.items():
        assert getattr(sweep, name) is getattr(home, name), name
        assert name in sweep.__all__, name
