"""``mrscore validate``: schema checks and lints for setups, sweeps, adapter profiles, RunLogs
and submission bundles.

:func:`validate_paths` never raises for bad input; every finding is a
:class:`~mrscore.spec.problems.Problem` (file, field, value, severity, message, fix) in the
returned :class:`ValidationReport`.
"""

from mrscore.spec.problems import Problem
from mrscore.validate.core import ValidationReport, validate_paths, validate_setup, validate_sweep
from mrscore.validate.lints import LASER_NOMINAL_RANGE_M, nominal_laser, setup_lints, sweep_lints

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
