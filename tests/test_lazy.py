"""Lazy package names: imported on first use, unknown names an AttributeError."""

from __future__ import annotations

import subprocess
import sys

import pytest

import mrscore.scoring
import mrscore.spec


def test_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match=r"No mrscore.spec attribute nope"):
        _ = mrscore.spec.nope


def test_dir_lists_lazy_and_eager_names() -> None:
    names = dir(mrscore.scoring)
    assert {"score_run", "ScoreCard", "write_results"} <= set(names)
    assert names == sorted(names)


def test_a_name_imports_its_module_only_when_used() -> None:
    code = (
        "import sys, mrscore.runlog\n"
        "before = 'mrscore.runlog.io' in sys.modules\n"
        "mrscore.runlog.read_runlog\n"
        "print(before, 'mrscore.runlog.io' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True"]
