"""Where the data that ships with mrscore lives: the reference setup database, the adapter
profiles and the spec's JSON Schemas.

In a wheel they are packaged under ``mrscore/_data/``; in a source checkout (an editable
install) they are the top-level folders of the repository.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

DataName = Literal["reference_setups", "adapters", "spec"]


def data_dir(name: DataName) -> Path:
    """The folder of shipped data called ``name``."""
    packaged = Path(__file__).parent / "_data" / name
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parent.parent / name
