"""The options of a run or sweep, as one typed object.

:class:`RunOptions` holds everything ``mrscore run`` can be told besides the reference: which
runs (``explorers``, ``mergers``, ``runs``, ``seed``, ``where``), where they go (``out_dir``,
``resume``, ``extend``), how they execute (``executor``, ``workers``, ``scheduler``,
``retries``, ``max_wall_s``, ``laser_backend``) and what is shown or built (``progress``,
``report``). :func:`mrscore.runner.run` takes one; the CLI builds one from its flags.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path

from mrscore.errors import MrscoreError, problem

#: The simulator's laser backends (``mrscore.sim.simulate(laser_backend=...)``): one caster,
#: so that a setup and seed give one run (``mrscore.sim.options``).
LASER_BACKENDS: tuple[str, ...] = ("pybullet",)

#: The executor (see :func:`mrscore.runner.make_executor`) unless told otherwise.
DEFAULT_EXECUTOR = "local"

#: Retries of a run that raised, unless told otherwise.
DEFAULT_RETRIES = 2


def check_laser_backend(laser_backend: str) -> None:
    """Refuse a laser backend that the simulator does not have.

    Raises:
        MrscoreError: ``laser_backend`` is not one of :data:`LASER_BACKENDS`.
    """
    if laser_backend == "compiled":
        raise MrscoreError(
            problem(
                None,
                "--laser",
                laser_backend,
                "the compiled caster is a test oracle, not a caster of runs: one setup and seed "
                "give one run, cast with pybullet's ray tests",
                "use --laser pybullet or leave the option out",
            )
        )
    if laser_backend not in LASER_BACKENDS:
        raise MrscoreError(
            problem(
                None,
                "--laser",
                laser_backend,
                "unknown laser backend",
                f"use one of {', '.join(LASER_BACKENDS)}",
            )
        )


def _names(values: Sequence[str] | None) -> tuple[str, ...] | None:
    """A list of names as a tuple; an empty list counts as not given (the CLI's default)."""
    return tuple(values) if values else None


@dataclass(frozen=True)
class RunOptions:
    """How to run a setup or sweep (all optional; the defaults are ``mrscore run``'s).

    Attributes:
        out_dir: the output folder (layout in :mod:`mrscore.runner.store`); default
            ``mrscore-out/<sanitised id>`` (see :func:`mrscore.runner.reference.default_out_dir`).
        explorers, mergers: algorithm names; default the sweep's ``algorithms``, else the
            paper's (nearest_frontier, greedy).
        runs: runs per setup and algorithm (default: each setup's ``protocol.runs``).
        seed: base seed; run ``i`` gets ``seed + i`` (default: the setup's protocol seeds).
        where: ``AXIS=VALUES`` filters on the setups' labels (see
            :func:`mrscore.runner.plan.parse_where`); only the selected setups run. Recorded
            in ``plan.json``; a resume must give the same filters.
        resume: continue the sweep already in ``out_dir``: finished runs are kept as they
            are, the others run. The plan must be the one the folder was started with (same
            runs per setup, explorers and mergers) unless ``extend``.
        extend: like ``resume``, and the plan may grow: more runs, more explorers or mergers
            are added to the folder's plan (whose runs all stay in it).
        executor: ``local`` (process pool; in this process with one worker) or ``dask``.
        workers: parallel runs (default: one per CPU).
        scheduler: address of a Dask scheduler (``dask`` only; default a local cluster).
        retries: how many times a run that raised is tried again (so at most
            ``retries + 1`` attempts per invocation).
        max_wall_s: wall-clock budget per simulation in seconds (default unbounded).
        laser_backend: one of :data:`LASER_BACKENDS`, passed to :func:`mrscore.sim.simulate`;
            recorded in ``plan.json`` (a resume must use the same) and by the simulator in
            every RunLog.
        progress: show a progress bar (and the resume and start notes) on stderr.
        report: build the HTML report at the end when the report module is available.
        figures: draw the report's figures (matplotlib, a few seconds); without, the report
            holds the tables and says how to draw them (``mrscore report``).

    Lists are kept as tuples (an empty one as ``None``), so that two equal option sets
    compare equal however they were given.
    """

    out_dir: Path | None = None
    explorers: Sequence[str] | None = None
    mergers: Sequence[str] | None = None
    runs: int | None = None
    seed: int | None = None
    where: Sequence[str] | None = None
    resume: bool = False
    extend: bool = False
    executor: str = DEFAULT_EXECUTOR
    workers: int | None = None
    scheduler: str | None = None
    retries: int = DEFAULT_RETRIES
    max_wall_s: float | None = None
    laser_backend: str = LASER_BACKENDS[0]
    progress: bool = True
    report: bool = True
    figures: bool = False

    def __post_init__(self) -> None:
        # Frozen: normalise through object.__setattr__, once, at construction.
        for name in ("explorers", "mergers", "where"):
            object.__setattr__(self, name, _names(getattr(self, name)))
        if self.out_dir is not None:
            object.__setattr__(self, "out_dir", Path(self.out_dir))

    @property
    def resuming(self) -> bool:
        """Whether the folder's runs are continued (``resume``, or ``extend``, which resumes)."""
        return self.resume or self.extend

    def check(self) -> None:
        """Refuse options that no run could use, before anything is planned or written.

        The executor's own options (``workers``, ``scheduler``) are checked by
        :func:`mrscore.runner.make_executor`, once the output folder is known good.

        Raises:
            MrscoreError: ``retries`` below 0, an unknown ``laser_backend``.
        """
        if self.retries < 0:
            raise MrscoreError(
                problem(
                    None, "--retries", self.retries, "must be 0 or more", "give --retries 0 or more"
                )
            )
        check_laser_backend(self.laser_backend)


#: The names :class:`RunOptions` has, for callers that pass them one by one.
OPTION_NAMES: frozenset[str] = frozenset(f.name for f in fields(RunOptions))
