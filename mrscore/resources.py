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


#: Prefix of a path into the shipped reference setup database, as a setup's ground-truth
#: reference may give it: ``mrscore:paper2015/terrains/maze.geometry.yaml`` names the same
#: file in every installation, wherever the setup file itself is.
DATABASE_PREFIX = "mrscore:"


def resolve_setup_path(base_dir: Path | None, ref: str) -> Path:
    """The file a setup's path ``ref`` names: a database reference (:data:`DATABASE_PREFIX`),
    an absolute path, or a path relative to ``base_dir`` (the setup file's folder; None: the
    working directory)."""
    if ref.startswith(DATABASE_PREFIX):
        return data_dir("reference_setups") / ref[len(DATABASE_PREFIX) :]
    path = Path(ref)
    if path.is_absolute():
        return path
    return (base_dir if base_dir is not None else Path.cwd()) / path
