"""The metric definitions (``docs/metrics.md``): the paper's five (Yan et al. 2015, §III) and
the extras. Each is registered once and computed from prepared :class:`MetricInputs`.

Definition set v2: every metric of a run is evaluated at one instant t_end; the explorable
region is 4-connected; resampling keeps thin walls. Every metric whose value those changes can
move is at version 2; ``docs/metrics.md`` lists what changed and why.

Shared parameters recorded with the values: the area basis, the scoring resolution, the
target fraction and the timeout; provenance records the choices made for this run (t0, the
end map, the pose source).
"""

from __future__ import annotations

from typing import Any

from mrscore.maps.grid import FREE, OCCUPIED
from mrscore.metrics.coverage import clock_s, normalised_area
from mrscore.metrics.inputs import MetricInputs
from mrscore.metrics.paths import MOTION_THRESHOLD_M, MOTION_THRESHOLD_RAD
from mrscore.metrics.registry import Outcome, metric

NO_MAP_HISTORY = "the input has no map history (a single final map)"
NO_MAP = "the run has no map"
NO_TRAJECTORIES = "the run has no trajectories"
EMPTY_REGION = "the explorable region is empty"


def _area_m2(inp: MetricInputs, cells: int) -> float:
    """``cells`` × a, rounded to 1e-9 m² so that 157,609 cells of 0.04 m² read 6304.36, not
    6304.3600000000015."""
    return round(cells * inp.cell_area_m2, 9)


def _area_params(inp: MetricInputs) -> dict[str, Any]:
    return {"area_basis": inp.area_basis, "resolution_m": inp.resolution_m}


def _time_params(inp: MetricInputs) -> dict[str, Any]:
    return {
        "target_fraction": inp.target_fraction,
        "timeout_s": inp.timeout_s,
        "motion_threshold_m": MOTION_THRESHOLD_M,
        "motion_threshold_rad": MOTION_THRESHOLD_RAD,
        **_area_params(inp),
    }


def _end_provenance(inp: MetricInputs) -> dict[str, Any]:
    if inp.end_map is None:
        return {}
    return {"end_map": inp.end_map.name, "end_map_choice": inp.end_map.choice}


def _t0_provenance(inp: MetricInputs) -> dict[str, Any]:
    return {"t0_s": inp.t0_s, "t0_source": inp.t0_source}


def _time_to(inp: MetricInputs, fraction: float, params: dict[str, Any]) -> Outcome:
    """First t with c(t) >= fraction, minus t0; censored at the timeout when not reached."""
    if not inp.map_time_known:
        return Outcome(None, params, NO_MAP_HISTORY)
    if not inp.series:
        return Outcome(None, params, NO_MAP)
    if inp.explorable_cells == 0:
        return Outcome(None, params, EMPTY_REGION)
    prov = {**_t0_provenance(inp), "coverage_source": inp.coverage_source}
    hit = inp.reaching(fraction)
    if hit is not None:
        elapsed = clock_s(max(hit[0], inp.t0_s) - inp.t0_s)
        if elapsed <= inp.timeout_s:
            return Outcome(
                elapsed,
                params,
                provenance={
                    **prov,
                    "reached_at_s": hit[0],
                    "reached_by": hit[1],
                    "censored": False,
                },
            )
    return Outcome(inp.timeout_s, params, provenance={**prov, "censored": True})


@metric(name="exploration_time", version=2, unit="s")
def exploration_time(inp: MetricInputs) -> Outcome:
    """Time from the first robot starting to move (t0) until at least one robot's map covers
    the target fraction of the explorable area; censored at the timeout when not reached."""
    return _time_to(inp, inp.target_fraction, _time_params(inp))


def _fleet_distance(inp: MetricInputs) -> tuple[float, dict[str, float]]:
    per_robot = dict(inp.distances_m)
    return sum(per_robot.values()), per_robot


def _pose_provenance(inp: MetricInputs) -> dict[str, Any]:
    sources = set(inp.pose_sources.values())
    return {
        "pose_source": sources.pop() if len(sources) == 1 else "mixed",
        "pose_sources": dict(inp.pose_sources),
        "from_s": inp.t0_s,
        "to_s": inp.t_end_s,
    }


@metric(name="exploration_cost", version=2, unit="m")
def exploration_cost(inp: MetricInputs) -> Outcome:
    """Sum over robots of the planar distance travelled between t0 and t_end (the instant the
    target was reached, else t0 + timeout, or the log's end if earlier)."""
    params = {"target_fraction": inp.target_fraction, "timeout_s": inp.timeout_s}
    if not inp.trajectories:
        return Outcome(None, params, NO_TRAJECTORIES)
    total, _ = _fleet_distance(inp)
    return Outcome(total, params, provenance=_pose_provenance(inp))


@metric(name="exploration_efficiency", version=2, unit="m2/m")
def exploration_efficiency(inp: MetricInputs) -> Outcome:
    """Explored area at t_end, M, divided by the exploration cost: m² discovered per metre
    travelled by the fleet."""
    params = {**_area_params(inp), "target_fraction": inp.target_fraction}
    if inp.end_map is None:
        return Outcome(None, params, NO_MAP)
    if not inp.trajectories:
        return Outcome(None, params, NO_TRAJECTORIES)
    cost, _ = _fleet_distance(inp)
    if cost <= 0:
        return Outcome(None, params, "the exploration cost is 0 m (no robot moved)")
    area = _area_m2(inp, inp.end_known_cells)
    return Outcome(
        area / cost, params, provenance={**_end_provenance(inp), **_pose_provenance(inp)}
    )


def _fraction_of_region(inp: MetricInputs, cells: float, params: dict[str, Any]) -> Outcome:
    if inp.end_map is None:
        return Outcome(None, params, NO_MAP)
    if inp.explorable_cells == 0:
        return Outcome(None, params, EMPTY_REGION)
    return Outcome(cells / inp.explorable_cells, params, provenance=_end_provenance(inp))


@metric(name="map_completeness", version=2, unit="fraction")
def map_completeness(inp: MetricInputs) -> Outcome:
    """Explored area M at t_end over the area P of the explorable region of the ground
    truth."""
    return _fraction_of_region(inp, inp.end_known_cells, _area_params(inp))


def _error_cells(inp: MetricInputs, tolerant: bool = False) -> int:
    return inp.end_error_cells_tolerant if tolerant else inp.end_error_cells


@metric(name="map_quality", version=2, unit="fraction")
def map_quality(inp: MetricInputs) -> Outcome:
    """(M − A(mapError)) / P: the explored area minus the area of the cells whose class
    differs from the ground truth (known cells beyond its extent included), over P."""
    params = _area_params(inp)
    if inp.end_map is None:
        return Outcome(None, params, NO_MAP)
    return _fraction_of_region(inp, inp.end_known_cells - _error_cells(inp), params)


# ---------------------------------------------------------------------------------- extras


@metric(name="explored_area", version=2, unit="m2")
def explored_area(inp: MetricInputs) -> Outcome:
    """M: the area of the explorable region known in the map at t_end."""
    if inp.end_map is None:
        return Outcome(None, _area_params(inp), NO_MAP)
    return Outcome(
        _area_m2(inp, inp.end_known_cells), _area_params(inp), provenance=_end_provenance(inp)
    )


@metric(name="explorable_area", version=2, unit="m2")
def explorable_area(inp: MetricInputs) -> Outcome:
    """P: the area of the explorable region of the ground truth."""
    return Outcome(_area_m2(inp, inp.explorable_cells), _area_params(inp))


@metric(name="map_error", version=2, unit="cells")
def map_error(inp: MetricInputs) -> Outcome:
    """The number of known cells of the map at t_end whose class differs from the ground truth
    (cells known beyond the ground truth's extent included)."""
    if inp.end_map is None:
        return Outcome(None, _area_params(inp), NO_MAP)
    return Outcome(
        _error_cells(inp),
        _area_params(inp),
        provenance={**_end_provenance(inp), "outside_cells": inp.end_map.outside_cells},
    )


@metric(name="map_quality_tolerant", version=2, unit="fraction")
def map_quality_tolerant(inp: MetricInputs) -> Outcome:
    """Map quality where an error cell with a ground-truth cell of the same class within k
    cells (Chebyshev distance) is not counted as an error."""
    params = {**_area_params(inp), "tolerance_cells": inp.tolerance_cells}
    if inp.end_map is None:
        return Outcome(None, params, NO_MAP)
    return _fraction_of_region(inp, inp.end_known_cells - _error_cells(inp, tolerant=True), params)


def _class_metric(inp: MetricInputs, cls: int, which: str) -> Outcome:
    params = _area_params(inp)
    if inp.end_map is None:
        return Outcome(None, params, NO_MAP)
    counts = inp.end_class_counts[cls]
    value = counts.precision if which == "precision" else counts.recall
    label = "free" if cls == FREE else "occupied"
    if value is None:
        why = (
            f"the map marks no {label} cell"
            if which == "precision"
            else f"the explorable region has no {label} cell"
        )
        return Outcome(None, params, why)
    return Outcome(value, params, provenance=_end_provenance(inp))


@metric(name="free_precision", version=2, unit="fraction")
def free_precision(inp: MetricInputs) -> Outcome:
    """Of the cells the end map marks free, the fraction free in the ground truth."""
    return _class_metric(inp, FREE, "precision")


@metric(name="free_recall", version=2, unit="fraction")
def free_recall(inp: MetricInputs) -> Outcome:
    """Of the free cells of the explorable region, the fraction the end map marks free."""
    return _class_metric(inp, FREE, "recall")


@metric(name="occupied_precision", version=2, unit="fraction")
def occupied_precision(inp: MetricInputs) -> Outcome:
    """Of the cells the end map marks occupied, the fraction occupied in the ground truth."""
    return _class_metric(inp, OCCUPIED, "precision")


@metric(name="occupied_recall", version=2, unit="fraction")
def occupied_recall(inp: MetricInputs) -> Outcome:
    """Of the occupied cells of the explorable region, the fraction the end map marks
    occupied."""
    return _class_metric(inp, OCCUPIED, "recall")


def _free_basis(inp: MetricInputs, with_errors: bool) -> Outcome:
    params = {"area_basis": "free", "resolution_m": inp.resolution_m}
    if inp.end_map is None:
        return Outcome(None, params, NO_MAP)
    region = inp.free_region
    if region is None:
        return Outcome(None, params, "no free-only region was given")
    n = int(region.sum())
    if n == 0:
        return Outcome(None, params, EMPTY_REGION)
    known = int(((inp.end_map.classes != -1) & region).sum())
    if with_errors:
        known -= _error_cells(inp)
    return Outcome(known / n, params, provenance=_end_provenance(inp))


@metric(name="map_completeness_free", version=2, unit="fraction")
def map_completeness_free(inp: MetricInputs) -> Outcome:
    """Map completeness on the free-only area basis: known cells of the free-only region
    (the FREE cells connected to the start) over its cells."""
    return _free_basis(inp, with_errors=False)


@metric(name="map_quality_free", version=2, unit="fraction")
def map_quality_free(inp: MetricInputs) -> Outcome:
    """Map quality on the free-only area basis."""
    return _free_basis(inp, with_errors=True)


@metric(name="normalised_coverage_area", version=2, unit="fraction")
def normalised_coverage_area(inp: MetricInputs) -> Outcome:
    """Area under the coverage curve c(t) over [t0, t_end] divided by (t_end − t0)
    (Couceiro et al.); 1 would mean everything was known from the start."""
    params = {**_area_params(inp), "sampling_rate_hz": inp.sampling_rate_hz}
    if not inp.map_time_known:
        return Outcome(None, params, NO_MAP_HISTORY)
    if not inp.series:
        return Outcome(None, params, NO_MAP)
    t, c = inp.curve
    value = normalised_area(t, c)
    if value is None:
        return Outcome(None, params, "the run has zero duration after t0")
    return Outcome(value, params, provenance={**_t0_provenance(inp), "t_end_s": inp.t_end_s})


def _register_time_to(percent: int) -> None:
    def time_to(inp: MetricInputs) -> Outcome:
        return _time_to(inp, percent / 100.0, {**_time_params(inp), "fraction": percent / 100.0})

    time_to.__doc__ = (
        f"Time from t0 until c(t) first reaches {percent} %; censored at the timeout when it "
        "does not."
    )
    metric(name=f"time_to_{percent}", version=2, unit="s")(time_to)


for _percent in (50, 90, 99):
    _register_time_to(_percent)


@metric(name="robot_distance", version=2, unit="m", per_robot=True)
def robot_distance(inp: MetricInputs) -> dict[str, Outcome]:
    """Planar distance each robot travelled between t0 and the end of the exploration."""
    _, per_robot = _fleet_distance(inp)
    params = {"target_fraction": inp.target_fraction, "timeout_s": inp.timeout_s}
    return {
        r: Outcome(d, params, provenance={"pose_source": inp.pose_sources.get(r)})
        for r, d in per_robot.items()
    }


def _shared(inp: MetricInputs, as_fraction: bool) -> Outcome:
    params = _area_params(inp)
    if inp.shared_cells is None:
        return Outcome(None, params, "the run has no per-robot maps")
    if as_fraction:
        if inp.explorable_cells == 0:
            return Outcome(None, params, EMPTY_REGION)
        return Outcome(inp.shared_cells / inp.explorable_cells, params)
    return Outcome(_area_m2(inp, inp.shared_cells), params)


@metric(name="shared_map_area", version=1, unit="m2")
def shared_map_area(inp: MetricInputs) -> Outcome:
    """Area of the explorable region known in the maps of two or more robots at t_end,
    whether each sensed it or received it by map exchange (it was called overlap_area in
    definition set v1)."""
    return _shared(inp, as_fraction=False)


@metric(name="shared_map_fraction", version=1, unit="fraction")
def shared_map_fraction(inp: MetricInputs) -> Outcome:
    """The shared map area over P."""
    return _shared(inp, as_fraction=True)


@metric(name="collisions", version=2, unit="count")
def collisions(inp: MetricInputs) -> Outcome:
    """Number of collision events of the run up to t_end."""
    return Outcome(inp.collisions)
