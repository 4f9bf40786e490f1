"""The run matrix: which runs a sweep (or a single setup) asks for.

A run is one simulation of one concrete setup with one explorer, one merger and one seed. The
matrix is the cartesian product setups × explorers × mergers × run indices, in that order, so
that the order of runs (and their ids) is stable from one invocation to the next.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from mrscore.errors import MrscoreError, problem
from mrscore.spec.setup import Setup

#: What a run id may contain: it names a directory on every file system.
_UNSAFE = re.compile(r"[^A-Za-z0-9_.\-]+")

#: Algorithms used when neither the sweep nor the command line names any: the paper's.
DEFAULT_EXPLORERS = ("nearest_frontier",)
DEFAULT_MERGERS = ("greedy",)


def safe_name(text: str) -> str:
    """``text`` as a file-system-safe name: ``/`` becomes ``__``, other unsafe characters ``-``.

    >>> safe_name("paper2015/maze-n4-v1")
    'paper2015__maze-n4-v1'
    """
    return _UNSAFE.sub("-", text.replace("/", "__")).strip("-") or "-"


def make_run_id(setup_id: str, explorer: str, merger: str, run_index: int) -> str:
    """The stable id of a run, e.g. ``paper2015__maze-n4-v1__nearest_frontier__greedy__r0``."""
    return f"{safe_name(setup_id)}__{safe_name(explorer)}__{safe_name(merger)}__r{run_index}"


@dataclass(frozen=True)
class RunSpec:
    """One run of the matrix.

    Attributes:
        run_id: stable, file-system-safe id; names the run's directory.
        setup_id: id of the concrete setup (``namespace/name-vN``).
        setup_hash: SHA-256 of the setup's canonical content (with its ground truth).
        explorer: registered explorer name.
        merger: registered merger name.
        run_index: 0-based index of the run among the runs of this setup and algorithm.
        seed: the simulator's seed for this run.
    """

    run_id: str
    setup_id: str
    setup_hash: str
    explorer: str
    merger: str
    run_index: int
    seed: int

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (``plan.json``)."""
        return {
            "run_id": self.run_id,
            "setup_id": self.setup_id,
            "setup_hash": self.setup_hash,
            "explorer": self.explorer,
            "merger": self.merger,
            "run_index": self.run_index,
            "seed": self.seed,
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> RunSpec:
        """The inverse of :meth:`to_json`. Raises ``KeyError``/``TypeError`` on a bad dict."""
        return cls(
            run_id=str(data["run_id"]),
            setup_id=str(data["setup_id"]),
            setup_hash=str(data["setup_hash"]),
            explorer=str(data["explorer"]),
            merger=str(data["merger"]),
            run_index=int(data["run_index"]),
            seed=int(data["seed"]),
        )


def _check_names(kind: str, names: Sequence[str], known: Sequence[str] | None) -> None:
    if not names:
        raise MrscoreError(
            problem(None, f"--{kind}", None, f"no {kind} given", "name at least one")
        )
    if known is None:
        return
    for name in names:
        if name not in known:
            raise MrscoreError(
                problem(
                    None,
                    f"--{kind}",
                    name,
                    f"unknown {kind}",
                    f"use one of {', '.join(sorted(known))}",
                )
            )


def build_plan(
    setups: Sequence[Setup],
    setup_hashes: Sequence[str],
    *,
    explorers: Sequence[str],
    mergers: Sequence[str],
    runs: int | None = None,
    seed: int | None = None,
    known_explorers: Sequence[str] | None = None,
    known_mergers: Sequence[str] | None = None,
) -> list[RunSpec]:
    """The run matrix setups × explorers × mergers × run indices, in that order.

    Args:
        setups: the concrete setups, in sweep order.
        setup_hashes: ``setup_hash`` of each setup, same order.
        explorers: explorer names (duplicates are dropped, order kept).
        mergers: merger names (likewise).
        runs: runs per setup and algorithm; ``None`` takes each setup's ``protocol.runs``.
        seed: ``None`` takes ``protocol.seed_for(run_index)`` (the setup's fixed seeds);
            otherwise run ``i`` gets ``seed + i``.
        known_explorers, known_mergers: the registered names; when given, an unknown name
            raises an error that lists them.

    Raises:
        MrscoreError: unknown algorithm name, ``runs < 1``, or two runs with the same id.
    """
    if len(setups) != len(setup_hashes):
        msg = f"{len(setups)} setups but {len(setup_hashes)} setup hashes"
        raise ValueError(msg)
    if runs is not None and runs < 1:
        raise MrscoreError(
            problem(None, "--runs", runs, "must be at least 1", "give --runs 1 or more")
        )
    explorer_names = list(dict.fromkeys(explorers))
    merger_names = list(dict.fromkeys(mergers))
    _check_names("explorer", explorer_names, known_explorers)
    _check_names("merger", merger_names, known_mergers)
    plan: list[RunSpec] = []
    seen: dict[str, str] = {}
    for setup, digest in zip(setups, setup_hashes, strict=True):
        n_runs = setup.protocol.runs if runs is None else runs
        for explorer in explorer_names:
            for merger in merger_names:
                for index in range(n_runs):
                    run_seed = setup.protocol.seed_for(index) if seed is None else seed + index
                    run_id = make_run_id(setup.id, explorer, merger, index)
                    if run_id in seen:
                        raise MrscoreError(
                            problem(
                                None,
                                "setup id",
                                setup.id,
                                f"gives run id {run_id!r} that setup {seen[run_id]!r} "
                                "already gives",
                                "give the setups ids that differ in more than '/' and '_'",
                            )
                        )
                    seen[run_id] = setup.id
                    plan.append(
                        RunSpec(
                            run_id=run_id,
                            setup_id=setup.id,
                            setup_hash=digest,
                            explorer=explorer,
                            merger=merger,
                            run_index=index,
                            seed=run_seed,
                        )
                    )
    return plan


#: ``--where`` filters: axis name → the value terms given for it (names or ``a..b`` ranges).
Where = dict[str, tuple[str, ...]]

_WHERE_FIX = "give AXIS=VALUES, e.g. --where n=1..4 or --where terrain=maze,office"


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if value == value else None  # NaN is no number to compare with


def _range_ends(axis: str, term: str) -> tuple[float, float] | None:
    """The inclusive ends of the range term ``a..b``; ``None`` when ``term`` is a plain value."""
    if ".." not in term:
        return None
    low_text, _, high_text = term.partition("..")
    low, high = _number(low_text.strip()), _number(high_text.strip())
    if low is None or high is None:
        raise MrscoreError(
            problem(
                None,
                f"--where {axis}",
                term,
                "a range needs a number at each end",
                "write it as LOW..HIGH, e.g. 1..8, or list the values with commas",
            )
        )
    if high < low:
        raise MrscoreError(
            problem(
                None,
                f"--where {axis}",
                term,
                "the range ends below its start",
                f"write it as {high_text.strip()}..{low_text.strip()}",
            )
        )
    return low, high


def parse_where(texts: Sequence[str]) -> Where:
    """Parse ``--where AXIS=VALUES`` options into axis → value terms.

    ``VALUES`` is a comma list whose terms are value names (``maze``, ``4``) or inclusive
    numeric ranges (``1..8``). An axis given twice gets the terms of both (``--where n=1
    --where n=4`` is ``--where n=1,4``). Axis order is the order given; duplicate terms are
    dropped.

    Raises:
        MrscoreError: a text without ``=``, an empty axis or value list, or a range whose ends
            are not numbers or are swapped.
    """
    where: dict[str, list[str]] = {}
    for text in texts:
        axis, sep, values = text.partition("=")
        axis = axis.strip()
        terms = [t.strip() for t in values.split(",") if t.strip()]
        if not sep or not axis or not terms:
            raise MrscoreError(problem(None, "--where", text, "is not AXIS=VALUES", _WHERE_FIX))
        for term in terms:
            _range_ends(axis, term)  # validates ranges now, before anything is planned
        known = where.setdefault(axis, [])
        known.extend(t for t in terms if t not in known)
    return {axis: tuple(terms) for axis, terms in where.items()}


def _matches(axis: str, term: str, value: str) -> bool:
    ends = _range_ends(axis, term)
    number = _number(value)
    if ends is not None:
        return number is not None and ends[0] <= number <= ends[1]
    if term == value:
        return True
    # "4" and "4.0" name the same fleet size.
    wanted = _number(term)
    return wanted is not None and number is not None and wanted == number


def setup_axes(setups: Sequence[Setup]) -> list[str]:
    """The axis names of ``setups``: their label keys, in order of first appearance."""
    return list(dict.fromkeys(key for setup in setups for key in setup.labels))


def select_setups(setups: Sequence[Setup], where: Where) -> list[Setup]:
    """The setups whose ``labels`` satisfy every filter of ``where``, in their order.

    A setup passes a filter when its label for the axis matches one of the filter's terms
    (equal name, equal number, or a number inside a range term). Filters on different axes
    must all pass.

    Raises:
        MrscoreError: an axis that no setup has a label for (the message lists the axes), a
            term that matches no value of its axis (the message lists the values), or
            filters that together leave no setup.
    """
    if not where:
        return list(setups)
    axes = setup_axes(setups)
    for axis, terms in where.items():
        if axis not in axes:
            fix = (
                f"use one of {', '.join(axes)}"
                if axes
                else "drop --where: these setups have no labels to filter on"
            )
            raise MrscoreError(problem(None, "--where", axis, "is not an axis of this sweep", fix))
        values = list(dict.fromkeys(s.labels[axis] for s in setups if axis in s.labels))
        for term in terms:
            if not any(_matches(axis, term, value) for value in values):
                raise MrscoreError(
                    problem(
                        None,
                        f"--where {axis}",
                        term,
                        "selects no setup",
                        f"the values of {axis} are {', '.join(values)}",
                    )
                )
    selected = [
        setup
        for setup in setups
        if all(
            axis in setup.labels and any(_matches(axis, t, setup.labels[axis]) for t in terms)
            for axis, terms in where.items()
        )
    ]
    if not selected:
        raise MrscoreError(
            problem(
                None,
                "--where",
                where_text(where),
                "these filters together select no setup",
                "loosen one of them (see `mrscore run ... --list` for the setups)",
            )
        )
    return selected


def where_text(where: Where) -> str:
    """``where`` as command-line options, e.g. ``--where n=1..4 --where terrain=maze``."""
    return " ".join(f"--where {axis}={','.join(terms)}" for axis, terms in where.items())
