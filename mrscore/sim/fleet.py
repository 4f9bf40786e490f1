"""The fleet loop: every robot's stack stepped in simulated time, and :func:`simulate`.

One step is :data:`DT_S` seconds. In each step the stages of :mod:`mrscore.sim.stages` run in
this order: the world fires its scheduled events (doors, moving obstacles); robots whose laser
is due scan (sensing: ray tests at the true pose) and the processed scans are mapped at the
estimated pose (mapping); maps that finished their transfer are merged in and, every
:data:`EXCHANGE_PERIOD_S`, linked robots send their maps (exchange); the stop rule is checked;
poses are sampled at the protocol's rate (recording); robots that need a goal plan (planning);
every robot moves (motion). :meth:`FleetSimulation.step` is that list.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from mrscore.maps.ground_truth import GroundTruth
from mrscore.runlog.model import RunLog
from mrscore.sim.explorers import Explorer, create_explorer
from mrscore.sim.mergers import Merger, create_merger
from mrscore.sim.options import LaserBackend, SimOptions
from mrscore.sim.stages.exchange import EXCHANGE_PERIOD_S, ExchangeStage
from mrscore.sim.stages.mapping import MappingStage
from mrscore.sim.stages.motion import MotionStage
from mrscore.sim.stages.planning import PlanningStage
from mrscore.sim.stages.recording import RecordingStage, RunEnd
from mrscore.sim.stages.sensing import SensingStage
from mrscore.sim.stages.state import DT_S, FleetState, RobotState
from mrscore.sim.stages.world import WorldStage
from mrscore.spec.runlog import RunStatus
from mrscore.spec.setup import Setup

#: The ground truth the simulator runs in (kept under its former name).
GroundTruthLike = GroundTruth


class FleetSimulation:
    """One run of a setup: the world, every robot's stack and the records.

    Args:
        setup: the setup.
        ground_truth: its ground truth (exact geometry with doors, or a raster).
        explorable: bool mask of the explorable region E on the ground-truth grid at the
            protocol's scoring resolution.
        explorer, merger: the strategies (``options.explorer`` and ``options.merger`` name
            them in the RunLog).
        options: seed, run index, laser caster, wall-clock budget and progress callback.
        setup_hash: recorded in the RunLog.
        world: an open world stage of a previous run of the same setup, reused (put back in
            its initial state) instead of starting a new pybullet world; the caller then owns
            it and closes it (``run`` still closes it at the end).

    Use :meth:`run` to simulate to the end and get the :class:`RunLog`; :meth:`step` advances
    one step and returns True when the run is over.

    Raises:
        SimulationError: E does not match the ground-truth grid or is empty, the fleet has no
            start poses, or pybullet cannot start.
    """

    def __init__(
        self,
        setup: Setup,
        ground_truth: GroundTruth,
        explorable: npt.NDArray[np.bool_],
        explorer: Explorer,
        merger: Merger,
        options: SimOptions | None = None,
        *,
        setup_hash: str = "",
        world: WorldStage | None = None,
    ) -> None:
        self.options = options if options is not None else SimOptions()
        self.setup = setup
        self.explorer = explorer
        self.merger = merger
        self.setup_hash = setup_hash
        self.status: RunStatus | None = None
        self.error: str | None = None
        self.world = world if world is not None else WorldStage(setup, ground_truth)
        self.fleet = FleetState(setup, self.world.grid, explorable, self.options.seed)
        self.sensing = SensingStage(self.fleet, self.world)
        self.mapping = MappingStage(self.fleet, self.sensing.consts)
        self.exchange = ExchangeStage(self.fleet, merger)
        self.planning = PlanningStage(self.fleet, explorer, self.world)
        self.motion = MotionStage(self.fleet, self.world, self.mapping)
        self.recording = RecordingStage(self.fleet)
        explorer.reset(self.options.seed)
        if world is None:
            self.world.open(self.fleet.robots)
        else:
            self.world.reset()

    @property
    def robots(self) -> list[RobotState]:
        """The fleet, in fleet order."""
        return self.fleet.robots

    @property
    def t(self) -> float:
        """Simulated time, seconds."""
        return self.fleet.t

    def coverage(self) -> float:
        """Current coverage: the best robot's known share of the explorable region."""
        return self.fleet.coverage()

    def step(self) -> bool:
        """Advance one step of :data:`DT_S`; True when the run has ended."""
        if self.status is not None:
            return True
        if self.observe():
            return True
        self.planning.plan()
        self.act()
        return False

    def observe(self) -> bool:
        """The first part of a step, up to the planning stage: world events, sensing,
        mapping, exchange, the stop rule and recording; True when the run has ended.
        :meth:`step` is ``observe``, the planning stage's ``plan`` and :meth:`act`."""
        fleet = self.fleet
        proto = self.setup.protocol
        self.world.fire_events(fleet)
        scans = self.sensing.scan()
        if scans is not None:
            self.mapping.integrate(scans)
        self.exchange.step(self.world.occupied)
        if fleet.coverage() >= proto.target_explored_fraction:
            self.status = "completed"
        elif fleet.t >= proto.timeout_s - 1e-9:
            self.status = "timeout"
        if self.status is not None or self.recording.due():
            self.recording.sample()
        return self.status is not None

    def act(self) -> None:
        """The last part of a step, after planning: the fleet moves and the clock advances."""
        self.motion.move()
        self.fleet.steps += 1
        self.fleet.t = self.fleet.steps * DT_S

    def run(self) -> RunLog:
        """Simulate to the end (target coverage, timeout or ``options.max_wall_s`` of
        wall-clock time) and return the RunLog. ``options.progress`` receives the simulated
        fraction of the timeout done. The physics client is disconnected in every case."""
        progress = self.options.progress
        max_wall_s = self.options.max_wall_s
        wall0 = time.perf_counter()
        timeout = self.setup.protocol.timeout_s
        last_report = -1.0
        try:
            while not self.step():
                t = self.fleet.t
                if progress is not None and t - last_report >= 1.0:
                    last_report = t
                    progress(min(1.0, t / timeout))
                if (
                    max_wall_s is not None
                    and self.fleet.steps % 10 == 0
                    and time.perf_counter() - wall0 > max_wall_s
                ):
                    self.status = "failed"
                    self.error = (
                        f"wall-clock limit of {max_wall_s} s reached at simulated t = {t:.1f} s"
                    )
                    self.recording.sample()
                    break
        finally:
            self.world.close()
        if progress is not None:
            progress(1.0)
        status: RunStatus = self.status if self.status is not None else "failed"
        end = RunEnd(status, self.error, time.perf_counter() - wall0)
        return self.recording.runlog(self.options, self.merger, self.setup_hash, end)


def build_simulation(setup: Setup, options: SimOptions) -> FleetSimulation:
    """The reference simulator ready to run ``setup`` with ``options``: its ground truth
    loaded, the scorer's explorable region E (the doors the schedule opens within the
    protocol's time open), the explorer and merger the options name. :func:`simulate_options`
    runs it; stepping it by hand (:meth:`FleetSimulation.step`) shows a run as it goes.

    Raises:
        SimulationError: unknown explorer or merger, or a setup the simulator cannot run.
        GroundTruthError: the ground truth cannot be loaded.
    """
    from mrscore.adapters.ground_truth import load_ground_truth
    from mrscore.maps.ground_truth import scoring_doors, start_cells
    from mrscore.maps.regions import explorable_region
    from mrscore.spec.hashing import setup_hash

    exp = create_explorer(options.explorer)
    mer = create_merger(options.merger)
    gt = load_ground_truth(setup)
    grid = gt.grid(setup.protocol.scoring_resolution_m, scoring_doors(setup, gt))
    region = explorable_region(
        grid.trinary(), start_cells(setup, grid), basis=setup.protocol.area_basis
    )
    return FleetSimulation(
        setup,
        gt,
        np.asarray(region, dtype=bool),
        exp,
        mer,
        options,
        setup_hash=setup_hash(setup),
    )


def simulate_options(setup: Setup, options: SimOptions) -> RunLog:
    """Run the reference simulator on ``setup`` with ``options`` and return the run's RunLog.

    The run ends when one robot's own map covers ``protocol.target_explored_fraction`` of the
    explorable region E (status ``completed``), at ``protocol.timeout_s`` of simulated time
    (``timeout``) or after ``options.max_wall_s`` seconds of wall-clock time (``failed``). The
    same options give identical arrays.

    Raises:
        SimulationError: unknown explorer or merger, or a setup the simulator cannot run.
        GroundTruthError: the ground truth cannot be loaded.
    """
    from mrscore.sim.kernels import announce_compilation

    announce_compilation()
    return build_simulation(setup, options).run()


def simulate(
    setup: Setup,
    *,
    explorer: str = "nearest_frontier",
    merger: str = "greedy",
    seed: int = 0,
    run_index: int = 0,
    progress: Callable[[float], None] | None = None,
    max_wall_s: float | None = None,
    laser_backend: LaserBackend = "pybullet",
) -> RunLog:
    """Run the reference simulator on ``setup`` and return the run's RunLog: the fields of
    :class:`~mrscore.sim.options.SimOptions` as keywords, see :func:`simulate_options`.

    Args:
        setup: the setup (its ground truth is loaded relative to ``setup.base_dir``).
        explorer, merger: registered names (see :func:`explorers`, :func:`mergers`).
        seed: seed of the laser and odometry noise.
        run_index: recorded in the RunLog's metadata.
        progress: called with the fraction of the timeout simulated so far.
        max_wall_s: wall-clock budget in seconds (None: unlimited).
        laser_backend: ``"pybullet"``, the one laser caster (pybullet's batched ray tests);
            ``"compiled"``, an option of earlier versions, is refused with why (see
            :mod:`mrscore.sim.options`).

    Raises:
        SimulationError: unknown explorer, merger or laser backend, or a setup the simulator
            cannot run.
        GroundTruthError: the ground truth cannot be loaded.
    """
    options = SimOptions(
        explorer=explorer,
        merger=merger,
        seed=seed,
        run_index=run_index,
        laser_backend=laser_backend,
        max_wall_s=max_wall_s,
        progress=progress,
    )
    return simulate_options(setup, options)


__all__ = [
    "DT_S",
    "EXCHANGE_PERIOD_S",
    "FleetSimulation",
    "GroundTruthLike",
    "LaserBackend",
    "build_simulation",
    "simulate",
    "simulate_options",
]
