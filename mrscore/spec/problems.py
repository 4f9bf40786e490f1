"""Problems found in a document, and the errors that carry them.

A :class:`Problem` is one finding: the file, the dotted field path, the offending value, what is
wrong and how to fix it. Loading raises :class:`DocumentError` (or
:class:`DocumentVersionError`) whose message is the problems' one-line forms, one per line, and
whose ``problems`` attribute lists them for ``mrscore validate``.
"""

from __future__ import annotations

import difflib
import math
import types
import typing
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

from pydantic import BaseModel, ValidationError

from mrscore.errors import MrscoreError, SpecError, SpecVersionError, problem

#: ``info`` says what could not be checked; it is no problem, and ``--strict`` leaves it so.
Severity = Literal["error", "warning", "info"]


@dataclass(frozen=True)
class Problem:
    """One finding about one document.

    Attributes:
        file: the document as the user named it (a path string or an id).
        field: dotted path of the field (list indices as numbers), or ``None`` for the file.
        value: the offending value as read (``None`` when the field is missing).
        message: what is wrong.
        fix: how to fix it, or ``None``.
        severity: ``"error"`` (the document is unusable) or ``"warning"`` (a likely mistake).
    """

    file: str
    field: str | None
    value: object
    message: str
    fix: str | None = None
    severity: Severity = "error"

    def line(self) -> str:
        """The one-line form ``file: field = value: message; fix`` (line breaks escaped)."""
        return one_line(problem(self.file, self.field, self.value, self.message, self.fix))

    def as_error(self) -> Problem:
        """The same problem with severity ``error`` (``--strict`` turns warnings into errors);
        an ``info`` stays one."""
        return self if self.severity == "info" else replace(self, severity="error")

    def to_dict(self) -> dict[str, Any]:
        """A JSON-safe mapping with keys file, field, value, severity, message, fix."""
        return {
            "file": self.file,
            "field": self.field,
            "value": json_safe(self.value),
            "severity": self.severity,
            "message": self.message,
            "fix": self.fix,
        }


#: Characters that str.splitlines() breaks on; a problem is always one line.
_BREAKS = {ord(c): repr(c)[1:-1] for c in "\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"}


def one_line(text: str) -> str:
    """``text`` with every line break written as an escape."""
    return text.translate(_BREAKS)


def json_safe(value: object, depth: int = 0) -> Any:
    """``value`` turned into something :func:`json.dumps` accepts (unknown types as repr)."""
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else repr(value)
    if depth > 8:
        return repr(value)[:200]
    if isinstance(value, Mapping):
        return {str(k): json_safe(v, depth + 1) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v, depth + 1) for v in value]
    return repr(value)[:200]


def _message(problems: Sequence[Problem]) -> str:
    return "\n".join(p.line() for p in problems) or "invalid document"


class DocumentError(SpecError):
    """A document does not follow the specification; ``problems`` lists every finding."""

    def __init__(self, problems: Iterable[Problem]) -> None:
        self.problems: list[Problem] = list(problems)
        super().__init__(_message(self.problems))


class DocumentVersionError(SpecVersionError):
    """A document's format version is newer than this library knows, or has no migration."""

    def __init__(self, problems: Iterable[Problem]) -> None:
        self.problems: list[Problem] = list(problems)
        super().__init__(_message(self.problems))


def document_error(
    file: str, field: str | None, value: object, message: str, fix: str | None = None
) -> DocumentError:
    """A :class:`DocumentError` of one problem (see :class:`Problem` for the arguments)."""
    return DocumentError([Problem(file=file, field=field, value=value, message=message, fix=fix)])


def problems_of(exc: MrscoreError, file: str) -> list[Problem]:
    """The problems an error carries, or one problem made from its message."""
    if isinstance(exc, DocumentError | DocumentVersionError) and exc.problems:
        return list(exc.problems)
    text = str(exc)
    # Messages of other errors already start with the file name; do not repeat it.
    if text.startswith(f"{file}:"):
        text = text[len(file) + 1 :].lstrip()
    return [Problem(file=file, field=None, value=None, message=text)]


# --------------------------------------------------------------------------- pydantic errors

#: Unit words by field-name suffix, longest first, for fixes such as "give a value above 0 m/s".
_UNIT_SUFFIXES = (
    ("_rad_per_sqrt_s", "rad/√s"),
    ("_m_per_sqrt_s", "m/√s"),
    ("_rad_s2", "rad/s²"),
    ("_m_s2", "m/s²"),
    ("_rad_s", "rad/s"),
    ("_mbit_s", "Mbit/s"),
    ("_m_s", "m/s"),
    ("_m2", "m²"),
    ("_ghz", "GHz"),
    ("_hz", "Hz"),
    ("_deg", "degrees"),
    ("_rad", "radians"),
    ("_db", "dB"),
    ("_gb", "GB"),
    ("_m", "metres"),
    ("_s", "seconds"),
)


def _unit_of(field: str) -> str:
    for suffix, unit in _UNIT_SUFFIXES:
        if field.endswith(suffix):
            return f" {unit}"
    return ""


def _unwrap(annotation: Any) -> list[Any]:
    """The concrete types an annotation allows (Annotated and unions taken apart)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _unwrap(typing.get_args(annotation)[0])
    if origin is typing.Union or origin is types.UnionType:
        out: list[Any] = []
        for arg in typing.get_args(annotation):
            out.extend(_unwrap(arg))
        return out
    return [annotation]


def _model_of(annotation: Any, data: object) -> type[BaseModel] | None:
    """The model among ``annotation``'s members that ``data`` is meant to be (by its kind)."""
    models = [t for t in _unwrap(annotation) if isinstance(t, type) and issubclass(t, BaseModel)]
    if len(models) > 1 and isinstance(data, Mapping):
        for model in models:
            field = model.model_fields.get("kind")
            if field is not None and data.get("kind") in typing.get_args(field.annotation):
                return model
    return models[0] if models else None


def _fields_at(model: type[BaseModel], data: object, path: Sequence[object]) -> list[str]:
    """Field names of the model at ``path`` inside ``model``, [] when it is not a model."""
    annotation: Any = model
    current: object = data
    for seg in path:
        kinds = _unwrap(annotation)
        target = _model_of(annotation, current)
        if target is not None and isinstance(seg, str) and seg in target.model_fields:
            annotation = target.model_fields[seg].annotation
        else:
            containers = [t for t in kinds if typing.get_origin(t) in (tuple, list, dict)]
            if not containers:
                return []
            origin = typing.get_origin(containers[0])
            args = typing.get_args(containers[0])
            if not args:
                annotation = Any
            elif origin is dict:
                annotation = args[-1]
            elif origin is tuple and args[-1] is not Ellipsis:
                annotation = args[seg] if isinstance(seg, int) and seg < len(args) else Any
            else:
                annotation = args[0]
        if isinstance(current, Mapping):
            current = current.get(seg)
        elif isinstance(current, list | tuple) and isinstance(seg, int) and 0 <= seg < len(current):
            current = current[seg]
        else:
            current = None
    target = _model_of(annotation, current)
    return list(target.model_fields) if target is not None else []


def _data_path(data: object, loc: Sequence[object]) -> tuple[list[object], bool]:
    """The path in the document that ``loc`` names, with pydantic's union tags left out.

    Returns the path and whether it exists in the document.
    """
    path: list[object] = []
    current: object = data
    for i, seg in enumerate(loc):
        in_mapping = isinstance(current, Mapping) and seg in current
        in_list = (
            isinstance(current, list | tuple) and isinstance(seg, int) and 0 <= seg < len(current)
        )
        if in_mapping or in_list:
            path.append(seg)
            current = current[seg]  # type: ignore[index]
        elif isinstance(current, Mapping) and current.get("kind") == seg:
            continue  # the tag of a discriminated union, not a key of the document
        elif seg == "[key]":
            continue
        elif i == len(loc) - 1:
            path.append(seg)
            return path, False
        # any other segment is a union member's label (e.g. "int", "list[...]"): not a key
    return path, True


def segment(seg: object) -> str:
    """One segment of a dotted field path as problems show it."""
    # A key that would make the dotted path ambiguous or unprintable is shown quoted.
    if isinstance(seg, str) and seg and seg.isprintable() and "." not in seg and " " not in seg:
        return seg
    return str(seg) if isinstance(seg, int) else repr(seg)


def _fix_for(err_type: str, field: str, ctx: Mapping[str, Any]) -> str | None:
    unit = _unit_of(field)
    name = field.rsplit(".", 1)[-1]
    bounds = {
        "greater_than": ("above", "gt"),
        "greater_than_equal": ("of at least", "ge"),
        "less_than": ("below", "lt"),
        "less_than_equal": ("of at most", "le"),
    }
    if err_type == "missing":
        return f"add {name}" + (f" (in{unit})" if unit else "")
    if err_type in bounds:
        word, key = bounds[err_type]
        bound = ctx.get(key)
        shown = f"{bound:g}" if isinstance(bound, float) else str(bound)
        return f"give a value {word} {shown}{unit}"
    if err_type.endswith("_parsing") or err_type.endswith("_type"):
        if "float" in err_type or "int" in err_type:
            return f"write a plain number{unit and ' of' + unit}"
        if "bool" in err_type:
            return "write true or false"
        if "string" in err_type:
            return "write a string (quote it)"
        if "dict" in err_type or "model" in err_type:
            return "write a mapping of key: value pairs"
        if "list" in err_type or "tuple" in err_type:
            return "write a list"
    if err_type == "literal_error":
        return "use one of the listed values"
    if err_type == "union_tag_invalid":
        return f"set kind to one of {ctx.get('expected_tags', 'the known kinds')}"
    if err_type == "union_tag_not_found":
        return "add a kind: field"
    if err_type == "string_pattern_mismatch":
        if field.rsplit(".", 1)[-1] in ("id", "setup_id"):
            return "use an id of the form namespace/name-vN in lowercase, e.g. lab/maze-v1"
        return "use letters, digits, '_' and '-' only, starting with a letter"
    if err_type == "too_short":
        return f"give at least {ctx.get('min_length', 1)} item(s)"
    if err_type == "too_long":
        return f"give at most {ctx.get('max_length')} item(s)"
    if err_type == "finite_number":
        return "use a finite number"
    return None


_NUMBER_TYPES = frozenset(
    {"int_type", "int_parsing", "float_type", "float_parsing", "int_from_float"}
)


def _number_type_problem(err_type: str, value: object, field: str) -> tuple[str, str]:
    """Message and fix for a value of the wrong type where a number is expected."""
    unit = _unit_of(field)
    number = "an integer" if err_type.startswith("int") else "a number"
    plain = f"write {number}{unit and ' of' + unit} without quotes"
    if isinstance(value, bool):
        return f"must be {number}, not the boolean {str(value).lower()}", f"write {number}{unit}"
    if isinstance(value, str):
        return f"must be {number}, not a string", plain
    if isinstance(value, float) and number == "an integer":
        return "must be an integer, not a number with a fraction or exponent", (
            "write it without a decimal point"
        )
    if value is None:
        return f"must be {number}, not empty (null)", f"write {number}{unit}"
    if isinstance(value, Mapping):
        return f"must be {number}, not a mapping", f"write {number}{unit}"
    if isinstance(value, list | tuple):
        return f"must be {number}, not a list", f"write {number}{unit}"
    return f"must be {number}, not {type(value).__name__}", plain


def validation_problems(
    exc: ValidationError,
    data: object,
    source: str,
    model: type[BaseModel] | None = None,
    field_prefix: str = "",
) -> list[Problem]:
    """The problems of a pydantic :class:`ValidationError` raised for ``data``.

    Args:
        exc: the error.
        data: the document that was validated (to recover the field path and its value).
        source: the file (or id) named in every problem.
        model: the model validated, to suggest the closest field name for a typo.
        field_prefix: prepended to every field path (e.g. where ``data`` sits in a file).
    """
    out: list[Problem] = []
    typed: set[str] = set()
    for err in exc.errors(include_url=False):
        err_type = str(err["type"])
        ctx: Mapping[str, Any] = err.get("ctx") or {}
        raw_input = err.get("input")
        if (
            err_type == "too_short"
            and isinstance(raw_input, list | tuple)
            and len(raw_input) >= int(ctx.get("min_length", 0))
        ):
            continue  # pydantic's echo of errors inside the items; those are reported
        path, _ = _data_path(data, err["loc"])
        field = ".".join(segment(p) for p in path)
        if field_prefix:
            field = f"{field_prefix}.{field}" if field else field_prefix
        message = str(err["msg"])
        if message.startswith("Value error, "):
            message = message[len("Value error, ") :]
        elif message.startswith("Assertion failed, "):
            message = message[len("Assertion failed, ") :]
        message = message[:1].lower() + message[1:]
        value: object = None if err_type == "missing" else raw_input
        if isinstance(value, Mapping | list | tuple) and len(repr(value)) > 60:
            value = None  # a whole section; the field path says which
        fix = _fix_for(err_type, field, ctx)
        if "field_path" in ctx:
            # A check across fields names the field to change (see Setup's grid bound).
            where = str(ctx["field_path"])
            field = f"{field}.{where}" if field else where
            value = ctx.get("field_value")
            if "; " in message:
                message, fix = message.split("; ", 1)
        if err_type in _NUMBER_TYPES:
            if field in typed:
                continue  # the same value refused by another member of a union of numbers
            typed.add(field)
            message, fix = _number_type_problem(err_type, raw_input, field)
        if err_type == "extra_forbidden":
            message = "unknown field"
            known: list[str] = []
            if model is not None:
                known = _fields_at(model, data, path[:-1])
            name = str(path[-1]) if path else ""
            close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
            if close:
                fix = f"did you mean {close[0]!r}?"
            elif known:
                fix = "remove it; known fields here: " + ", ".join(sorted(known))
            else:
                fix = "remove it"
        out.append(Problem(file=source, field=field or None, value=value, message=message, fix=fix))
    if not out:
        out.append(Problem(file=source, field=None, value=None, message=str(exc)))
    return out


__all__ = [
    "DocumentError",
    "DocumentVersionError",
    "Problem",
    "Severity",
    "document_error",
    "json_safe",
    "one_line",
    "problems_of",
    "segment",
    "validation_problems",
]
