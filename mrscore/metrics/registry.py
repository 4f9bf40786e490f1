"""The metric registry: every metric is registered once, by decorator, with its name, version,
unit and description, and every value it produces is a :class:`MetricValue` stamped with them.

A metric function takes the :class:`~mrscore.metrics.inputs.MetricInputs` of one run and returns
a :class:`Outcome`; the decorator turns it into a ``MetricValue`` so the definition that
produced a number always travels with it.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from mrscore.errors import ScoringError
from mrscore.registry import Registry
from mrscore.spec.scorecard import MetricValue

if TYPE_CHECKING:
    from mrscore.metrics.inputs import MetricInputs

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


@dataclass(frozen=True)
class Outcome:
    """What a metric function computes: the value (None when undefined, with ``reason``), the
    parameters it used and where its inputs came from."""

    value: float | None
    params: dict[str, Any] = field(default_factory=dict)
    reason: str | None = None
    provenance: dict[str, Any] = field(default_factory=dict)


MetricFunction = Callable[["MetricInputs"], "Outcome | Mapping[str, Outcome]"]


@dataclass(frozen=True)
class MetricSpec:
    """A registered metric: its identity and the function that computes it.

    Attributes:
        name: the metric's name in the paper's words, e.g. ``exploration_time``.
        version: the definition version; bump it when the definition changes.
        unit: unit of the value (``s``, ``m``, ``m2``, ``m2/m``, ``fraction``, ``count``).
        description: one sentence, from the function's docstring.
        function: computes an :class:`Outcome` from the run's :class:`MetricInputs` (for a
            per-robot metric, a mapping robot name -> Outcome).
        per_robot: True when the metric has one value per robot.
    """

    name: str
    version: int
    unit: str
    description: str
    function: MetricFunction
    per_robot: bool = False

    def _stamp(self, out: Outcome, extra_params: Mapping[str, Any]) -> MetricValue:
        value = None if out.value is None else float(out.value)
        return MetricValue(
            name=self.name,
            version=self.version,
            value=value,
            unit=self.unit,
            params={**out.params, **extra_params},
            reason=out.reason,
            provenance=dict(out.provenance),
        )

    def evaluate(self, inputs: MetricInputs) -> dict[str, MetricValue]:
        """Run the metric on ``inputs``: ``{name: value}``, or for a per-robot metric
        ``{"name/robot": value}`` with the robot also in the value's params."""
        out = self.function(inputs)
        if isinstance(out, Outcome):
            return {self.name: self._stamp(out, {})}
        return {f"{self.name}/{r}": self._stamp(o, {"robot": r}) for r, o in sorted(out.items())}


#: Every metric definition, by name. Third-party metrics register with :func:`metric` in
#: their own module, which is imported before scoring.
_REGISTRY: Registry[MetricSpec] = Registry("metric", error=ScoringError)


def metric(
    *,
    name: str,
    version: int,
    unit: str,
    description: str | None = None,
    per_robot: bool = False,
) -> Callable[[MetricFunction], MetricFunction]:
    """Register the decorated function as metric ``name`` (definition ``version``, ``unit``);
    the description defaults to the docstring's first paragraph.

    Raises:
        ValueError: for a malformed name or version, or a name registered twice (a bug).
    """
    if not _NAME.match(name):
        msg = f"metric name {name!r} must be lowercase snake_case"
        raise ValueError(msg)
    if version < 1:
        msg = f"metric {name!r}: version {version} must be at least 1"
        raise ValueError(msg)

    def register(function: MetricFunction) -> MetricFunction:
        if name in _REGISTRY:
            msg = f"metric {name!r} is registered twice; one implementation per metric"
            raise ValueError(msg)
        doc = description or (function.__doc__ or "").strip().split("\n\n")[0]
        spec = MetricSpec(
            name=name,
            version=version,
            unit=unit,
            description=" ".join(doc.split()),
            function=function,
            per_robot=per_robot,
        )
        _REGISTRY.register(name, spec)
        return function

    return register
