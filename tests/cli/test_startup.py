"""Start-up of the command line: registering a verb imports no library (checked in a fresh
interpreter through ``sys.modules``, which is deterministic, never by timing)."""

from __future__ import annotations

import json
import subprocess
import sys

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
            "import sys, mrscore.adapters.foreign\n"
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
        with pytest.raises(AttributeError, match="has no attribute 'nope'"):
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
