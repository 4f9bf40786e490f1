"""The exchange stage: linked robots send their maps, and received maps are merged in.

Every :data:`EXCHANGE_PERIOD_S` the links are taken from the setup's communication model
(:func:`mrscore.sim.comms.link_matrix`); within every connected group, each member receives the
combination of the maps of the members it hears (all the others when everyone hears everyone),
after the model's transfer delay. The greedy merger of a group that hears itself at once is
applied in one compiled pass (:func:`mrscore.sim.mapping.merge_group`), which merges only the
cells the maps' writers logged when the same group exchanged last time.

A merger that adds evidence (``own_evidence``, the probabilistic one) is sent every robot's
map of its own evidence instead (:attr:`FleetState.own_maps`), as it was at the exchange; a
robot keeps the last one it received from each teammate, and its map becomes ``fuse(its own
evidence, combine(those))``. Each robot's evidence is so counted once however often the maps
go round. A robot that adopts a received map clears its own footprint in it and the exchange
is recorded as an event.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from mrscore.sim.comms import link_matrix, transfer_delay_s
from mrscore.sim.mapping import (
    CHANGE_LOG_CELLS,
    adopt,
    adopt_evidence_sum,
    adopt_merge,
    clear_disc,
    merge_group,
)
from mrscore.sim.mergers import GreedyMerger, Merger, ProbabilisticMerger
from mrscore.sim.mergers.base import is_idempotent, others_combiner, uses_own_evidence
from mrscore.sim.stages.state import FleetState

#: Period of map exchanges between linked robots, seconds.
EXCHANGE_PERIOD_S = 1.0


@dataclass
class Pending:
    """A map on its way: applied to robot ``robot`` at ``apply_s``."""

    apply_s: float
    sent_s: float
    robot: int
    #: The combination of the senders' maps (None with ``evidence``).
    payload: npt.NDArray[np.float32] | None
    senders: tuple[str, ...]
    #: With an ``own_evidence`` merger: the senders' own-evidence maps by fleet index.
    evidence: dict[int, npt.NDArray[np.float32]] | None = None


@numba.njit(cache=True)
def components(links: npt.NDArray[np.bool_]) -> tuple[int, npt.NDArray[np.int64]]:
    """Connected components of the (symmetric) link matrix: their number and every robot's
    label, labels numbered in the order of their lowest robot index."""
    n = links.shape[0]
    labels = np.full(n, -1, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    count = 0
    for s in range(n):
        if labels[s] >= 0:
            continue
        labels[s] = count
        head, tail = 0, 1
        queue[0] = s
        while head < tail:
            u = queue[head]
            head += 1
            for v in range(n):
                if (links[u, v] or links[v, u]) and labels[v] < 0:
                    labels[v] = count
                    queue[tail] = v
                    tail += 1
        count += 1
    return count, labels


def leave_one_out(
    merger: Merger, maps: Sequence[npt.NDArray[np.float32]]
) -> list[npt.NDArray[np.float32]]:
    """For every map, the combination of all the others (prefix/suffix, 3n combines)."""
    n = len(maps)
    prefix: list[npt.NDArray[np.float32] | None] = [None] * (n + 1)
    suffix: list[npt.NDArray[np.float32] | None] = [None] * (n + 1)
    for i in range(n):
        prev = prefix[i]
        prefix[i + 1] = maps[i] if prev is None else merger.combine([prev, maps[i]])
    for i in range(n - 1, -1, -1):
        nxt = suffix[i + 1]
        suffix[i] = maps[i] if nxt is None else merger.combine([maps[i], nxt])
    out: list[npt.NDArray[np.float32]] = []
    for i in range(n):
        left, right = prefix[i], suffix[i + 1]
        parts = [m for m in (left, right) if m is not None]
        out.append(merger.combine(parts) if len(parts) > 1 else parts[0].copy())
    return out


class ExchangeStage:
    """Sends, delivers and merges maps; keeps :attr:`FleetState.links` up to date."""

    def __init__(self, fleet: FleetState, merger: Merger) -> None:
        self.fleet = fleet
        self.merger = merger
        self.pending: list[Pending] = []
        self.next_exchange_s = 0.0
        # The greedy merger has compiled passes fused with the adoption.
        self._builtin = type(merger) is GreedyMerger
        # A merger that adds evidence is sent the robots' own evidence; every robot keeps the
        # last own-evidence map it received from each teammate, by fleet index.
        self._own_evidence = uses_own_evidence(merger)
        # The built-in probabilistic merger: its combination of the others is a subtraction.
        self._additive = type(merger) is ProbabilisticMerger
        self.heard: list[dict[int, npt.NDArray[np.float32]]] = [{} for _ in fleet.robots]
        if self._own_evidence:
            fleet.own_maps = np.zeros_like(fleet.maps)
        # The groups merged in one compiled pass at the last exchange (their members in
        # fleet order): the same group's next pass merges only the logged cells.
        self._merged: set[tuple[int, ...]] = set()

    def step(self, occupied: npt.NDArray[np.uint8]) -> None:
        """Deliver the maps whose transfer ended and, when an exchange is due, send maps
        over the links of now (``occupied``: the current ground-truth grid's walls)."""
        fleet = self.fleet
        t = fleet.t
        comm = fleet.setup.fleet.communication
        robots = fleet.robots
        n = len(robots)
        if self.pending:
            keep: list[Pending] = []
            for p in self.pending:
                if p.apply_s <= t + 1e-9:
                    self._apply(p)
                else:
                    keep.append(p)
            self.pending = keep
        if n < 2 or t < self.next_exchange_s - 1e-9:
            return
        self.next_exchange_s += EXCHANGE_PERIOD_S
        xy = np.asarray([[r.x, r.y] for r in robots])
        fleet.links = link_matrix(comm, xy, occupied, fleet.origin[:2], fleet.res)
        fleet.note_links()
        links = fleet.links
        ncomp, labels = components(links)
        cells = fleet.shape[0] * fleet.shape[1]
        merged_before, self._merged = self._merged, set()
        for comp in range(ncomp):
            members = [int(i) for i in np.flatnonzero(labels == comp)]
            if len(members) < 2:
                continue
            if self._own_evidence:
                self._send_evidence(members, links, cells, t)
                continue
            sub = links[np.ix_(members, members)]
            maps = [robots[i].logodds for i in members]
            if bool(sub.sum() == len(members) * (len(members) - 1)):
                if self._builtin and transfer_delay_s(comm, len(members) - 1, cells) <= 1e-9:
                    # Everyone hears everyone at once: the built-in mergers in one pass.
                    group = tuple(members)
                    deltas, firsts = merge_group(
                        fleet.maps,
                        fleet.first_known,
                        fleet.explorable,
                        np.asarray(members, dtype=np.int64),
                        t,
                        fleet.change_log,
                        fleet.change_count,
                        group in merged_before,
                    )
                    self._merged.add(group)
                    for q, i in enumerate(members):
                        src = tuple(robots[j].rid for j in members if j != i)
                        self._adopted(i, int(deltas[q]), int(firsts[q]), src, t)
                    continue
                combine_others = others_combiner(self.merger)
                if is_idempotent(self.merger):
                    # One combination for the whole group; own cells come back unchanged.
                    everything = self.merger.combine(maps)
                    payloads = [everything] * len(members)
                elif combine_others is not None:
                    payloads = list(combine_others(maps))
                else:
                    payloads = leave_one_out(self.merger, maps)
                senders = [tuple(robots[j].rid for j in members if j != i) for i in members]
            else:
                payloads = []
                senders = []
                for i in members:
                    nb = [j for j in members if links[i, j]]
                    payloads.append(self.merger.combine([robots[j].logodds for j in nb]))
                    senders.append(tuple(robots[j].rid for j in nb))
            for i, payload, src in zip(members, payloads, senders, strict=True):
                delay = transfer_delay_s(comm, len(src), cells)
                p = Pending(t + delay, t, i, payload, src)
                if delay <= 1e-9:
                    self._apply(p)
                else:
                    self.pending.append(p)

    def _send_evidence(
        self, members: list[int], links: npt.NDArray[np.bool_], cells: int, t: float
    ) -> None:
        """Send the group's own-evidence maps as they are now to every member that hears
        their robots (one copy per robot, shared by its receivers)."""
        fleet = self.fleet
        own = fleet.own_maps
        assert own is not None
        comm = fleet.setup.fleet.communication
        robots = fleet.robots
        snapshots = {j: own[j].copy() for j in members}
        m = len(members)
        combine_others = others_combiner(self.merger)
        everyone = bool(links[np.ix_(members, members)].sum() == m * (m - 1))
        if everyone and combine_others is not None and transfer_delay_s(comm, m - 1, cells) <= 1e-9:
            # Everyone hears everyone at once: every member's combination of the others from
            # one pass (a member that still remembers a robot outside the group combines
            # that in too).
            evidence = [{j: snapshots[j] for j in members if j != i} for i in members]
            alone = [set(self.heard[i]) <= set(evidence[q]) for q, i in enumerate(members)]
            fast: dict[int, tuple[int, int]] = {}
            others = None
            if self._additive:
                # The built-in merger: one compiled pass over the group's own evidence for
                # every member that hears nobody else.
                targets = [i for q, i in enumerate(members) if alone[q]]
                if targets:
                    deltas, firsts = adopt_evidence_sum(
                        fleet.maps,
                        fleet.first_known,
                        fleet.explorable,
                        own,
                        np.asarray(members, dtype=np.int64),
                        np.asarray(targets, dtype=np.int64),
                        t,
                    )
                    fast = {
                        i: (int(d), int(f)) for i, d, f in zip(targets, deltas, firsts, strict=True)
                    }
            else:
                others = combine_others([snapshots[j] for j in members])
            for q, i in enumerate(members):
                src = tuple(robots[j].rid for j in members if j != i)
                if i in fast:
                    self.heard[i].update(evidence[q])
                    fleet.change_count[i] = CHANGE_LOG_CELLS + 1
                    self._adopted(i, *fast[i], src, t)
                    continue
                received = others[q] if (others is not None and alone[q]) else None
                self._apply(Pending(t, t, i, None, src, evidence[q]), received)
            return
        for i in members:
            nb = [j for j in members if j != i and links[i, j]]
            if not nb:
                continue
            src = tuple(robots[j].rid for j in nb)
            delay = transfer_delay_s(comm, len(src), cells)
            p = Pending(t + delay, t, i, None, src, {j: snapshots[j] for j in nb})
            if delay <= 1e-9:
                self._apply(p)
            else:
                self.pending.append(p)

    def _apply(self, p: Pending, received: npt.NDArray[np.float32] | None = None) -> None:
        """Deliver ``p``; with an own-evidence payload, ``received`` is the combination of
        every map the robot then remembers when the caller has it already."""
        fleet = self.fleet
        r = fleet.robots[p.robot]
        if self._builtin:
            # The greedy merger, fused with the adoption in one compiled pass.
            assert p.payload is not None
            delta_e, newly_all = adopt_merge(
                r.logodds, r.first_known, fleet.explorable, p.payload, fleet.t
            )
        else:
            own, payload = r.logodds, p.payload
            if p.evidence is not None:
                # Own evidence: the robot's scans and every teammate's last map as received.
                assert fleet.own_maps is not None
                own = fleet.own_maps[p.robot]
                heard = self.heard[p.robot]
                heard.update(p.evidence)
                if received is None:
                    maps = list(heard.values())
                    received = maps[0] if len(maps) == 1 else self.merger.combine(maps)
                payload = received
            assert payload is not None
            fused = self.merger.fuse(own, payload)
            delta_e, newly_all = adopt(
                r.logodds, r.first_known, fleet.explorable, fused.astype(np.float32), fleet.t
            )
        # Any cell may have changed: the robot's next group exchange merges whole maps.
        fleet.change_count[p.robot] = CHANGE_LOG_CELLS + 1
        self._adopted(p.robot, delta_e, newly_all, p.senders, p.sent_s)

    def _adopted(
        self, i: int, delta_e: int, newly_all: int, senders: tuple[str, ...], sent_s: float
    ) -> None:
        """What follows robot ``i``'s adoption of a received map: counts, the footprint, the
        event."""
        fleet = self.fleet
        r = fleet.robots[i]
        r.known_e += delta_e
        ox, oy = fleet.origin[0], fleet.origin[1]
        r.known_e += clear_disc(
            r.logodds,
            r.first_known,
            fleet.explorable,
            (r.ex - ox) / fleet.res,
            (r.ey - oy) / fleet.res,
            *fleet.footprints[r.locomotion.footprint_radius_m],
            fleet.t,
            fleet.change_log,
            fleet.change_count,
            i,
            r.logodds,  # the received map's footprint: not the robot's own evidence
            False,
        )
        r.map_changed = True
        if newly_all:
            fleet.event(
                "exchange",
                r.rid,
                senders=list(senders),
                sent_s=round(sent_s, 6),
                delay_s=round(fleet.t - sent_s, 6),
                new_cells=int(newly_all),
            )


__all__ = ["EXCHANGE_PERIOD_S", "ExchangeStage", "Pending", "components", "leave_one_out"]
