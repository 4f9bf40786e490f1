"""Fixtures of the report tests: a tiny real sweep written and scored by the library."""

from __future__ import annotations

import pytest
from report_world import Sweep, make_sweep


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> Sweep:
    return make_sweep(tmp_path_factory.mktemp("world"), terrains=("maze", "room"))
