"""The sweep kind: a base setup body plus axes that expand to concrete setups with stable ids.

An axis either patches the base (``values`` maps a value name to a mapping deep-merged into the
base: mappings merge, lists and scalars replace) or sets one field (``path``, dotted, integer
segments index lists, with ``values`` as a list or a name → value mapping, or an inclusive
``range``). Expansion is the cartesian product of the axes in their order, the last axis
varying fastest; concrete ids come from ``id_template`` with ``{axis}`` replaced by the value
name, and every concrete setup carries ``labels`` = {axis name: value name}.
"""

from __future__ import annotations

import copy
import itertools
import math
import re
from collections.abc import Collection, Iterator, Mapping
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    Field,
    PrivateAttr,
    Strict,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from mrscore.spec.base import SpecModel
from mrscore.spec.problems import DocumentError, Problem, validation_problems
from mrscore.spec.setup import Finite, Identifier, PositiveFloat, Setup, SetupId, StrictInt

#: Fields of a setup that a sweep's base (or an axis patch) may give.
BASE_FIELDS = ("description", "environment", "fleet", "protocol", "robot_types")

_PLACEHOLDER = re.compile(r"\{([^{}]*)\}")
#: Upper bound on the concrete setups of one sweep (a guard against a range typo).
MAX_SETUPS = 100_000

Scalar = int | float | str | bool


class ValueRange(SpecModel):
    """``start, start + step, ...`` up to and including ``stop``."""

    start: StrictInt | Finite
    stop: StrictInt | Finite
    step: Annotated[int, Strict(), Field(gt=0)] | PositiveFloat = 1

    @model_validator(mode="after")
    def _not_empty(self) -> ValueRange:
        if self.stop < self.start:
            msg = f"range stop {self.stop} is below start {self.start}; swap them"
            raise ValueError(msg)
        if (self.stop - self.start) / self.step >= MAX_SETUPS:
            msg = f"range has more than {MAX_SETUPS} values; check start, stop and step"
            raise ValueError(msg)
        return self

    def values(self) -> list[int | float]:
        """The values, ints when start, stop and step are all ints."""
        count = math.floor((self.stop - self.start) / self.step + 1e-9) + 1
        if all(isinstance(v, int) for v in (self.start, self.stop, self.step)):
            return [int(self.start + i * self.step) for i in range(count)]
        # Rounded so that 0.1 + 2 * 0.1 is named "0.3", not "0.30000000000000004".
        return [round(self.start + i * self.step, 10) for i in range(count)]


class Axis(SpecModel):
    """One axis of a sweep; see the module docstring."""

    name: Identifier
    path: Annotated[str, Field(pattern=r"^[A-Za-z0-9_]+(\.[A-Za-z0-9_]+)*$")] | None = None
    values: dict[str, Any] | list[Scalar] | None = None
    range: ValueRange | None = None

    @model_validator(mode="after")
    def _one_source(self) -> Axis:
        if (self.values is None) == (self.range is None):
            msg = f"axis {self.name!r} needs exactly one of values or range"
            raise ValueError(msg)
        if self.range is not None and self.path is None:
            msg = f"axis {self.name!r} has a range but no path; say which field the range sets"
            raise ValueError(msg)
        if self.path is None:
            if not isinstance(self.values, dict):
                msg = (
                    f"axis {self.name!r} without a path needs values as a mapping of value "
                    "name -> patch; or give a path for a list of values"
                )
                raise ValueError(msg)
            for key, patch in self.values.items():
                if not isinstance(patch, dict):
                    msg = (
                        f"axis {self.name!r} value {key!r} must be a patch (a mapping "
                        "deep-merged into the base), or give the axis a path"
                    )
                    raise ValueError(msg)
                unknown = sorted(set(patch) - set(BASE_FIELDS))
                if unknown:
                    msg = (
                        f"axis {self.name!r} value {key!r} patches {unknown}; a patch may "
                        f"only hold {list(BASE_FIELDS)}"
                    )
                    raise ValueError(msg)
        values = self.values if self.values is not None else []
        if len(values) == 0 and self.range is None:
            msg = f"axis {self.name!r} has no values"
            raise ValueError(msg)
        return self

    def items(self) -> list[tuple[str, Any]]:
        """``(value name, value)`` pairs in order; the value is a patch when ``path`` is None."""
        if self.range is not None:
            return [(_name(v), v) for v in self.range.values()]
        if isinstance(self.values, dict):
            return [(str(k), v) for k, v in self.values.items()]
        return [(_name(v), v) for v in self.values or []]


def _name(value: Scalar) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


class SweepAlgorithms(SpecModel):
    """Baselines ``mrscore run`` runs on every concrete setup (plugin names). A list left out
    means the default baselines; a list given must name at least one, each once."""

    explorers: tuple[Identifier, ...] = ()
    mergers: tuple[Identifier, ...] = ()

    @field_validator("explorers", "mergers")
    @classmethod
    def _named(cls, names: tuple[str, ...], info: ValidationInfo) -> tuple[str, ...]:
        if not names:
            msg = (
                f"is empty, so the run would fall back to the default {info.field_name}; name "
                f"at least one, or leave {info.field_name} out for the defaults"
            )
            raise ValueError(msg)
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            msg = f"names {repeated} more than once; list each once"
            raise ValueError(msg)
        return names


class Sweep(SpecModel):
    """A base setup body and axes; :func:`expand` gives the concrete setups."""

    kind: Literal["sweep"] = "sweep"
    spec_version: Literal[1] = 1
    id: SetupId
    #: Id of each concrete setup, ``{axis}`` replaced by the value name; must use every axis.
    id_template: str
    title: str | None = None
    #: Title of each concrete setup, with ``{axis}`` placeholders; default: title and labels.
    title_template: str | None = None
    description: str | None = None
    base: dict[str, Any]
    axes: tuple[Axis, ...] = Field(min_length=1)
    algorithms: SweepAlgorithms | None = None

    _base_dir: Path | None = PrivateAttr(default=None)
    _source: str | None = PrivateAttr(default=None)

    @model_validator(mode="after")
    def _consistent(self) -> Sweep:
        unknown = sorted(set(self.base) - set(BASE_FIELDS))
        if unknown:
            msg = (
                f"base holds {unknown}; a base is a setup body with only {list(BASE_FIELDS)} "
                "(the id, labels and title come from the templates)"
            )
            raise ValueError(msg)
        names = [a.name for a in self.axes]
        if len(set(names)) != len(names):
            msg = f"axes have duplicate names {names}; give each axis its own name"
            raise ValueError(msg)
        used = _PLACEHOLDER.findall(self.id_template)
        strangers = sorted(set(used) - set(names))
        if strangers:
            msg = f"id_template uses {strangers}, which are not axis names {names}"
            raise ValueError(msg)
        missing = [n for n in names if n not in used]
        if missing:
            msg = (
                f"id_template {self.id_template!r} does not use axes {missing}, so concrete "
                f"ids would repeat; add {{{missing[0]}}} to it"
            )
            raise ValueError(msg)
        if self.title_template is not None:
            strangers = sorted(set(_PLACEHOLDER.findall(self.title_template)) - set(names))
            if strangers:
                msg = f"title_template uses {strangers}, which are not axis names {names}"
                raise ValueError(msg)
        total = math.prod(len(a.items()) for a in self.axes)
        if total > MAX_SETUPS:
            msg = f"the sweep expands to {total} setups, more than {MAX_SETUPS}"
            raise ValueError(msg)
        return self

    @property
    def base_dir(self) -> Path | None:
        """Folder of the sweep file (relative ground-truth paths start there)."""
        return self._base_dir

    @property
    def source(self) -> str | None:
        """The file the sweep was loaded from, as named by the user."""
        return self._source

    def with_base_dir(self, base_dir: Path | None, source: str | None = None) -> Sweep:
        """This sweep remembering the folder (and file) it came from."""
        out = self.model_copy()
        out._base_dir = base_dir
        out._source = source if source is not None else self._source
        return out

    @property
    def size(self) -> int:
        """Number of concrete setups."""
        return math.prod(len(a.items()) for a in self.axes)

    def combinations(self) -> Iterator[tuple[tuple[Axis, str, Any], ...]]:
        """Every combination of axis values in expansion order: ``(axis, name, value)``."""
        per_axis = [[(axis, name, value) for name, value in axis.items()] for axis in self.axes]
        return itertools.product(*per_axis)


def substitute(template: str, names: Mapping[str, str]) -> str:
    """``template`` with every ``{axis}`` replaced by ``names[axis]`` (no format mini-language)."""
    return _PLACEHOLDER.sub(lambda m: names.get(m.group(1), m.group(0)), template)


def deep_merge(base: Mapping[str, Any], patch: Mapping[str, Any]) -> dict[str, Any]:
    """A new mapping: ``patch`` merged into ``base``; mappings merge, anything else replaces."""
    out = copy.deepcopy(dict(base))
    for key, value in patch.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def set_path(doc: dict[str, Any], path: str, value: Any) -> None:
    """Set the field at dotted ``path`` of ``doc`` in place; integer segments index lists.

    Missing mappings on the way are created; a list index must exist.

    Raises:
        ValueError: a segment runs into a scalar, or indexes past the end of a list.
    """
    segments = path.split(".")
    current: Any = doc
    for i, seg in enumerate(segments):
        last = i == len(segments) - 1
        where = ".".join(segments[: i + 1])
        if isinstance(current, list):
            if not seg.isdigit() or int(seg) >= len(current):
                msg = f"{where}: the list has {len(current)} items, so {seg!r} is no index"
                raise ValueError(msg)
            if last:
                current[int(seg)] = value
            else:
                current = current[int(seg)]
        elif isinstance(current, dict):
            if last:
                current[seg] = value
            else:
                if seg not in current:
                    current[seg] = {}
                current = current[seg]
        else:
            msg = f"{where}: the base has a {type(current).__name__} there, not a mapping or list"
            raise ValueError(msg)


def apply_axis_value(doc: Mapping[str, Any], axis: Axis, value: Any) -> dict[str, Any]:
    """A new setup body: ``doc`` with one axis value applied (patch merged, or path set).

    Raises:
        ValueError: the axis' path does not fit the body.
    """
    if axis.path is None:
        return deep_merge(doc, value)
    out = copy.deepcopy(dict(doc))
    set_path(out, axis.path, copy.deepcopy(value))
    return out


def _patched(patch: object, segments: list[str]) -> bool:
    """Whether a patch gives the field at ``segments`` (or a list or scalar above it, which
    replaces everything below)."""
    node = patch
    for seg in segments:
        if isinstance(node, dict):
            if seg not in node:
                return False
            node = node[seg]
        else:
            return True
    return True


def origin(sweep: Sweep, combo: tuple[tuple[Axis, str, Any], ...], field: str | None) -> str | None:
    """Where in the sweep file the value of a concrete setup's ``field`` comes from: the last
    axis of ``combo`` that sets it (``axes.I.range``, ``axes.I.values.NAME...``), else the base
    (``base.FIELD``); fields the templates make (id, labels, title) keep their name."""
    if field is None:
        return None
    segments = field.split(".")
    for axis, name, value in reversed(combo):
        index = sweep.axes.index(axis)
        if axis.path is None:
            if _patched(value, segments):
                return f"axes.{index}.values.{name}.{field}"
            continue
        own = axis.path.split(".")
        if segments[: len(own)] != own:
            continue
        rest = "".join(f".{seg}" for seg in segments[len(own) :])
        if axis.range is not None:
            return f"axes.{index}.range{rest}"
        if isinstance(axis.values, list):
            names = [n for n, _ in axis.items()]
            return f"axes.{index}.values.{names.index(name)}{rest}"
        return f"axes.{index}.values.{name}{rest}"
    if segments[0] in BASE_FIELDS:
        return f"base.{field}"
    return field


def expanded_ids(sweep: Sweep) -> list[str]:
    """The ids of the concrete setups of ``sweep``, in :func:`expand`'s order, made from the id
    template alone (nothing is built or validated)."""
    return [
        substitute(sweep.id_template, {axis.name: name for axis, name, _ in combo})
        for combo in sweep.combinations()
    ]


def expand(
    sweep: Sweep,
    base_dir: Path | None = None,
    *,
    source: str | None = None,
    only: Collection[str] | None = None,
) -> list[Setup]:
    """The concrete setups of ``sweep``, in a stable order (last axis fastest).

    Args:
        sweep: the sweep.
        base_dir: folder that relative ground-truth paths resolve against; default the sweep's.
        source: how errors name the sweep; default its file, else its id.
        only: build just the setups with these ids (the others are neither built nor
            validated); default all.

    Raises:
        DocumentError: an axis does not fit the base, two concrete ids collide, or a concrete
            setup is invalid (each problem names the setup and its axis values).
    """
    where = source or sweep.source or sweep.id
    folder = base_dir if base_dir is not None else sweep.base_dir
    setups: list[Setup] = []
    seen: dict[str, str] = {}
    failures: dict[tuple[str | None, str, str], list[str]] = {}
    first_problem: dict[tuple[str | None, str, str], Problem] = {}
    for combo in sweep.combinations():
        labels = {axis.name: name for axis, name, _ in combo}
        context = ", ".join(f"{k}={v}" for k, v in labels.items())
        setup_id = substitute(sweep.id_template, labels)
        if setup_id in seen:
            raise DocumentError(
                [
                    Problem(
                        where,
                        "id_template",
                        sweep.id_template,
                        f"gives the id {setup_id!r} to both ({seen[setup_id]}) and ({context})",
                        "use value names that differ",
                    )
                ]
            )
        seen[setup_id] = context
        if only is not None and setup_id not in only:
            continue
        body: dict[str, Any] = dict(sweep.base)
        for axis, name, value in combo:
            try:
                body = apply_axis_value(body, axis, value)
            except ValueError as exc:
                field = f"axes.{sweep.axes.index(axis)}.path"
                raise DocumentError(
                    [
                        Problem(
                            where,
                            field,
                            axis.path,
                            f"does not fit the base for {axis.name}={name}: {exc}",
                            "correct the path or add the field to the base",
                        )
                    ]
                ) from None
        doc = {"kind": "setup", "spec_version": 1, "id": setup_id, "labels": labels, **body}
        if sweep.title_template is not None:
            doc["title"] = substitute(sweep.title_template, labels)
        elif sweep.title is not None:
            doc["title"] = f"{sweep.title} ({context})"
        try:
            setup = Setup.model_validate(doc)
        except ValidationError as exc:
            for found in validation_problems(exc, doc, where, Setup):
                p = replace(found, field=origin(sweep, combo, found.field))
                key = (p.field, repr(p.value), p.message)
                failures.setdefault(key, []).append(f"{setup_id} ({context})")
                first_problem.setdefault(key, p)
            continue
        setups.append(setup.with_base_dir(folder))
    if failures:
        problems = []
        for key, ids in failures.items():
            p = first_problem[key]
            more = f" and {len(ids) - 1} more" if len(ids) > 1 else ""
            problems.append(
                Problem(
                    p.file,
                    p.field,
                    p.value,
                    f"{p.message} (in expanded setup {ids[0]}{more})",
                    p.fix,
                )
            )
        raise DocumentError(problems)
    return setups


__all__ = [
    "BASE_FIELDS",
    "MAX_SETUPS",
    "Axis",
    "Sweep",
    "SweepAlgorithms",
    "ValueRange",
    "apply_axis_value",
    "deep_merge",
    "expand",
    "origin",
    "set_path",
    "substitute",
]
