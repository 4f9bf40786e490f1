"""The specification: versioned, declarative file formats and how they are loaded.

Loading any document is read → identify kind and version → migrate older versions step by
step → validate (:func:`load_document`). Setups are one parameter vector of the benchmark
(:class:`Setup`); sweeps expand to many (:class:`Sweep`, :func:`expand`); every setup has a
content hash (:func:`setup_hash`) that travels with the results derived from it.
"""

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
