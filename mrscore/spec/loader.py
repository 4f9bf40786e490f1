"""Loading any mrscore document: read → identify kind and version → migrate → validate.

Files are YAML (loaded safely) or JSON, at most :data:`MAX_FILE_BYTES`. Reading refuses what
would be silently misread or exhaust the reader: a key given twice in one mapping, an integer
of more than :data:`MAX_INT_DIGITS` digits, YAML nested more than :data:`MAX_NESTING` deep,
aliases expanding to more than :data:`MAX_NODES` values. ``1e-3`` without a decimal point is
read as a number (YAML 1.2 and JSON), not as the string of YAML 1.1. Every kind names its
model in :data:`KINDS` as ``"module:Class"``; the module is imported only when a document of
that kind is loaded, so kinds defined elsewhere in mrscore plug in without import cycles.
"""

from __future__ import annotations

import difflib
import importlib
import json
import re
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from mrscore.errors import SpecError
from mrscore.spec.base import SPEC_VERSION, SpecModel
from mrscore.spec.migrations import MigrationError, migrate, oldest_version
from mrscore.spec.problems import (
    DocumentError,
    DocumentVersionError,
    Problem,
    segment,
    validation_problems,
)
from mrscore.spec.setup import Setup

if TYPE_CHECKING:
    from mrscore.spec.sweep import Sweep

#: Files larger than this are refused before parsing (bytes).
MAX_FILE_BYTES = 16 * 1024 * 1024
#: A document whose YAML aliases expand to more nodes than this is refused.
MAX_NODES = 2_000_000

M = TypeVar("M", bound=BaseModel)

#: A YAML document nesting mappings and lists deeper than this is refused.
MAX_NESTING = 200
#: Integers with more digits than this are refused where they are read (no field needs more).
MAX_INT_DIGITS = 100

# libyaml's loader when present: the same safe subset of YAML, many times faster.
_BASE_LOADER: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

#: Plain scalars in exponent notation without a decimal point (``1e-9``, ``2E6``): numbers in
#: YAML 1.2 and JSON, but strings under YAML 1.1's float rule, which needs a ``.``.
_EXPONENT_FLOAT = re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$")

_INT_TAG = "tag:yaml.org,2002:int"
_FLOAT_TAG = "tag:yaml.org,2002:float"
_MERGE_TAG = "tag:yaml.org,2002:merge"


class _SpecLoader(_BASE_LOADER):  # type: ignore[misc]
    """The safe loader, reading ``1e-9`` as the number YAML 1.2 and JSON make of it."""


_SpecLoader.add_implicit_resolver("tag:yaml.org,2002:float", _EXPONENT_FLOAT, list("-+0123456789"))

#: kind -> "module:Class" of its model. Models of kinds defined elsewhere are imported lazily.
KINDS: dict[str, str] = {
    "adapter_profile": "mrscore.adapters.profile:AdapterProfile",
    "bundle": "mrscore.leaderboard.bundle:BundleManifest",
    "geometry": "mrscore.spec.geometry:Geometry",
    "runlog": "mrscore.runlog.model:RunMeta",
    "scorecard": "mrscore.scoring.scorecard:ScoreCard",
    "setup": "mrscore.spec.setup:Setup",
    "sweep": "mrscore.spec.sweep:Sweep",
}

#: The version every kind is migrated to; versions above it are refused.
CURRENT_VERSIONS: dict[str, int] = dict.fromkeys(KINDS, SPEC_VERSION)


def register_kind(kind: str, target: str, version: int = SPEC_VERSION) -> None:
    """Make documents of ``kind`` loadable: ``target`` is ``"module:Class"`` of its model (a
    :class:`~mrscore.spec.base.SpecModel`), imported on first use; ``version`` is its current
    format version."""
    KINDS[kind] = target
    CURRENT_VERSIONS[kind] = version


def _fail(
    source: str, field: str | None, value: object, what: str, fix: str | None = None
) -> DocumentError:
    return DocumentError([Problem(file=source, field=field, value=value, message=what, fix=fix)])


# --------------------------------------------------------------------------- reading


def _count_nodes(root: object, source: str) -> None:
    # YAML aliases share objects, so a small file can stand for an exponentially large tree
    # ("billion laughs"); count nodes as the validators would see them, with a budget.
    budget = MAX_NODES
    stack: list[object] = [root]
    while stack:
        node = stack.pop()
        budget -= 1
        if budget < 0:
            raise _fail(
                source,
                None,
                None,
                f"the document expands to more than {MAX_NODES} values (nested YAML aliases?)",
                "write the content out without recursive anchors",
            )
        if isinstance(node, dict):
            stack.extend(node.values())
        elif isinstance(node, list):
            stack.extend(node)


def _read_fix(exc: OSError) -> str:
    return "check its permissions" if isinstance(exc, PermissionError) else "check the path"


def read_mapping(path: str | Path) -> dict[str, Any]:
    """Read a YAML or JSON file whose top level is a mapping.

    ``.json`` files are parsed as JSON, anything else as YAML (``yaml.safe_load``: no tags that
    construct objects).

    Raises:
        DocumentError: the file is missing, too large, not UTF-8, not valid YAML/JSON, or its
            top level is not a mapping.
    """
    p = Path(path)
    source = str(path)
    try:
        size = p.stat().st_size
    except OSError as exc:
        raise _fail(
            source, None, None, f"cannot read the file ({exc.strerror})", _read_fix(exc)
        ) from None
    if not p.is_file():
        raise _fail(source, None, None, "is not a file", "give the path of a .yaml or .json file")
    if size > MAX_FILE_BYTES:
        raise _fail(
            source,
            None,
            None,
            f"file is {size} bytes, more than the limit of {MAX_FILE_BYTES} bytes",
            "keep spec documents small; put bulk data in separate files they reference",
        )
    try:
        with p.open("rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
        text = raw.decode("utf-8")
    except OSError as exc:
        raise _fail(
            source, None, None, f"cannot read the file ({exc.strerror})", _read_fix(exc)
        ) from None
    except UnicodeDecodeError as exc:
        raise _fail(
            source, None, None, f"is not UTF-8 text (byte {exc.start})", "save the file as UTF-8"
        ) from None
    return parse_text(text, source, as_json=p.suffix.lower() == ".json")


def _dotted(path: list[object]) -> str | None:
    return ".".join(segment(p) for p in path) or None


def _huge_int(digits: str, source: str, path: list[object], line: int | None) -> DocumentError:
    where = f" (line {line})" if line is not None else ""
    n = sum(ch.isdigit() for ch in digits)
    return _fail(
        source,
        _dotted(path),
        None,
        f"an integer of {n} digits{where} is too large; mrscore reads integers of at most "
        f"{MAX_INT_DIGITS} digits",
        "give a value in the field's range",
    )


def _duplicate(source: str, path: list[object], lines: tuple[int, int] | None) -> DocumentError:
    if lines is None:
        where = " more than once"
    elif lines[0] == lines[1]:
        where = f" twice on line {lines[0]}"
    else:
        where = f" on lines {lines[0]} and {lines[1]}"
    return _fail(
        source,
        _dotted(path),
        None,
        f"duplicate key: given{where}; only one value can count",
        "keep one of them",
    )


def _check_yaml11_number(
    loader: Any, node: yaml.ScalarNode, source: str, path: list[object]
) -> None:
    """Refuse the plain numbers YAML 1.1 reads unlike anyone expects: ``0600`` (octal, 384)
    and ``10:00`` (base 60, 600). YAML 1.2 and JSON read neither so."""
    text = node.value.replace("_", "").lstrip("+-")
    if ":" in text:
        why = "a colon makes it a base-60 number in YAML 1.1"
    elif node.tag == _INT_TAG and len(text) > 1 and text[0] == "0" and text[1].isdigit():
        why = "a leading zero makes it an octal number in YAML 1.1"
    else:
        return
    try:
        read = f", read as {loader.construct_object(node)!r}"
    except (ValueError, yaml.YAMLError):
        read = ""
    raise _fail(
        source,
        _dotted(path),
        node.value,
        f"{why}{read}",
        "write the number without leading zeros or colons, or quote it for text",
    )


def _check_nodes(loader: Any, root: yaml.Node, source: str) -> None:
    """Refuse duplicate keys and oversized integers in a composed YAML document (each node is
    visited once, however often aliases name it)."""
    seen: set[int] = set()
    stack: list[tuple[yaml.Node, list[object]]] = [(root, [])]
    while stack:
        node, path = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.ScalarNode):
            if node.tag == _INT_TAG and len(node.value) > MAX_INT_DIGITS:
                digits = node.value.replace("_", "")
                if sum(ch.isdigit() for ch in digits) > MAX_INT_DIGITS:
                    raise _huge_int(digits, source, path, node.start_mark.line + 1)
            if node.tag in (_INT_TAG, _FLOAT_TAG) and not node.style:
                _check_yaml11_number(loader, node, source, path)
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((child, [*path, i]) for i, child in enumerate(node.value))
        elif isinstance(node, yaml.MappingNode):
            lines: dict[object, int] = {}
            for key_node, value_node in node.value:
                if key_node.tag == _MERGE_TAG:
                    stack.append((value_node, path))  # merged mappings may be overridden
                    continue
                key: object = None
                if isinstance(key_node, yaml.ScalarNode):
                    stack.append((key_node, path))
                    if not (key_node.tag == _INT_TAG and len(key_node.value) > MAX_INT_DIGITS):
                        try:
                            key = loader.construct_object(key_node)
                            hash(key)
                        except (ValueError, TypeError, yaml.YAMLError):
                            key = None
                line = key_node.start_mark.line + 1
                if key is not None:
                    if key in lines:
                        raise _duplicate(source, [*path, key], (lines[key], line))
                    lines[key] = line
                stack.append((value_node, [*path, key if key is not None else "?"]))


def _nesting_bound(text: str) -> int:
    """An upper bound of the nesting depth of a YAML text: every collection starts on a new
    line or at one of ``[ { - ?``."""
    return text.count("\n") + 1 + sum(text.count(c) for c in "[{-?")


def _check_nesting(text: str, source: str) -> None:
    # libyaml's composer recurses in C: a few ten thousand nested collections overflow the
    # stack and kill the process. Its event parser does not recurse; count the depth there.
    if _nesting_bound(text) <= MAX_NESTING:
        return
    loader = _SpecLoader(text)
    depth = 0
    try:
        while loader.check_event():
            event = loader.get_event()
            if isinstance(event, yaml.CollectionStartEvent):
                depth += 1
                if depth > MAX_NESTING:
                    line = event.start_mark.line + 1 if event.start_mark else None
                    where = f"line {line}: " if line is not None else ""
                    raise _fail(
                        source,
                        None,
                        None,
                        f"{where}the document nests collections more than {MAX_NESTING} deep",
                        "flatten it",
                    )
            elif isinstance(event, yaml.CollectionEndEvent):
                depth -= 1
    except yaml.MarkedYAMLError as exc:
        # Newer PyYAML bounds the nesting itself (its scanner looks ahead of the events).
        if "nesting depth" not in str(exc.problem):
            raise
        mark = exc.problem_mark
        where = f"line {mark.line + 1}: " if mark is not None else ""
        raise _fail(
            source,
            None,
            None,
            f"{where}the document nests collections more than {MAX_NESTING} deep",
            "flatten it",
        ) from None
    finally:
        loader.dispose()


def _load_yaml(text: str, source: str) -> object:
    _check_nesting(text, source)
    loader = _SpecLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_nodes(loader, node, source)
        return loader.construct_document(node)
    finally:
        loader.dispose()


class _DuplicateKeys(dict[str, Any]):
    """A JSON object that gave some key more than once (``duplicates``)."""

    duplicates: list[str]


class _HugeInt(str):
    """A JSON integer with more than :data:`MAX_INT_DIGITS` digits, kept as its text."""


def _load_json(text: str, source: str) -> object:
    flagged = False

    def pairs(items: list[tuple[str, Any]]) -> dict[str, Any]:
        nonlocal flagged
        out: dict[str, Any] = {}
        dups: list[str] = []
        for k, v in items:
            if k in out:
                dups.append(k)
            out[k] = v
        if not dups:
            return out
        flagged = True
        marked = _DuplicateKeys(out)
        marked.duplicates = dups
        return marked

    def integer(digits: str) -> int | str:
        nonlocal flagged
        if len(digits.lstrip("-")) > MAX_INT_DIGITS:
            flagged = True
            return _HugeInt(digits)
        return int(digits)

    data = json.loads(text, object_pairs_hook=pairs, parse_int=integer)
    if flagged:
        stack: list[tuple[object, list[object]]] = [(data, [])]
        while stack:
            value, path = stack.pop()
            if isinstance(value, _HugeInt):
                raise _huge_int(value, source, path, None)
            if isinstance(value, _DuplicateKeys):
                raise _duplicate(source, [*path, value.duplicates[0]], None)
            if isinstance(value, dict):
                stack.extend((v, [*path, k]) for k, v in reversed(value.items()))
            elif isinstance(value, list):
                stack.extend((v, [*path, i]) for i, v in reversed(list(enumerate(value))))
    return data


def parse_text(text: str, source: str, *, as_json: bool = False) -> dict[str, Any]:
    """Parse YAML (or JSON) text whose top level must be a mapping; see :func:`read_mapping`."""
    data: object
    if as_json:
        try:
            data = _load_json(text, source)
        except json.JSONDecodeError as exc:
            raise _fail(
                source,
                None,
                None,
                f"line {exc.lineno}, column {exc.colno}: JSON syntax error: {exc.msg}",
                "fix the JSON syntax",
            ) from None
        except RecursionError:
            raise _fail(source, None, None, "JSON nested too deeply", "flatten it") from None
    else:
        try:
            data = _load_yaml(text, source)
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
            what = exc.problem or exc.context or "invalid YAML"
            raise _fail(
                source,
                None,
                None,
                f"{where}YAML syntax error: {what}",
                "fix the indentation or quote the value",
            ) from None
        except yaml.YAMLError as exc:
            raise _fail(
                source, None, None, f"YAML error: {exc}".replace("\n", " "), "fix the YAML"
            ) from None
        except RecursionError:
            raise _fail(source, None, None, "YAML nested too deeply", "flatten it") from None
    if not isinstance(data, dict):
        raise _fail(
            source,
            None,
            None,
            f"the top level is {'empty' if data is None else type(data).__name__}, not a mapping",
            "start the document with kind: and spec_version:",
        )
    _count_nodes(data, source)
    return data


# --------------------------------------------------------------------------- identifying


def known_kinds() -> list[str]:
    """Every kind name, sorted."""
    return sorted(KINDS)


def model_for_kind(kind: str, source: str = "<document>") -> type[SpecModel]:
    """The model class of ``kind``, imported on first use.

    Raises:
        DocumentError: the kind is unknown, or its module is not part of this installation.
    """
    target = KINDS.get(kind)
    if target is None:
        raise _unknown_kind(kind, source)
    module_name, _, class_name = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name is None or not module_name.startswith(exc.name):
            raise
        raise _fail(
            source,
            "kind",
            kind,
            f"documents of kind {kind!r} cannot be read: module {module_name} is not available "
            "in this installation",
            "install a complete mrscore release",
        ) from None
    model = getattr(module, class_name, None)
    if not (isinstance(model, type) and issubclass(model, SpecModel)):
        raise _fail(
            source,
            "kind",
            kind,
            f"documents of kind {kind!r} cannot be read: {target} is not a spec model",
            "install a complete mrscore release",
        )
    return model


def _unknown_kind(kind: object, source: str) -> DocumentError:
    close = difflib.get_close_matches(kind, KINDS, n=1) if isinstance(kind, str) else []
    hint = f"did you mean {close[0]!r}? " if close else ""
    return _fail(
        source, "kind", kind, "unknown kind", f"{hint}known kinds: {', '.join(known_kinds())}"
    )


def identify(data: Mapping[str, Any], source: str) -> tuple[str, int]:
    """The ``(kind, spec_version)`` of a document, before migration.

    A draft setup (v0) is recognised by ``version: 0`` and may lack ``kind``.

    Raises:
        DocumentError: ``kind`` or ``spec_version`` is missing or malformed.
    """
    kind = data.get("kind")
    draft = data.get("version")
    if "spec_version" not in data and type(draft) is int and draft == 0 and kind in (None, "setup"):
        return "setup", 0
    if kind is None:
        raise _fail(
            source,
            "kind",
            None,
            "missing: every mrscore document names its kind",
            f"add kind: one of {', '.join(known_kinds())}",
        )
    if not isinstance(kind, str) or kind not in KINDS:
        raise _unknown_kind(kind, source)
    version = data.get("spec_version")
    if version is None:
        raise _fail(
            source,
            "spec_version",
            None,
            "missing",
            f"add spec_version: {CURRENT_VERSIONS[kind]} (the current {kind} format)",
        )
    if isinstance(version, bool) or not isinstance(version, int):
        raise _fail(
            source, "spec_version", version, "must be an integer", "write e.g. spec_version: 1"
        )
    return kind, version


# --------------------------------------------------------------------------- parsing


def _migrated(kind: str, version: int, data: dict[str, Any], source: str) -> dict[str, Any]:
    current = CURRENT_VERSIONS[kind]
    if version > current:
        raise DocumentVersionError(
            [
                Problem(
                    file=source,
                    field="spec_version",
                    value=version,
                    message=(
                        f"this {kind} is in a newer format than this mrscore understands "
                        f"(it reads up to spec_version {current})"
                    ),
                    fix="upgrade mrscore: pip install --upgrade mrscore",
                )
            ]
        )
    oldest = oldest_version(kind, current)
    if version < oldest:
        raise DocumentVersionError(
            [
                Problem(
                    file=source,
                    field="spec_version",
                    value=version,
                    message=f"unknown {kind} version; versions {oldest} to {current} are known",
                    fix=f"set spec_version: {current} and follow the current format",
                )
            ]
        )
    try:
        return migrate(kind, data, version, current)
    except MigrationError as exc:
        raise DocumentError(
            [
                Problem(
                    file=source,
                    field=exc.field,
                    value=exc.value,
                    message=f"{exc.what} (while migrating {kind} v{version} to v{current})",
                    fix=exc.fix,
                )
            ]
        ) from None


def parse_document(data: Mapping[str, Any], source: str = "<document>") -> SpecModel:
    """Identify, migrate and validate a document already read into ``data``.

    Args:
        data: the document's top-level mapping.
        source: how errors name the document (usually its path).

    Raises:
        DocumentError: unknown or missing kind, a migration failure, or invalid content
            (``problems`` lists every finding, one per line in the message).
        DocumentVersionError: the version is newer than known, or older than any migration.
    """
    if not isinstance(data, Mapping):
        raise _fail(source, None, None, "the top level is not a mapping", "start with kind:")
    kind, version = identify(data, source)
    doc = _migrated(kind, version, dict(data), source)
    model = model_for_kind(kind, source)
    migrated_from = version if version != CURRENT_VERSIONS[kind] else None
    return _validate(model, doc, source, migrated_from)


def _validate(
    model: type[SpecModel], doc: dict[str, Any], source: str, migrated_from: int | None = None
) -> SpecModel:
    try:
        return model.model_validate(doc)
    except ValidationError as exc:
        problems = validation_problems(exc, doc, source, model)
        if migrated_from is not None:
            note = f" (after migrating from version {migrated_from})"
            problems = [
                Problem(p.file, p.field, p.value, p.message + note, p.fix, p.severity)
                for p in problems
            ]
        raise DocumentError(problems) from None
    except RecursionError:
        raise _fail(source, None, None, "the document is nested too deeply", "flatten it") from None


def validate_as(model: type[M], data: Mapping[str, Any], source: str) -> M:
    """Validate ``data`` against ``model`` and turn pydantic errors into a DocumentError.

    Raises:
        DocumentError: every problem of ``data``, each naming ``source``.
    """
    try:
        return model.model_validate(dict(data))
    except ValidationError as exc:
        raise DocumentError(validation_problems(exc, data, source, model)) from None


def _with_source(model: SpecModel, path: Path) -> SpecModel:
    if isinstance(model, Setup):
        return model.with_base_dir(path.resolve().parent)
    from mrscore.spec.sweep import Sweep

    if isinstance(model, Sweep):
        return model.with_base_dir(path.resolve().parent, source=str(path))
    return model


def load_document(path: str | Path) -> SpecModel:
    """Load any mrscore document from a YAML or JSON file.

    Setups and sweeps remember the folder of the file (``base_dir``), against which their
    relative ground-truth paths are resolved.

    Raises:
        DocumentError, DocumentVersionError: see :func:`read_mapping` and :func:`parse_document`.
    """
    p = Path(path)
    return _with_source(parse_document(read_mapping(p), str(path)), p)


def load_setup(path: str | Path) -> Setup:
    """Load a setup file (``base_dir`` set to its folder).

    Raises:
        SpecError: the file is not a valid setup (or is another kind of document).
    """
    model = load_document(path)
    if not isinstance(model, Setup):
        raise _wrong_kind(path, model, "setup")
    return model


def load_sweep(path: str | Path) -> Sweep:
    """Load a sweep file (``base_dir`` set to its folder).

    Raises:
        SpecError: the file is not a valid sweep.
    """
    from mrscore.spec.sweep import Sweep

    model = load_document(path)
    if not isinstance(model, Sweep):
        raise _wrong_kind(path, model, "sweep")
    return model


def load_setup_or_sweep(ref: str | Path) -> Setup | Sweep:
    """Load a file that holds either a setup or a sweep.

    Raises:
        SpecError: the file holds neither, or is invalid.
    """
    model = load_document(ref)
    if isinstance(model, Setup):
        return model  # without importing the sweep models
    from mrscore.spec.sweep import Sweep

    if not isinstance(model, Sweep):
        raise _wrong_kind(ref, model, "setup or sweep")
    return model


def dump_yaml(model: BaseModel) -> str:
    """A model as a YAML document in field order (every field, defaults included)."""
    return yaml.safe_dump(
        model.model_dump(mode="json"), sort_keys=False, allow_unicode=True, width=100
    )


def _wrong_kind(path: str | Path, model: SpecModel, wanted: str) -> SpecError:
    kind = getattr(model, "kind", type(model).__name__)
    return _fail(
        str(path), "kind", kind, f"expected a {wanted}", f"give the path of a {wanted} file"
    )


__all__ = [
    "CURRENT_VERSIONS",
    "KINDS",
    "MAX_FILE_BYTES",
    "MAX_INT_DIGITS",
    "MAX_NESTING",
    "MAX_NODES",
    "dump_yaml",
    "identify",
    "known_kinds",
    "load_document",
    "load_setup",
    "load_setup_or_sweep",
    "load_sweep",
    "model_for_kind",
    "parse_document",
    "parse_text",
    "read_mapping",
    "register_kind",
    "validate_as",
]
