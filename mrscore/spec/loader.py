"""Loading any mrscore document: read → identify kind and version → migrate → validate.

Reading text into plain data, with every safety check, is :mod:`mrscore.spec.reading`; its
names (:func:`read_mapping`, :func:`parse_text`, the limits such as :data:`MAX_FILE_BYTES`)
are importable from here too. Every kind names its model in :data:`KINDS` as
``"module:Class"``; the module is imported only when a document of that kind is loaded, so
kinds defined elsewhere in mrscore plug in without import cycles.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from mrscore.errors import SpecError
from mrscore.registry import Registry
from mrscore.spec.base import SPEC_VERSION, SpecModel
from mrscore.spec.migrations import MigrationError, migrate, oldest_version
from mrscore.spec.problems import (
    DocumentError,
    DocumentVersionError,
    Problem,
    document_error,
    validation_problems,
)
from mrscore.spec.reading import (
    MAX_FILE_BYTES,
    MAX_INT_DIGITS,
    MAX_NESTING,
    MAX_NODES,
    parse_text,
    read_mapping,
)
from mrscore.spec.setup import Setup

if TYPE_CHECKING:
    from mrscore.spec.sweep import Sweep

M = TypeVar("M", bound=BaseModel)

#: kind -> its model, registered as ``"module:Class"`` and imported when a document of that
#: kind is first read. Every kind's model lives in this package (the file formats).
KINDS: Registry[type[SpecModel]] = Registry("kind", error=SpecError)
for _kind, _target in {
    "adapter_profile": "mrscore.spec.adapter_profile:AdapterProfile",
    "bundle": "mrscore.spec.bundle:BundleManifest",
    "geometry": "mrscore.spec.geometry:Geometry",
    "runlog": "mrscore.spec.runlog:RunMeta",
    "scorecard": "mrscore.spec.scorecard:ScoreCard",
    "setup": "mrscore.spec.setup:Setup",
    "sweep": "mrscore.spec.sweep:Sweep",
}.items():
    KINDS.register(_kind, _target)

#: The version every kind is migrated to; versions above it are refused.
CURRENT_VERSIONS: dict[str, int] = dict.fromkeys(KINDS.names(), SPEC_VERSION)


def register_kind(kind: str, target: str, version: int = SPEC_VERSION) -> None:
    """Make documents of ``kind`` loadable: ``target`` is ``"module:Class"`` of its model (a
    :class:`~mrscore.spec.base.SpecModel`), imported on first use; ``version`` is its current
    format version."""
    KINDS.register(kind, target)
    CURRENT_VERSIONS[kind] = version


def unregister_kind(kind: str) -> None:
    """Forget ``kind`` (a kind that is not registered is ignored)."""
    KINDS.unregister(kind)
    CURRENT_VERSIONS.pop(kind, None)


# --------------------------------------------------------------------------- identifying


def known_kinds() -> list[str]:
    """Every kind name, sorted."""
    return KINDS.names()


def model_for_kind(kind: str, source: str = "<document>") -> type[SpecModel]:
    """The model class of ``kind``, imported on first use.

    Raises:
        DocumentError: the kind is unknown, or its model cannot be imported.
    """
    if kind not in KINDS:
        raise _unknown_kind(kind, source)
    try:
        model = KINDS.get(kind)
    except SpecError as exc:
        raise document_error(
            source,
            "kind",
            kind,
            f"documents of kind {kind!r} cannot be read ({exc})",
            "install a complete mrscore release",
        ) from None
    if not (isinstance(model, type) and issubclass(model, SpecModel)):
        raise document_error(
            source,
            "kind",
            kind,
            f"documents of kind {kind!r} cannot be read: it is not a spec model",
            "install a complete mrscore release",
        )
    return model


def _unknown_kind(kind: object, source: str) -> DocumentError:
    close = difflib.get_close_matches(kind, KINDS.names(), n=1) if isinstance(kind, str) else []
    hint = f"did you mean {close[0]!r}? " if close else ""
    return document_error(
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
        raise document_error(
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
        raise document_error(
            source,
            "spec_version",
            None,
            "missing",
            f"add spec_version: {CURRENT_VERSIONS[kind]} (the current {kind} format)",
        )
    if isinstance(version, bool) or not isinstance(version, int):
        raise document_error(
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
        raise document_error(
            source, None, None, "the top level is not a mapping", "start with kind:"
        )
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
        raise document_error(
            source, None, None, "the document is nested too deeply", "flatten it"
        ) from None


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
    return document_error(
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
