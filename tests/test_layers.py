"""The package's layers (docs/architecture.md), checked with import-linter's layers contract
from ``pyproject.toml``: on the tree as it is, and on a copy with one deliberate violation."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def lint_imports(tree: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    script = "import sys; from importlinter.cli import lint_imports_command as c; sys.exit(c())"
    return subprocess.run(
        [sys.executable, "-c", script, "--no-cache"],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )


def test_the_layers_are_kept() -> None:
    done = lint_imports(ROOT)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "mrscore layers KEPT" in done.stdout


def test_a_core_module_importing_the_cli_breaks_the_layers(tmp_path: Path) -> None:
    tree = tmp_path / "tree"
    shutil.copytree(
        ROOT / "mrscore", tree / "mrscore", ignore=shutil.ignore_patterns("__pycache__")
    )
    shutil.copy(ROOT / "pyproject.toml", tree / "pyproject.toml")
    grid = tree / "mrscore" / "maps" / "grid.py"
    grid.write_text(grid.read_text() + "\nimport mrscore.cli.app  # a deliberate violation\n")
    done = lint_imports(tree)
    assert done.returncode == 1, done.stdout + done.stderr
    assert "mrscore layers BROKEN" in done.stdout
    assert "mrscore.maps.grid -> mrscore.cli.app" in done.stdout
