"""``mrscore validate``: schema checks and lints for setups, sweeps, adapter profiles, RunLogs
and submission bundles.

:func:`validate_paths` never raises for bad input; every finding is a
:class:`~mrscore.spec.problems.Problem` (file, field, value, severity, message, fix) in the
returned :class:`ValidationReport`.

The names are imported on first use, so that registering the command line verb stays cheap.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mrscore._lazy import lazy_exports

if TYPE_CHECKING:
    from mrscore.spec.problems import Problem
    from mrscore.validate.core import (
        ValidationReport,
        validate_paths,
        validate_setup,
        validate_sweep,
    )
    from mrscore.validate.lints import (
        LASER_NOMINAL_RANGE_M,
        nominal_laser,
        setup_lints,
        sweep_lints,
    )

_LAZY = {
    "LASER_NOMINAL_RANGE_M": "mrscore.validate.lints",
    "Problem": "mrscore.spec.problems",
    "ValidationReport": "mrscore.validate.core",
    "nominal_laser": "mrscore.validate.lints",
    "setup_lints": "mrscore.validate.lints",
    "sweep_lints": "mrscore.validate.lints",
    "validate_paths": "mrscore.validate.core",
    "validate_setup": "mrscore.validate.core",
    "validate_sweep": "mrscore.validate.core",
}


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())


__all__ = [
    "LASER_NOMINAL_RANGE_M",
    "Problem",
    "ValidationReport",
    "nominal_laser",
    "setup_lints",
    "sweep_lints",
    "validate_paths",
    "validate_setup",
    "validate_sweep",
]
