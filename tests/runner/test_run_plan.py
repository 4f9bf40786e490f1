"""The run matrix: order, ids, seeds, and the errors for bad options."""

from __future__ import annotations

import re

import pytest
from runner_helpers import tiny_setup

from mrscore.errors import MrscoreError
from mrscore.runner.plan import RunSpec, build_plan, make_run_id, safe_name


def test_run_ids_are_stable_and_file_system_safe() -> None:
    assert make_run_id("paper2015/maze-n4-v1", "nearest_frontier", "greedy", 0) == (
        "paper2015__maze-n4-v1__nearest_frontier__greedy__r0"
    )
    assert safe_name("a b/c:d") == "a-b__c-d"
    assert re.fullmatch(r"[A-Za-z0-9_.\-]+", make_run_id("x/y-v1", "my explorer!", "m/1", 12))


def test_plan_is_the_ordered_product_with_protocol_seeds() -> None:
    a = tiny_setup("test/a-v1", runs=2, seeds=[7, 9])
    b = tiny_setup("test/b-v1", runs=2)
    plan = build_plan([a, b], ["ha", "hb"], explorers=["e1", "e2"], mergers=["greedy"])
    assert [s.run_id for s in plan] == [
        "test__a-v1__e1__greedy__r0",
        "test__a-v1__e1__greedy__r1",
        "test__a-v1__e2__greedy__r0",
        "test__a-v1__e2__greedy__r1",
        "test__b-v1__e1__greedy__r0",
        "test__b-v1__e1__greedy__r1",
        "test__b-v1__e2__greedy__r0",
        "test__b-v1__e2__greedy__r1",
    ]
    assert [s.seed for s in plan[:2]] == [7, 9]  # the setup's listed seeds
    assert [s.seed for s in plan[4:6]] == [1000, 1001]  # protocol.seed_for default
    assert {s.setup_hash for s in plan[:4]} == {"ha"}
    # Planning twice gives the same plan: ids and seeds do not depend on anything else.
    again = build_plan([a, b], ["ha", "hb"], explorers=["e1", "e2"], mergers=["greedy"])
    assert again == plan


def test_runs_and_seed_override_the_protocol() -> None:
    a = tiny_setup("test/a-v1", runs=5, seeds=[7, 9, 11, 13, 15])
    plan = build_plan([a], ["h"], explorers=["e"], mergers=["m"], runs=3, seed=40)
    assert [(s.run_index, s.seed) for s in plan] == [(0, 40), (1, 41), (2, 42)]


def test_duplicate_names_are_dropped_in_order() -> None:
    plan = build_plan([tiny_setup()], ["h"], explorers=["e", "e"], mergers=["m2", "m1", "m2"])
    assert [(s.explorer, s.merger) for s in plan] == [("e", "m2"), ("e", "m1")]


def test_json_round_trip() -> None:
    spec = build_plan([tiny_setup()], ["h"], explorers=["e"], mergers=["m"])[0]
    assert RunSpec.from_json(spec.to_json()) == spec


def test_unknown_explorer_lists_the_known_ones() -> None:
    with pytest.raises(
        MrscoreError, match=r"--explorer = 'nope': unknown explorer; use one of a, b$"
    ):
        build_plan(
            [tiny_setup()], ["h"], explorers=["nope"], mergers=["m"], known_explorers=["b", "a"]
        )


def test_unknown_merger_lists_the_known_ones() -> None:
    with pytest.raises(MrscoreError, match=r"--merger = 'x': unknown merger; use one of greedy"):
        build_plan([tiny_setup()], ["h"], explorers=["e"], mergers=["x"], known_mergers=["greedy"])


def test_runs_below_one_is_refused() -> None:
    with pytest.raises(MrscoreError, match=r"--runs = 0: must be at least 1"):
        build_plan([tiny_setup()], ["h"], explorers=["e"], mergers=["m"], runs=0)


def test_a_setup_given_twice_is_refused() -> None:
    a = tiny_setup("test/a-v1")
    with pytest.raises(MrscoreError, match=r"already gives"):
        build_plan([a, a], ["h", "h"], explorers=["e"], mergers=["m"])
