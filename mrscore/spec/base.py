"""The base of every spec model: frozen, strict about unknown fields."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

#: The current version of every file format mrscore writes. Each kind migrates to it on load.
SPEC_VERSION = 1


class SpecModel(BaseModel):
    """Frozen, ``extra="forbid"`` base: a typo in a file is an error, never silently ignored."""

    model_config = ConfigDict(frozen=True, extra="forbid", populate_by_name=False)
