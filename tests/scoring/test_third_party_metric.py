"""A metric added from outside the package, in one file plus one registration (the
decorator), appears in every ScoreCard with its version (docs/architecture.md)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from scoring_world import box_run, write_box

from mrscore.metrics import catalog, registry
from mrscore.metrics.inputs import MetricInputs
from mrscore.metrics.registry import Outcome, metric
from mrscore.scoring.score import score_run


@pytest.fixture
def longest_leg() -> Iterator[str]:
    @metric(name="longest_robot_distance", version=1, unit="m")
    def longest_robot_distance(inp: MetricInputs) -> Outcome:
        """The distance of the robot that drove furthest between t0 and t_end."""
        distances = inp.distances_m
        if not distances:
            return Outcome(None, reason="the run has no trajectories")
        return Outcome(max(distances.values()))

    yield "longest_robot_distance"
    registry._REGISTRY.unregister("longest_robot_distance")


def test_a_metric_registered_outside_mrscore_is_scored(longest_leg: str, tmp_path: Path) -> None:
    setup = write_box(tmp_path / "box")
    card = score_run(box_run(setup), setup)
    value = card.metrics[longest_leg]
    # robot_0 walks its 4 m square between t0 = 1 s and t_end = 5 s; robot_1 stands still.
    assert value.value == pytest.approx(4.0)
    assert (value.version, value.unit) == (1, "m")
    assert catalog.get_metric(longest_leg).description.startswith("The distance of the robot")
