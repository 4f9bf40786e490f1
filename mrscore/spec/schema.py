"""JSON Schemas of every kind, generated from the models into ``spec/v<N>/<kind>.schema.json``.

The committed schemas are checked against the models (``mrscore spec schemas --check`` and a
test), so the published format never drifts from what the library accepts.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mrscore._atomic import atomic_write_text
from mrscore.errors import MrscoreError
from mrscore.resources import data_dir
from mrscore.spec.base import SPEC_VERSION
from mrscore.spec.loader import CURRENT_VERSIONS, known_kinds, model_for_kind

JSON_SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"


def schema_for(kind: str) -> dict[str, Any]:
    """The JSON Schema of the current version of ``kind`` (validation mode).

    Raises:
        DocumentError: the kind is unknown or its model is not available.
    """
    model = model_for_kind(kind, f"<{kind} schema>")
    schema = model.model_json_schema(mode="validation")
    return {
        "$schema": JSON_SCHEMA_DIALECT,
        "title": schema.pop("title", model.__name__),
        "description": schema.pop("description", "") or f"mrscore {kind}",
        "x-mrscore-kind": kind,
        "x-mrscore-spec-version": CURRENT_VERSIONS[kind],
        **schema,
    }


def schema_text(kind: str) -> str:
    """The schema of ``kind`` as the JSON text written to disk (sorted keys, 2-space indent)."""
    return json.dumps(schema_for(kind), indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def default_schema_dir() -> Path:
    """``spec/v<SPEC_VERSION>/`` of the installed package (or the source checkout)."""
    return data_dir("spec") / f"v{SPEC_VERSION}"


def schema_path(out_dir: Path, kind: str) -> Path:
    """Where the schema of ``kind`` lives in ``out_dir``."""
    return out_dir / f"{kind}.schema.json"


@dataclass(frozen=True)
class SchemaStatus:
    """Whether the schema file of one kind matches its model.

    ``state`` is ``"ok"``, ``"missing"`` (no file), ``"outdated"`` (file differs) or
    ``"unavailable"`` (the kind's model is not part of this installation; ``detail`` says why).
    """

    kind: str
    path: Path
    state: str
    detail: str = ""


def _available(kind: str) -> tuple[str | None, str]:
    try:
        return schema_text(kind), ""
    except MrscoreError as exc:
        return None, str(exc)


def write_schemas(out_dir: Path | None = None) -> list[SchemaStatus]:
    """Write the schema of every available kind into ``out_dir`` (default
    :func:`default_schema_dir`); kinds whose model is not installed are skipped and reported.

    Returns:
        One status per kind: ``"ok"`` when written, ``"unavailable"`` when skipped.
    """
    folder = out_dir if out_dir is not None else default_schema_dir()
    folder.mkdir(parents=True, exist_ok=True)
    out: list[SchemaStatus] = []
    for kind in known_kinds():
        path = schema_path(folder, kind)
        text, detail = _available(kind)
        if text is None:
            out.append(SchemaStatus(kind, path, "unavailable", detail))
            continue
        atomic_write_text(path, text)
        out.append(SchemaStatus(kind, path, "ok"))
    return out


def check_schemas(out_dir: Path | None = None) -> list[SchemaStatus]:
    """Compare the schema files in ``out_dir`` (default :func:`default_schema_dir`) with the
    models, one status per kind (see :class:`SchemaStatus`)."""
    folder = out_dir if out_dir is not None else default_schema_dir()
    out: list[SchemaStatus] = []
    for kind in known_kinds():
        path = schema_path(folder, kind)
        text, detail = _available(kind)
        if text is None:
            out.append(SchemaStatus(kind, path, "unavailable", detail))
        elif not path.is_file():
            out.append(SchemaStatus(kind, path, "missing", "run: mrscore spec schemas"))
        elif path.read_text(encoding="utf-8") != text:
            out.append(SchemaStatus(kind, path, "outdated", "run: mrscore spec schemas"))
        else:
            out.append(SchemaStatus(kind, path, "ok"))
    return out


__all__ = [
    "JSON_SCHEMA_DIALECT",
    "SchemaStatus",
    "check_schemas",
    "default_schema_dir",
    "schema_for",
    "schema_path",
    "schema_text",
    "write_schemas",
]
