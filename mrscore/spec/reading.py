"""Reading text safely: a YAML or JSON file or string in, plain data (dicts, lists, scalars) out.

Files are YAML (loaded safely) or JSON, at most :data:`MAX_FILE_BYTES`. Reading refuses what
would be silently misread or exhaust the reader: a key given twice in one mapping, an integer
of more than :data:`MAX_INT_DIGITS` digits, YAML nested more than :data:`MAX_NESTING` deep,
aliases expanding to more than :data:`MAX_NODES` values, and the plain numbers YAML 1.1 reads
unlike anyone expects (``0600`` as octal, ``10:00`` as base 60). ``1e-3`` without a decimal
point is read as a number (YAML 1.2 and JSON), not as the string of YAML 1.1. What the data
means (its kind, version and fields) is :mod:`mrscore.spec.loader`'s business.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import yaml

from mrscore.spec.problems import DocumentError, document_error, segment

#: Files larger than this are refused before parsing (bytes).
MAX_FILE_BYTES = 16 * 1024 * 1024
#: A document whose YAML aliases expand to more nodes than this is refused.
MAX_NODES = 2_000_000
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


def _count_nodes(root: object, source: str) -> None:
    # YAML aliases share objects, so a small file can stand for an exponentially large tree
    # ("billion laughs"); count nodes as the validators would see them, with a budget.
    budget = MAX_NODES
    stack: list[object] = [root]
    while stack:
        node = stack.pop()
        budget -= 1
        if budget < 0:
            raise document_error(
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
        raise document_error(
            source, None, None, f"cannot read the file ({exc.strerror})", _read_fix(exc)
        ) from None
    if not p.is_file():
        raise document_error(
            source, None, None, "is not a file", "give the path of a .yaml or .json file"
        )
    if size > MAX_FILE_BYTES:
        raise document_error(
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
        raise document_error(
            source, None, None, f"cannot read the file ({exc.strerror})", _read_fix(exc)
        ) from None
    except UnicodeDecodeError as exc:
        raise document_error(
            source, None, None, f"is not UTF-8 text (byte {exc.start})", "save the file as UTF-8"
        ) from None
    return parse_text(text, source, as_json=p.suffix.lower() == ".json")


def _dotted(path: list[object]) -> str | None:
    return ".".join(segment(p) for p in path) or None


def _huge_int(digits: str, source: str, path: list[object], line: int | None) -> DocumentError:
    where = f" (line {line})" if line is not None else ""
    n = sum(ch.isdigit() for ch in digits)
    return document_error(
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
    return document_error(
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
    raise document_error(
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
                    raise document_error(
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
        raise document_error(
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
            raise document_error(
                source,
                None,
                None,
                f"line {exc.lineno}, column {exc.colno}: JSON syntax error: {exc.msg}",
                "fix the JSON syntax",
            ) from None
        except RecursionError:
            raise document_error(
                source, None, None, "JSON nested too deeply", "flatten it"
            ) from None
    else:
        try:
            data = _load_yaml(text, source)
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
            what = exc.problem or exc.context or "invalid YAML"
            raise document_error(
                source,
                None,
                None,
                f"{where}YAML syntax error: {what}",
                "fix the indentation or quote the value",
            ) from None
        except yaml.YAMLError as exc:
            raise document_error(
                source, None, None, f"YAML error: {exc}".replace("\n", " "), "fix the YAML"
            ) from None
        except RecursionError:
            raise document_error(
                source, None, None, "YAML nested too deeply", "flatten it"
            ) from None
    if not isinstance(data, dict):
        raise document_error(
            source,
            None,
            None,
            f"the top level is {'empty' if data is None else type(data).__name__}, not a mapping",
            "start the document with kind: and spec_version:",
        )
    _count_nodes(data, source)
    return data


__all__ = [
    "MAX_FILE_BYTES",
    "MAX_INT_DIGITS",
    "MAX_NESTING",
    "MAX_NODES",
    "parse_text",
    "read_mapping",
]
