"""The recording stage: poses at the protocol's sampling rate, and the RunLog at the end.

Poses (true and estimated) are sampled into preallocated arrays at ``protocol.sampling_rate_hz``
and at the run's last instant. The RunLog holds one map snapshot per robot at the end with the
first-known time of every cell (which describes every earlier instant, see
:class:`mrscore.runlog.model.MapSnapshot`), the merged map of the fleet, the events and the
metadata (software versions, the simulator's step, exchange period, planning cell and laser
caster, the final coverage and the number of collisions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version

import numpy as np

from mrscore.runlog.model import MERGED, InMemoryMaps, MapSnapshot, RunLog
from mrscore.sim.mapping import to_occupancy_grid
from mrscore.sim.mergers import Merger
from mrscore.sim.options import SimOptions
from mrscore.sim.stages.exchange import EXCHANGE_PERIOD_S
from mrscore.sim.stages.state import DT_S, FleetState
from mrscore.spec.runlog import AlgorithmInfo, RunMeta, RunStatus
from mrscore.trajectories.trajectory import PoseSource, Trajectory


def software() -> dict[str, str]:
    """Versions of mrscore and of the packages a run's numbers depend on."""
    out: dict[str, str] = {}
    for name in ("mrscore", "pybullet", "numpy", "numba"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "unknown"
    return out


@dataclass(frozen=True)
class RunEnd:
    """How a run ended: its status, the error of a failed run and its wall-clock seconds."""

    status: RunStatus
    error: str | None
    wall_s: float


class RecordingStage:
    """Samples poses and builds the RunLog."""

    def __init__(self, fleet: FleetState) -> None:
        self.fleet = fleet
        proto = fleet.setup.protocol
        proto_rate = proto.sampling_rate_hz
        self.sample_period = 1.0 / proto_rate
        self.next_sample_s = 0.0
        cap = math.ceil(proto.timeout_s * proto_rate) + 4
        n = len(fleet.robots)
        self.sample_t = np.zeros(cap)
        self.sample_true = np.zeros((n, cap, 3))
        self.sample_est = np.zeros((n, cap, 3))
        self.samples = 0

    def due(self) -> bool:
        """Whether a sample is due now."""
        return self.fleet.t >= self.next_sample_s - 1e-9

    def sample(self) -> None:
        """Record every robot's true and estimated pose now (once per instant)."""
        t = self.fleet.t
        k = self.samples
        if k > 0 and self.sample_t[k - 1] >= t - 1e-9:
            return
        if k >= self.sample_t.shape[0]:
            return
        self.sample_t[k] = t
        for i, r in enumerate(self.fleet.robots):
            self.sample_true[i, k] = (r.x, r.y, r.yaw)
            self.sample_est[i, k] = (r.ex, r.ey, r.eyaw)
        self.samples += 1
        while self.next_sample_s <= t + 1e-9:
            self.next_sample_s += self.sample_period

    def runlog(self, options: SimOptions, merger: Merger, setup_hash: str, end: RunEnd) -> RunLog:
        """The RunLog of the run so far."""
        fleet = self.fleet
        robots = fleet.robots
        k = self.samples
        t = self.sample_t[:k].copy()
        trajectories: dict[str, dict[PoseSource, Trajectory]] = {}
        for i, r in enumerate(robots):
            gt = self.sample_true[i, :k]
            es = self.sample_est[i, :k]
            # Poses to the millimetre and the microradian, which RunLog layout 3 stores in
            # whole steps without a rest (at_stored_precision makes new arrays: no copies).
            truth = Trajectory(t, gt[:, :2], gt[:, 2], "ground_truth")
            estimate = Trajectory(t.copy(), es[:, :2], es[:, 2], "estimate")
            trajectories[r.rid] = {
                "ground_truth": truth.at_stored_precision(),
                "estimate": estimate.at_stored_precision(),
            }
        snaps = [
            MapSnapshot(
                fleet.t, r.rid, to_occupancy_grid(r.logodds, fleet.res, fleet.origin), r.first_known
            )
            for r in robots
        ]
        maps = [r.logodds for r in robots]
        merged = maps[0] if len(maps) == 1 else merger.fuse(maps[0], merger.combine(maps[1:]))
        fk = robots[0].first_known.copy()
        for r in robots[1:]:
            np.fmin(fk, r.first_known, out=fk)
        snaps.append(
            MapSnapshot(
                fleet.t,
                MERGED,
                to_occupancy_grid(np.asarray(merged, dtype=np.float32), fleet.res, fleet.origin),
                fk,
            )
        )
        setup = fleet.setup
        run_id = (
            f"{setup.id.replace('/', '--')}--{options.explorer}-{options.merger}"
            f"--r{options.run_index}-s{options.seed}"
        )
        meta = RunMeta(
            run_id=run_id,
            setup_id=setup.id,
            setup_hash=setup_hash,
            algorithm=AlgorithmInfo(explorer=options.explorer, merger=options.merger),
            seed=options.seed,
            run_index=options.run_index,
            clock="simulation",
            status=end.status,
            error=end.error,
            robots=tuple(r.rid for r in robots),
            start_time_s=0.0,
            end_time_s=fleet.t,
            sim_time_s=fleet.t,
            wall_time_s=end.wall_s,
            software=software(),
            notes={
                "simulator": {
                    "dt_s": DT_S,
                    "exchange_period_s": EXCHANGE_PERIOD_S,
                    "planning_cell_m": fleet.block_m,
                    "laser_backend": options.laser_backend,
                },
                "coverage": fleet.coverage(),
                "collisions": sum(1 for e in fleet.events if e.kind == "collision"),
            },
        )
        return RunLog(
            meta=meta, trajectories=trajectories, maps=InMemoryMaps(snaps), events=fleet.events
        )


__all__ = ["RecordingStage", "RunEnd", "software"]
