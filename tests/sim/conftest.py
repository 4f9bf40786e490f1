"""Fixtures of the simulator tests."""

from __future__ import annotations

from pathlib import Path

import pytest
from sim_setups import build_setup

from mrscore.spec.setup import Setup


@pytest.fixture
def room(tmp_path: Path) -> Setup:
    """A closed 10 m x 10 m room with one robot near a corner."""
    return build_setup(tmp_path)
