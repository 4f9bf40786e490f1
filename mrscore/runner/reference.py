"""What a reference stands for, and the runs an invocation asks for: setup or sweep id or
file → concrete setups → the run matrix over those the ``--where`` filters select.

Nothing here runs or writes anything; :func:`mrscore.runner.run` executes the plan and
``mrscore run --list`` prints it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mrscore.errors import MrscoreError, problem
from mrscore.runner.options import RunOptions
from mrscore.runner.plan import (
    DEFAULT_EXPLORERS,
    DEFAULT_MERGERS,
    RunSpec,
    Where,
    build_plan,
    parse_where,
    safe_name,
    select_setups,
)
from mrscore.spec.setup import Setup


@dataclass(frozen=True)
class ResolvedReference:
    """What a reference (setup id, sweep id or file) stands for.

    Attributes:
        reference: the reference as given.
        setups: the concrete setups, in sweep order.
        sweep_id: the sweep's id when the reference is a sweep.
        explorers, mergers: the sweep's ``algorithms`` lists, when it has them.
    """

    reference: str
    setups: list[Setup]
    sweep_id: str | None = None
    explorers: tuple[str, ...] | None = None
    mergers: tuple[str, ...] | None = None


def resolve_reference(ref: str) -> ResolvedReference:
    """Resolve ``ref``: a path to a setup or sweep file, else an id of the reference database.

    Raises:
        MrscoreError: no such file or id, or the file is not a valid setup or sweep.
    """
    path = Path(ref)
    looks_like_file = path.suffix.lower() in (".yaml", ".yml", ".json") or path.exists()
    if looks_like_file:
        if not path.is_file():
            raise MrscoreError(
                problem(
                    path,
                    None,
                    None,
                    "no such setup or sweep file",
                    "give a setup id, a sweep id, or the path of a setup or sweep file",
                )
            )
        from mrscore.spec.loader import load_setup_or_sweep
        from mrscore.spec.sweep import expand

        doc = load_setup_or_sweep(path)
        if isinstance(doc, Setup):
            setup = doc if doc.base_dir is not None else doc.with_base_dir(path.parent)
            return ResolvedReference(reference=ref, setups=[setup])
        return _from_sweep(ref, doc, expand(doc, path.parent))

    from mrscore.setups.registry import default_registry

    registry = default_registry()
    resolved = registry.resolve(ref)
    if isinstance(resolved, Setup):
        return ResolvedReference(reference=ref, setups=[resolved])
    return _from_sweep(ref, registry.sweep(ref), list(resolved))


def default_out_dir(resolved: ResolvedReference, where: Where | None = None) -> Path:
    """``mrscore-out/<id>``: the sweep's id, or the setup's, made file-system safe.

    With ``--where`` filters the name also holds them (``..__n-1..4__terrain-maze``), so that
    each subset of a sweep gets its own folder and resuming it finds that folder again.
    """
    if resolved.sweep_id is not None:
        name = resolved.sweep_id
    elif len(resolved.setups) == 1:
        name = resolved.setups[0].id
    else:
        name = resolved.reference
    for axis, terms in (where or {}).items():
        name += f"__{axis}-{'_'.join(terms)}"
    return Path("mrscore-out") / safe_name(name)


def _from_sweep(ref: str, sweep: Any, setups: list[Setup]) -> ResolvedReference:
    algorithms = getattr(sweep, "algorithms", None)
    explorers = getattr(algorithms, "explorers", None) if algorithms is not None else None
    mergers = getattr(algorithms, "mergers", None) if algorithms is not None else None
    return ResolvedReference(
        reference=ref,
        setups=setups,
        sweep_id=str(sweep.id),
        explorers=tuple(explorers) if explorers else None,
        mergers=tuple(mergers) if mergers else None,
    )


def _known_algorithms() -> tuple[list[str] | None, list[str] | None]:
    try:
        from mrscore.sim import explorers, mergers
    except ImportError:
        return None, None
    return list(explorers()), list(mergers())


def _setup_hash(setup: Setup) -> str:
    from mrscore.spec.hashing import setup_hash

    return setup_hash(setup)


@dataclass(frozen=True)
class PlannedSweep:
    """The runs an invocation asks for, before anything runs.

    Attributes:
        resolved: the reference, its setups narrowed to those the ``where`` filters select.
        setup_hashes: setup id → ``setup_hash`` of each selected setup.
        plan: the run matrix over the selected setups.
        where: the parsed ``--where`` filters (empty: every setup).
        explorers, mergers: the algorithm names the plan uses.
    """

    resolved: ResolvedReference
    setup_hashes: dict[str, str]
    plan: list[RunSpec]
    where: Where
    explorers: list[str]
    mergers: list[str]


def plan_sweep(
    ref: str,
    *,
    explorers: Sequence[str] | None = None,
    mergers: Sequence[str] | None = None,
    runs: int | None = None,
    seed: int | None = None,
    where: Sequence[str] | None = None,
) -> PlannedSweep:
    """Resolve ``ref``, keep the setups that the ``where`` filters select, and plan the runs.

    Nothing is written. The arguments are the fields of the same names of
    :class:`~mrscore.runner.options.RunOptions`; ``where`` holds ``AXIS=VALUES`` texts (see
    :func:`mrscore.runner.plan.parse_where`).

    Raises:
        MrscoreError: unknown reference or algorithm, a bad or empty filter, bad options.
    """
    filters = parse_where(where or ())
    resolved = resolve_reference(ref)
    resolved = dataclasses.replace(resolved, setups=select_setups(resolved.setups, filters))
    known_explorers, known_mergers = _known_algorithms()
    explorer_names = list(explorers or resolved.explorers or DEFAULT_EXPLORERS)
    merger_names = list(mergers or resolved.mergers or DEFAULT_MERGERS)
    setup_hashes = {s.id: _setup_hash(s) for s in resolved.setups}
    plan = build_plan(
        resolved.setups,
        [setup_hashes[s.id] for s in resolved.setups],
        explorers=explorer_names,
        mergers=merger_names,
        runs=runs,
        seed=seed,
        known_explorers=known_explorers,
        known_mergers=known_mergers,
    )
    return PlannedSweep(
        resolved=resolved,
        setup_hashes=setup_hashes,
        plan=plan,
        where=filters,
        explorers=explorer_names,
        mergers=merger_names,
    )


def plan_for(ref: str, options: RunOptions) -> PlannedSweep:
    """The runs that ``run(ref, options)`` asks for (:func:`plan_sweep` with the fields of
    ``options`` that choose runs); nothing is written.

    Raises:
        MrscoreError: as :func:`plan_sweep`.
    """
    return plan_sweep(
        ref,
        explorers=options.explorers,
        mergers=options.mergers,
        runs=options.runs,
        seed=options.seed,
        where=options.where,
    )
