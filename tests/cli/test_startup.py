"""Start-up of the command line: registering a verb imports no library (checked in a fresh
interpreter through ``sys.modules``, which is deterministic, never by timing)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

#: Modules that each take a noticeable time to import; none is needed to register a verb.
HEAVY = ("numpy", "scipy", "numba", "pyarrow", "pydantic", "rosbags", "shapely", "skimage", "yaml")


def imported_after(code: str) -> set[str]:
    """Top-level packages in ``sys.modules`` after running ``code`` in a fresh interpreter."""
    probe = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return {name.split(".")[0] for name in json.loads(out.stdout.splitlines()[-1])}


@pytest.mark.parametrize("verb", ["validate", "spec", "setups", "score"])
def test_registering_a_verb_imports_no_library(verb: str) -> None:
    loaded = imported_after(f"import mrscore.cli\nmrscore.cli._load_verbs([{verb!r}, '--help'])")
    assert "typer" in loaded  # the probe does see what was imported
    assert loaded.isdisjoint(HEAVY), sorted(loaded & set(HEAVY))


def test_a_verb_registers_only_its_own_module() -> None:
    code = "import mrscore.cli, sys\nmrscore.cli._load_verbs(['score'])\n"
    probe = code + "print(sorted(m for m in sys.modules if m.startswith('mrscore.cli.')))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "['mrscore.cli.app', 'mrscore.cli.score']"


def test_reading_a_trajectory_needs_no_scipy_pyarrow_or_numba() -> None:
    loaded = imported_after(
        "import mrscore.adapters.trajectory_files, mrscore.metrics.paths, mrscore.metrics"
    )
    assert "numpy" in loaded
    assert loaded.isdisjoint({"scipy", "pyarrow", "numba", "rosbags"})


def test_package_imports_are_lazy() -> None:
    loaded = imported_after(
        "import mrscore.metrics, mrscore.runlog, mrscore.spec, mrscore.validate, "
        "mrscore.maps.alignment, mrscore.adapters.ingest"
    )
    # pyarrow belongs to the on-disk RunLog; scipy.signal (and scipy.stats) to alignment.
    assert loaded.isdisjoint({"pyarrow", "numba", "rosbags"})
    out = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys, mrscore.scoring.foreign\n"
            "print(sorted(m for m in ('scipy.signal', 'scipy.stats', 'scipy.spatial') "
            "if m in sys.modules))",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.strip() == "[]"


def test_lazy_package_names_resolve() -> None:
    import mrscore.metrics
    import mrscore.runlog
    import mrscore.spec
    import mrscore.validate

    for package in (mrscore.metrics, mrscore.runlog, mrscore.spec, mrscore.validate):
        for name in package.__all__:
            assert getattr(package, name) is not None, (package.__name__, name)
        assert set(package.__all__) <= set(dir(package))
        with pytest.raises(AttributeError, match=r"attribute 'nope'|attribute nope"):
            package.nope  # noqa: B018


def test_help_lists_every_verb_and_a_verb_still_runs_by_name() -> None:
    out = subprocess.run(
        [sys.executable, "-c", "from mrscore.cli import main; main()", "--help"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0
    for verb in ("validate", "spec", "setups", "score"):
        assert verb in out.stdout
    # With only its own module registered, a verb is still called by its name.
    one = subprocess.run(
        [sys.executable, "-c", "from mrscore.cli import main; main()", "score", "--help"],
        capture_output=True,
        text=True,
    )
    assert one.returncode == 0 and "--trajectory" in one.stdout


@pytest.mark.parametrize("large", [False, True])
def test_scoring_files_imports_only_what_the_inputs_need(tmp_path: Path, large: bool) -> None:
    """A raster ground truth, a map and a TUM file: no geometry (shapely, scikit-image), no
    bags, no compiled scanner, no scipy (the explorable region of a small grid is filled with
    numpy), no pandas; pyarrow only for a large file (here: the threshold set to 0)."""
    from map_setup import write_map_setup

    from mrscore.adapters.map_server import write_map
    from mrscore.maps.grid import OccupancyGrid

    room = np.zeros((20, 20), np.int8)
    room[0, :] = room[-1, :] = room[:, 0] = room[:, -1] = 100
    write_map_setup(
        tmp_path, "test/room-v1", OccupancyGrid(room, 0.5, (0.0, 0.0, 0.0)), [(5.0, 5.0)], {}
    )
    write_map(OccupancyGrid(room, 0.5, (0.0, 0.0, 0.0)), tmp_path / "map.yaml")
    (tmp_path / "r.tum").write_text("".join(f"{t} {1 + t / 10} 5 0 0 0 0 1\n" for t in range(80)))
    argv = ["mrscore", "score", "--setup", str(tmp_path / "setup.yaml"), "--json"]
    argv += ["--map", str(tmp_path / "map.yaml"), "--trajectory", f"robot_0={tmp_path / 'r.tum'}"]
    code = (
        "import contextlib, io, sys\n"
        "import mrscore.adapters._scan as scan\n"
        f"scan.ARROW_AFTER_BYTES = {0 if large else 10**15}\n"
        "from mrscore.cli import main\n"
        f"sys.argv = {argv!r}\n"
        "with contextlib.redirect_stdout(io.StringIO()) as out:\n"
        "    try:\n"
        "        main()\n"
        "    except SystemExit as done:\n"
        "        assert done.code in (0, None), done.code\n"
        "assert '\"exploration_cost\": 7.9' in out.getvalue(), out.getvalue()\n"
    )
    loaded = imported_after(code)
    assert loaded.isdisjoint({"scipy", "shapely", "skimage", "rosbags", "numba", "pandas"})
    assert ("pyarrow" in loaded) == large


def test_a_command_in_a_fresh_process_prints_all_its_output(tmp_path: Path) -> None:
    """The last garbage collection is skipped at exit; what the command printed is whole."""
    from map_setup import write_map_setup

    from mrscore.adapters.map_server import write_map
    from mrscore.maps.grid import OccupancyGrid

    room = np.zeros((8, 8), np.int8)
    room[0, :] = room[-1, :] = room[:, 0] = room[:, -1] = 100
    grid = OccupancyGrid(room, 1.0, (0.0, 0.0, 0.0))
    write_map_setup(tmp_path, "test/room-v1", grid, [(3.5, 3.5)], {})
    write_map(grid, tmp_path / "map.yaml")
    args = ["score", "--setup", str(tmp_path / "setup.yaml"), "--map", str(tmp_path / "map.yaml")]
    out = subprocess.run(
        [sys.executable, "-c", "from mrscore.cli import main; main()", *args, "--json"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["metrics"]["map_completeness"] == 1.0


def test_main_registers_its_exit_hook_once(monkeypatch: pytest.MonkeyPatch) -> None:
    import atexit

    import mrscore.cli as cli

    hooks: list[object] = []
    monkeypatch.setattr(atexit, "register", hooks.append)
    monkeypatch.setattr(atexit, "unregister", lambda f: hooks.remove(f) if f in hooks else None)
    monkeypatch.setattr(cli, "_load_verbs", lambda argv=None: None)
    monkeypatch.setattr(cli, "app", lambda: None)
    cli.main()
    cli.main()
    assert hooks == [cli._skip_last_collection]


def test_results_tables_are_written_and_read_without_compute_or_datasets(tmp_path: Path) -> None:
    """Every run writes and its report reads a results table; pyarrow's compute and dataset
    modules (about 0.1 s of imports) are needed for neither."""
    path = tmp_path / "results.parquet"
    probe = (
        "import sys, pyarrow as pa\n"
        "from mrscore import _arrow\n"
        "from mrscore.scoring.results import RESULTS_SCHEMA, read_results, write_results\n"
        "empty = _arrow.table({name: [] for name in RESULTS_SCHEMA.names}, RESULTS_SCHEMA)\n"
        f"write_results(empty, {str(path)!r})\n"
        f"assert read_results({str(path)!r}).schema.equals(RESULTS_SCHEMA)\n"
        "print(sorted(m for m in ('pyarrow.compute', 'pyarrow.dataset') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    assert path.is_file()


def test_a_single_run_never_imports_pandas(tmp_path: Path) -> None:
    """pyarrow's converters import pandas wherever it is installed (about half a second);
    the tables of a run (RunLog, results, summary) are built without them."""
    pytest.importorskip("pandas")
    out = tmp_path / "out"
    code = (
        "import sys\n"
        "from mrscore.cli import main\n"
        "sys.argv = ['mrscore', 'run', 'paper2015/loop-n2-v1', '--runs', '1',"
        f" '--out', {str(out)!r}, '--no-progress']\n"
        "try:\n"
        "    main()\n"
        "except SystemExit as done:\n"
        "    assert done.code in (0, None), done.code\n"
        "import pyarrow.parquet as pq\n"
        f"assert pq.ParquetFile({str(out / 'results.parquet')!r}).read().num_rows > 0\n"
    )
    loaded = imported_after(code)
    assert {"pyarrow", "numba", "pybullet"} <= loaded  # the run did run
    assert "pandas" not in loaded
