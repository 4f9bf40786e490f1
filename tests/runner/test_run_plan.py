"""The run matrix: order, ids, seeds, ``--where`` filters, and the errors for bad options."""

from __future__ import annotations

import re

import pytest
from runner_helpers import setup_body, tiny_setup

from mrscore.errors import MrscoreError
from mrscore.runner.plan import (
    RunSpec,
    build_plan,
    make_run_id,
    parse_where,
    safe_name,
    select_setups,
    setup_axes,
    where_text,
)
from mrscore.spec.setup import Setup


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


# --------------------------------------------------------------------------- --where


def _labelled(setup_id: str, **labels: str) -> Setup:
    return Setup.model_validate({"id": setup_id, "labels": labels, **setup_body()})


def _grid() -> list[Setup]:
    """Terrains × fleet sizes, as a sweep expands them (labels are value names)."""
    return [
        _labelled(f"test/{terrain}-n{n}-v1", terrain=terrain, n=str(n))
        for terrain in ("maze", "office")
        for n in (1, 2, 4, 8)
    ]


def _ids(setups: list[Setup]) -> list[str]:
    return [s.id for s in setups]


def test_where_parses_lists_and_ranges_and_merges_an_axis_given_twice() -> None:
    where = parse_where(["terrain=maze", "n=1,2, 4..6", "n=2,9"])
    assert where == {"terrain": ("maze",), "n": ("1", "2", "4..6", "9")}
    assert where_text(where) == "--where terrain=maze --where n=1,2,4..6,9"
    assert parse_where([]) == {}


def test_where_selects_by_labels_in_sweep_order() -> None:
    setups = _grid()
    assert setup_axes(setups) == ["terrain", "n"]
    chosen = select_setups(setups, parse_where(["terrain=maze", "n=1..4"]))
    assert _ids(chosen) == ["test/maze-n1-v1", "test/maze-n2-v1", "test/maze-n4-v1"]
    # A list mixing names and ranges; "8.0" names the same number as "8".
    chosen = select_setups(setups, parse_where(["n=1,7..8.0"]))
    assert _ids(chosen) == [
        "test/maze-n1-v1",
        "test/maze-n8-v1",
        "test/office-n1-v1",
        "test/office-n8-v1",
    ]
    assert select_setups(setups, {}) == setups


def test_where_an_unknown_axis_lists_the_axes() -> None:
    with pytest.raises(
        MrscoreError,
        match=r"^--where = 'size': is not an axis of this sweep; use one of terrain, n$",
    ):
        select_setups(_grid(), parse_where(["size=2"]))


def test_where_without_labels_says_to_drop_it() -> None:
    with pytest.raises(
        MrscoreError,
        match=r"^--where = 'n': is not an axis of this sweep; drop --where: these setups have "
        r"no labels to filter on$",
    ):
        select_setups([tiny_setup()], parse_where(["n=1"]))


@pytest.mark.parametrize("term", ["3", "9..12", "lab"])
def test_where_a_value_that_selects_nothing_lists_the_values(term: str) -> None:
    with pytest.raises(
        MrscoreError,
        match=rf"^--where n = '{re.escape(term)}': selects no setup; "
        r"the values of n are 1, 2, 4, 8$",
    ):
        select_setups(_grid(), parse_where([f"n=1,{term}"]))


def test_where_filters_that_together_select_nothing_are_refused() -> None:
    # Not a full product: the office was only run with 8 robots.
    setups = [_labelled("test/maze-n1-v1", terrain="maze", n="1")]
    setups.append(_labelled("test/office-n8-v1", terrain="office", n="8"))
    with pytest.raises(
        MrscoreError,
        match=r"^--where = '--where terrain=office --where n=1': these filters together "
        r"select no setup; loosen one of them",
    ):
        select_setups(setups, parse_where(["terrain=office", "n=1"]))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("n", r"^--where = 'n': is not AXIS=VALUES; give AXIS=VALUES, e.g. --where n=1..4"),
        ("=4", r"^--where = '=4': is not AXIS=VALUES"),
        ("n=", r"^--where = 'n=': is not AXIS=VALUES"),
        ("n=a..4", r"^--where n = 'a..4': a range needs a number at each end; write it as "),
        ("n=8..2", r"^--where n = '8..2': the range ends below its start; write it as 2..8$"),
    ],
)
def test_where_bad_texts_are_one_line(text: str, message: str) -> None:
    with pytest.raises(MrscoreError, match=message):
        parse_where([text])
