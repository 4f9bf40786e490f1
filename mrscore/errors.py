"""The error hierarchy. Every error a user can cause derives from :class:`MrscoreError`.

A message is one line that names the file, the field, the value, what is wrong and the fix,
for example ``setup.yaml: fleet.groups.0.count = 0: must be at least 1; set the number of
robots``. The CLI prints it as it is and exits 1; any other exception is a bug.
"""

from __future__ import annotations

from pathlib import Path


class MrscoreError(Exception):
    """Root of every error mrscore raises for bad input."""


class SpecError(MrscoreError):
    """A file does not follow the specification (schema, kind, version)."""


class SpecVersionError(SpecError):
    """A file's format version is newer than this library understands, or unknown."""


class RegistryError(MrscoreError):
    """An id is not in the reference setup database (or is an outdated version)."""


class GroundTruthError(MrscoreError):
    """The ground truth of a setup cannot be loaded or rasterised."""


class AdapterError(MrscoreError):
    """A foreign log (bag, map file, trajectory file) cannot be read."""


class ScoringError(MrscoreError):
    """A run cannot be scored against its setup."""


class SimulationError(MrscoreError):
    """The reference simulator cannot run a setup."""


class BundleError(MrscoreError):
    """A leaderboard submission bundle is malformed or unsafe."""


class ReportError(MrscoreError):
    """A report cannot be built from the given results."""


def problem(
    file: str | Path | None,
    field: str | None,
    value: object,
    what: str,
    fix: str | None = None,
) -> str:
    """Format the one-line message every error uses: ``file: field = value: what; fix``."""
    parts: list[str] = []
    if file is not None:
        parts.append(str(file))
    if field:
        shown = repr(value)
        if len(shown) > 80:
            shown = shown[:77] + "..."
        parts.append(f"{field} = {shown}" if value is not None else field)
    head = ": ".join(parts)
    tail = what if fix is None else f"{what}; {fix}"
    return f"{head}: {tail}" if head else tail
