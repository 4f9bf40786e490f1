"""The RL-library example compiles, and its spaces-and-rollout part runs without the library."""

from __future__ import annotations

import importlib.util
import py_compile
import runpy
import sys
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "rllib_ppo.py"


def test_the_example_compiles() -> None:
    py_compile.compile(str(EXAMPLE), doraise=True)


def test_the_spaces_and_a_rollout_run_without_the_library(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    module = runpy.run_path(str(EXAMPLE), run_name="rllib_example")
    monkeypatch.setattr(sys, "argv", [str(EXAMPLE), "--check"])
    module["check"](steps=60)
    out = capsys.readouterr().out
    assert "observation space: Dict(" in out and "'map': Box(0, 3, (32, 32), uint8)" in out
    assert "map quality:" in out
    if importlib.util.find_spec("ray") is None:
        # The check ran without RLlib: only train() imports it.
        assert "ray" not in sys.modules
