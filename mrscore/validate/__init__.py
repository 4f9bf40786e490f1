"""``mrscore validate``: schema checks and lints for setups, sweeps, adapter profiles, RunLogs
and submission bundles.

:func:`validate_paths` never raises for bad input; every finding is a
:class:`~mrscore.spec.problems.Problem` (file, field, value, severity, message, fix) in the
returned :class:`ValidationReport`.

The names are imported on first use, so that registering the command line verb stays cheap.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import lazy_loader

if TYPE_CHECKING:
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

__getattr__, __dir__, _ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "core": ["ValidationReport", "validate_paths", "validate_setup", "validate_sweep"],
        "lints": ["LASER_NOMINAL_RANGE_M", "nominal_laser", "setup_lints", "sweep_lints"],
    },
)


__all__ = [
    "LASER_NOMINAL_RANGE_M",
    "ValidationReport",
    "nominal_laser",
    "setup_lints",
    "sweep_lints",
    "validate_paths",
    "validate_setup",
    "validate_sweep",
]
