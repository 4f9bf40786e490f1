"""The public face, ``import mrscore`` (docs/api.md): every name resolves, and a setup goes
from file to ScoreCard through it alone."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

import mrscore

sys.path.insert(0, str(Path(__file__).parent / "sim"))
from sim_setups import build_setup


def test_every_public_name_resolves() -> None:
    for name in mrscore.__all__:
        assert getattr(mrscore, name) is not None, name
    assert set(mrscore.__all__) <= set(dir(mrscore)) | {"MrscoreError", "__version__"}
    with pytest.raises(AttributeError):
        _ = mrscore.no_such_name


def test_a_setup_file_is_simulated_and_scored_through_the_api(tmp_path: Path) -> None:
    from mrscore.spec.loader import dump_yaml

    built = build_setup(tmp_path)
    (tmp_path / "room.setup.yaml").write_text(dump_yaml(built))
    setup = mrscore.load_setup(tmp_path / "room.setup.yaml")
    assert setup.id == built.id
    runlog = mrscore.simulate(setup, seed=setup.protocol.seed_for(0))
    card = mrscore.score_run(runlog, setup)
    assert isinstance(card, mrscore.ScoreCard)
    assert card.setup_id == setup.id
    assert card.metrics["map_completeness"].value is not None
    # The same run, written and read back, scores the same.
    mrscore.write_runlog(runlog, tmp_path / "run")
    again = mrscore.score_run(mrscore.read_runlog(tmp_path / "run"), setup)
    assert again.metrics == card.metrics


def test_a_reference_id_loads_and_a_sweep_is_refused() -> None:
    assert mrscore.load_setup("paper2015/maze-n4-v1").fleet.size == 4
    with pytest.raises(mrscore.MrscoreError, match="is a sweep of"):
        mrscore.load_setup("paper2015/sweep-v1")


def test_foreign_logs_are_scored_through_the_api(tmp_path: Path) -> None:
    setup = build_setup(tmp_path)
    tum = tmp_path / "robot_0.tum"
    tum.write_text("0 1.0 1.0 0 0 0 0 1\n1 2.0 1.0 0 0 0 0 1\n2 3.0 1.0 0 0 0 0 1\n")
    result = mrscore.score_files(setup, trajectories=[("robot_0", tum)])
    assert result.card.status == "unknown"  # no map: only the cost is defined
    assert result.card.metrics["exploration_cost"].value == pytest.approx(2.0)
