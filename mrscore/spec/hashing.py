"""Canonical JSON and the content hash of a setup.

The canonical JSON of a model is its full dump (defaults included, private attributes
excluded) with sorted keys, no whitespace, floats written as Python's shortest round-trip
repr and non-ASCII characters kept as UTF-8. The setup hash is the SHA-256 of the canonical
JSON of the setup in which the ground-truth reference also carries the SHA-256 of the files it
names, so that editing a terrain changes the hash. Nothing machine-specific (absolute folders,
modification times) enters it. A database reference (``mrscore:FAMILY/terrains/FILE``) enters
it as the family's own setup files name the file (``terrains/FILE``), so a reference setup
printed by ``mrscore setups show`` has the reference's hash.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from mrscore.errors import GroundTruthError, problem
from mrscore.spec.setup import GeometryGroundTruth, OccupancyMapGroundTruth, Setup

# (resolved path, size, mtime_ns) -> sha256; a sweep's setups share their terrain files.
_FILE_HASHES: dict[tuple[str, int, int], str] = {}
_CHUNK = 1 << 20


def canonical_json_of(data: Any) -> str:
    """Canonical JSON text of already-dumped data (mappings, lists, scalars).

    Raises:
        ValueError: the data holds NaN or infinity, which JSON cannot represent.
    """
    return json.dumps(
        data, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )


def canonical_json(model: BaseModel) -> str:
    """Canonical JSON of ``model`` (every field, defaults included; private attrs left out)."""
    return canonical_json_of(model.model_dump(mode="json"))


def sha256_hex(text: str) -> str:
    """Hex SHA-256 of the UTF-8 bytes of ``text``."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def file_sha256(path: Path) -> str:
    """Hex SHA-256 of the bytes of ``path`` (cached while the file is unchanged).

    Raises:
        OSError: the file cannot be read.
    """
    resolved = path.resolve()
    st = resolved.stat()
    key = (str(resolved), st.st_size, st.st_mtime_ns)
    cached = _FILE_HASHES.get(key)
    if cached is not None:
        return cached
    digest = hashlib.sha256()
    with resolved.open("rb") as fh:
        while chunk := fh.read(_CHUNK):
            digest.update(chunk)
    out = digest.hexdigest()
    _FILE_HASHES[key] = out
    return out


def _hash_of(setup: Setup, path: Path, field: str, shown: str) -> str:
    try:
        return file_sha256(path)
    except OSError as exc:
        msg = problem(
            setup.id,
            field,
            shown,
            f"cannot read {path} ({exc.strerror})",
            "fix the path; it is relative to the setup file's folder",
        )
        raise GroundTruthError(msg) from None


def map_image_path(yaml_path: Path, source: str = "") -> Path:
    """The image file that a map_server YAML names (``image:``, relative to the YAML's folder).

    Raises:
        GroundTruthError: the YAML cannot be read or has no ``image`` string.
    """
    from mrscore.errors import MrscoreError
    from mrscore.spec.loader import read_mapping

    try:
        data = read_mapping(yaml_path)
    except MrscoreError as exc:
        raise GroundTruthError(str(exc)) from None
    image = data.get("image")
    if not isinstance(image, str) or not image:
        msg = problem(
            source or str(yaml_path),
            "image",
            image,
            "a map_server YAML must name its image file",
            "add image: <file>.pgm",
        )
        raise GroundTruthError(msg)
    image_path = Path(image)
    return image_path if image_path.is_absolute() else yaml_path.parent / image_path


def ground_truth_files(setup: Setup) -> dict[str, Path]:
    """The files the setup's ground truth consists of, by role (``file``; or ``yaml`` and
    ``image``), resolved against ``setup.base_dir`` (else the working directory).

    Raises:
        GroundTruthError: a map_server YAML cannot be read or names no image.
    """
    from mrscore.resources import resolve_setup_path

    gt = setup.environment.ground_truth
    if isinstance(gt, GeometryGroundTruth):
        return {"file": resolve_setup_path(setup.base_dir, gt.file)}
    assert isinstance(gt, OccupancyMapGroundTruth)
    yaml_path = resolve_setup_path(setup.base_dir, gt.yaml)
    if not yaml_path.is_file():
        return {"yaml": yaml_path}
    return {"yaml": yaml_path, "image": map_image_path(yaml_path, setup.id)}


def _family_relative(ref: str) -> str:
    """A ground-truth path as the hash takes it: a database reference without its prefix and
    family (``mrscore:paper2015/terrains/maze.geometry.yaml`` -> ``terrains/maze.geometry.yaml``,
    which is how the family's setup files name it); any other path as written."""
    from mrscore.resources import DATABASE_PREFIX

    if not ref.startswith(DATABASE_PREFIX):
        return ref
    _family, _, rest = ref[len(DATABASE_PREFIX) :].partition("/")
    return rest or ref


def hashed_dump(setup: Setup) -> dict[str, Any]:
    """The setup's JSON dump with the ground-truth files' SHA-256 added to its reference
    (keys ``file_sha256``, or ``yaml_sha256`` and ``image_sha256``).

    Raises:
        GroundTruthError: a ground-truth file is missing or unreadable.
    """
    data = setup.model_dump(mode="json")
    gt_dump = data["environment"]["ground_truth"]
    gt = setup.environment.ground_truth
    shown = gt.file if isinstance(gt, GeometryGroundTruth) else gt.yaml
    key = "file" if isinstance(gt, GeometryGroundTruth) else "yaml"
    gt_dump[key] = _family_relative(shown)
    for role, path in ground_truth_files(setup).items():
        gt_dump[f"{role}_sha256"] = _hash_of(
            setup, path, f"environment.ground_truth.{'file' if role == 'file' else 'yaml'}", shown
        )
    return data


def setup_hash(setup: Setup) -> str:
    """Hex SHA-256 content hash of a setup, its ground-truth file bytes included.

    Stable across machines and file locations: it depends on the setup's content and the bytes
    of the files it references, not on where they are.

    Raises:
        GroundTruthError: a ground-truth file is missing or unreadable.
    """
    return sha256_hex(canonical_json_of(hashed_dump(setup)))


__all__ = [
    "canonical_json",
    "canonical_json_of",
    "file_sha256",
    "ground_truth_files",
    "hashed_dump",
    "map_image_path",
    "setup_hash",
    "sha256_hex",
]
