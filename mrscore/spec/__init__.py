"""The specification: versioned, declarative file formats and how they are loaded.

Loading any document is read → identify kind and version → migrate older versions step by
step → validate (:func:`load_document`). Setups are one parameter vector of the benchmark
(:class:`Setup`); sweeps expand to many (:class:`Sweep`, :func:`expand`); every setup has a
content hash (:func:`setup_hash`) that travels with the results derived from it.

The names are imported on first use: importing one spec module (say
:mod:`mrscore.spec.base`) does not build every model.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mrscore._lazy import lazy_exports

if TYPE_CHECKING:
    from mrscore.spec.base import SPEC_VERSION, SpecModel
    from mrscore.spec.hashing import canonical_json, setup_hash
    from mrscore.spec.loader import (
        KINDS,
        load_document,
        load_setup,
        load_setup_or_sweep,
        load_sweep,
        parse_document,
    )
    from mrscore.spec.problems import DocumentError, DocumentVersionError, Problem
    from mrscore.spec.setup import Setup
    from mrscore.spec.sweep import Sweep, expand

_LAZY = {
    "DocumentError": "mrscore.spec.problems",
    "DocumentVersionError": "mrscore.spec.problems",
    "KINDS": "mrscore.spec.loader",
    "Problem": "mrscore.spec.problems",
    "SPEC_VERSION": "mrscore.spec.base",
    "Setup": "mrscore.spec.setup",
    "SpecModel": "mrscore.spec.base",
    "Sweep": "mrscore.spec.sweep",
    "canonical_json": "mrscore.spec.hashing",
    "expand": "mrscore.spec.sweep",
    "load_document": "mrscore.spec.loader",
    "load_setup": "mrscore.spec.loader",
    "load_setup_or_sweep": "mrscore.spec.loader",
    "load_sweep": "mrscore.spec.loader",
    "parse_document": "mrscore.spec.loader",
    "setup_hash": "mrscore.spec.hashing",
}


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())


__all__ = [
    "KINDS",
    "SPEC_VERSION",
    "DocumentError",
    "DocumentVersionError",
    "Problem",
    "Setup",
    "SpecModel",
    "Sweep",
    "canonical_json",
    "expand",
    "load_document",
    "load_setup",
    "load_setup_or_sweep",
    "load_sweep",
    "parse_document",
    "setup_hash",
]
