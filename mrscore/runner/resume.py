"""The plan an output folder keeps, and what resuming it keeps and refuses.

``plan.json`` records the reference, the options that decide which runs exist (``--where``,
the laser backend, ...) and every planned run. A resumed invocation (``--resume``,
``--extend``) merges its plan with the stored one and keeps the finished runs; it refuses,
in one line each, whatever would mix results that must not mix: a changed setup, seed,
``--where`` subset or laser backend, and without ``--extend`` a plan that grew or shrank.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mrscore.errors import MrscoreError, problem
from mrscore.runner.options import LASER_BACKENDS, RunOptions
from mrscore.runner.plan import RunSpec, where_text
from mrscore.runner.reference import PlannedSweep, ResolvedReference
from mrscore.runner.store import PLAN_VERSION, RunStore, read_json
from mrscore.spec.scorecard import ScoreCard


def recorded_options(options: RunOptions, planned: PlannedSweep) -> dict[str, Any]:
    """The options ``plan.json`` records: those given, with the algorithm names the plan
    uses and the parsed ``--where`` filters (what :func:`merge_with_stored` compares)."""
    return {
        "explorers": planned.explorers,
        "mergers": planned.mergers,
        "runs": options.runs,
        "seed": options.seed,
        "executor": options.executor,
        "workers": options.workers,
        "scheduler": options.scheduler,
        "retries": options.retries,
        "max_wall_s": options.max_wall_s,
        "where": {axis: list(terms) for axis, terms in planned.where.items()},
        "laser_backend": options.laser_backend,
    }


def plan_document(
    resolved: ResolvedReference,
    hashes: dict[str, str],
    plan: Sequence[RunSpec],
    options: dict[str, Any],
) -> dict[str, Any]:
    """The content of ``plan.json``: the reference, its setups with their hashes and labels,
    the recorded ``options`` (see :func:`recorded_options`) and every planned run."""
    return {
        "kind": "run_plan",
        "plan_version": PLAN_VERSION,
        "reference": resolved.reference,
        "sweep_id": resolved.sweep_id,
        "options": options,
        "setups": [
            {"id": s.id, "hash": hashes[s.id], "labels": dict(s.labels)} for s in resolved.setups
        ],
        "runs": [spec.to_json() for spec in plan],
    }


def merge_with_stored(
    store: RunStore,
    plan: list[RunSpec],
    hashes: dict[str, str],
    options: dict[str, Any],
    *,
    extend: bool = False,
) -> list[RunSpec]:
    """The stored plan's runs followed by the new ones; refuses a changed setup, seed,
    ``--where`` subset or laser backend, and without ``extend`` any other plan (more or
    fewer runs per setup, other explorers or mergers)."""
    if not store.plan_path.is_file():
        return plan
    doc = read_json(store.plan_path)
    fix = "run it into a new --out folder"
    try:
        stored_setups = {str(s["id"]): str(s["hash"]) for s in doc["setups"]}
        stored_runs = [RunSpec.from_json(r) for r in doc["runs"]]
        stored_options = doc.get("options") or {}
        # Plans written before these options existed ran every setup with pybullet beams.
        stored_where = {
            str(k): tuple(str(t) for t in v) for k, v in (stored_options.get("where") or {}).items()
        }
        stored_laser = str(stored_options.get("laser_backend") or LASER_BACKENDS[0])
    except (AttributeError, KeyError, TypeError, ValueError):
        raise MrscoreError(
            problem(store.plan_path, None, None, "is not a plan written by mrscore run", fix)
        ) from None
    where = {str(k): tuple(v) for k, v in options["where"].items()}
    laser = str(options["laser_backend"])
    if stored_where != where:
        raise MrscoreError(
            problem(
                store.plan_path,
                "options.where",
                where_text(stored_where) or "(none)",
                "these runs were made for this subset of setups, now "
                + (where_text(where) or "(none)"),
                f"resume with the same --where, or {fix}",
            )
        )
    if stored_laser == "compiled":
        raise MrscoreError(
            problem(
                store.plan_path,
                "options.laser_backend",
                stored_laser,
                "these runs were cast with the compiled laser, which no run uses any more (it "
                "gave other runs than pybullet's for the same seeds)",
                f"results of two casters must not mix; {fix}",
            )
        )
    if stored_laser != laser:
        raise MrscoreError(
            problem(
                store.plan_path,
                "options.laser_backend",
                stored_laser,
                f"these runs were simulated with this laser backend, now {laser}",
                f"results of two backends must not mix; resume with --laser {stored_laser}, "
                f"or {fix}",
            )
        )
    for setup_id, stored_hash in stored_setups.items():
        if setup_id not in hashes:
            raise MrscoreError(
                problem(
                    store.plan_path,
                    "setups",
                    setup_id,
                    "this folder holds runs of a setup that the reference does not contain",
                    f"resume with the reference it was started with, or {fix}",
                )
            )
        if hashes[setup_id] != stored_hash:
            raise MrscoreError(
                problem(
                    store.plan_path,
                    f"setup {setup_id} hash",
                    stored_hash[:12],
                    f"the setup changed since these runs were made (now {hashes[setup_id][:12]})",
                    f"results of different setups must not mix; {fix}",
                )
            )
    if not extend and {s.run_id for s in stored_runs} != {s.run_id for s in plan}:
        raise MrscoreError(_plan_changed(store.plan_path, stored_runs, plan))
    merged = {spec.run_id: spec for spec in stored_runs}
    for spec in plan:
        old = merged.get(spec.run_id)
        if old is not None and old.seed != spec.seed:
            raise MrscoreError(
                problem(
                    store.plan_path,
                    f"run {spec.run_id} seed",
                    old.seed,
                    f"was planned with this seed, now {spec.seed}",
                    f"resume with the same --seed, or {fix}",
                )
            )
        merged.setdefault(spec.run_id, spec)
    return list(merged.values())


def _plan_changed(plan_path: Path, stored: Sequence[RunSpec], now: Sequence[RunSpec]) -> str:
    """Why the plan of a resumed invocation is not the folder's, as a one-line message."""
    grow = "add --extend to add them to the folder's plan (finished runs are kept)"
    for field, flag in (("explorer", "--explorer"), ("merger", "--merger")):
        before = list(dict.fromkeys(getattr(s, field) for s in stored))
        after = list(dict.fromkeys(getattr(s, field) for s in now))
        if set(before) != set(after):
            same = " ".join(f"{flag} {name}" for name in before)
            return problem(
                plan_path,
                f"{field}s",
                ", ".join(before),
                f"these runs were planned for these {field}s, now {', '.join(after)}",
                f"resume with {same}, or {grow}",
            )

    def counts(specs: Sequence[RunSpec]) -> list[int]:
        """The distinct numbers of runs per setup and algorithm (one unless setups differ)."""
        per: dict[tuple[str, str, str], int] = {}
        for s in specs:
            key = (s.setup_id, s.explorer, s.merger)
            per[key] = per.get(key, 0) + 1
        return sorted(set(per.values()))

    before_n, after_n = counts(stored), counts(now)
    if before_n != after_n:
        same = f"with --runs {before_n[0]}" if len(before_n) == 1 else "without --runs"
        before_text = "/".join(map(str, before_n))
        after_text = "/".join(map(str, after_n))
        more = (
            f"add --extend to grow the folder's plan to {after_text} runs (finished runs are kept)"
        )
        return problem(
            plan_path,
            "runs per setup and algorithm",
            before_n[0] if len(before_n) == 1 else before_text,
            f"these runs were planned with {before_text} runs of each setup and algorithm, "
            f"now {after_text}",
            f"resume {same}, or {more}"
            if max(after_n) > max(before_n)
            else f"resume {same} (a folder's plan never shrinks), or run into a new --out folder",
        )
    new = sorted({s.run_id for s in now} - {s.run_id for s in stored})
    gone = sorted({s.run_id for s in stored} - {s.run_id for s in now})
    first = new[0] if new else gone[0]
    return problem(
        plan_path,
        "runs",
        len(stored),
        f"this folder's plan has {len(stored)} runs, this one {len(now)} "
        f"({first} {'is new' if new else 'is missing'})",
        f"resume with the options it was started with, or {grow}",
    )


def load_finished(store: RunStore, plan: Sequence[RunSpec]) -> dict[str, ScoreCard]:
    """The scorecards of the planned runs finished in ``store`` already, by run id.

    Raises:
        MrscoreError: a finished run was scored against another version of its setup.
    """
    from mrscore.scoring.score import read_scorecard

    cards: dict[str, ScoreCard] = {}
    for spec in plan:
        path = store.scorecard_path(spec.run_id)
        if not path.is_file():
            continue
        card = read_scorecard(path)
        if card.setup_hash != spec.setup_hash:
            raise MrscoreError(
                problem(
                    path,
                    "setup_hash",
                    card.setup_hash[:12],
                    f"this run was scored against another version of {spec.setup_id} "
                    f"(now {spec.setup_hash[:12]})",
                    "run it into a new --out folder",
                )
            )
        cards[spec.run_id] = card
    return cards
