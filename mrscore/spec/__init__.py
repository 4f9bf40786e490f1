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

import lazy_loader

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

__getattr__, __dir__, _ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "base": ["SPEC_VERSION", "SpecModel"],
        "hashing": ["canonical_json", "setup_hash"],
        "loader": [
            "KINDS",
            "load_document",
            "load_setup",
            "load_setup_or_sweep",
            "load_sweep",
            "parse_document",
        ],
        "problems": ["DocumentError", "DocumentVersionError", "Problem"],
        "setup": ["Setup"],
        "sweep": ["Sweep", "expand"],
    },
)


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
