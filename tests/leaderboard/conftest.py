"""Shared fixtures: a tiny real sweep (RunLogs written and scored by the library) and bundles
packed from it."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "report"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "adapters"))  # bag_factory

from report_world import Sweep, make_sweep

from mrscore.leaderboard.bundle import BundleMetadata


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> Sweep:
    return make_sweep(tmp_path_factory.mktemp("world"))


@pytest.fixture()
def metadata() -> BundleMetadata:
    return BundleMetadata(
        algorithm="frontier+greedy",
        version="1.0",
        authors=("A. Author", "B"),
        link="https://example.org/x",
        hardware="2 cores",
    )
