"""Loading a setup's ground truth from its files: a geometry file (the project's own format)
or a map_server raster (read with :func:`mrscore.adapters.map_server.read_map`), checked
against the setup and cached per file and content. The ground truth itself, and its grid at
any resolution, is :class:`mrscore.maps.ground_truth.GroundTruth` (pure, no files).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

from pydantic import ValidationError

from mrscore.errors import AdapterError, GroundTruthError, problem
from mrscore.maps.ground_truth import GroundTruth, ground_truth_from_geometry
from mrscore.spec.setup import (
    DoorEvent,
    Extent,
    GeometryGroundTruth,
    OccupancyMapGroundTruth,
    Setup,
)

if TYPE_CHECKING:
    from mrscore.spec.geometry import Geometry

#: Extents of a geometry file and its setup may differ by this much (rounding in files).
_EXTENT_TOLERANCE_M = 1e-6



def _first_error(path: Path, exc: ValidationError) -> str:
    err = exc.errors()[0]
    loc = ".".join(str(p) for p in err["loc"]) or None
    msg = str(err["msg"]).removeprefix("Value error, ")
    return problem(path, loc, err.get("input") if loc else None, msg)


def _resolve(setup: Setup, rel: str) -> Path:
    from mrscore.resources import resolve_setup_path

    return resolve_setup_path(setup.base_dir, rel)


@lru_cache(maxsize=64)
def _read_geometry(path: Path, mtime_ns: int) -> Geometry:
    # ``mtime_ns`` is not read: it is part of the cache key, so an edited file is read again.
    # The spec loader parses: it refuses repeated keys, runaway nesting and huge integers.
    from mrscore.spec.loader import parse_text
    from mrscore.spec.problems import DocumentError

    try:
        text = path.read_text(encoding="utf-8")
        doc = parse_text(text, str(path), as_json=path.suffix.lower() == ".json")
    except (OSError, UnicodeDecodeError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise GroundTruthError(problem(path, None, None, f"cannot be parsed ({first})")) from None
    except DocumentError as exc:
        (p, *_) = exc.problems
        what = p.message if p.field else f"cannot be parsed ({p.message})"
        raise GroundTruthError(problem(path, p.field, p.value, what, p.fix)) from None
    if not isinstance(doc, dict):
        raise GroundTruthError(
            problem(path, None, None, "a geometry file must be a mapping with kind: geometry")
        )
    if doc.get("kind") != "geometry":
        raise GroundTruthError(
            problem(path, "kind", doc.get("kind"), "is not 'geometry'", "set kind: geometry")
        )
    from mrscore.spec.geometry import Geometry

    try:
        return Geometry.model_validate(doc)
    except ValidationError as exc:
        raise GroundTruthError(_first_error(path, exc)) from None


def load_geometry(path: Path) -> Geometry:
    """Read and validate a geometry file (YAML, or JSON by its ``.json`` suffix).

    Raises:
        GroundTruthError: missing, unparsable or invalid file (one line, file and field).
    """
    path = Path(path)
    if not path.is_file():
        raise GroundTruthError(problem(path, None, None, "geometry file does not exist"))
    return _read_geometry(path.resolve(), path.stat().st_mtime_ns)


def _same_extent(a: Extent, b: Extent) -> bool:
    return all(
        abs(x - y) <= _EXTENT_TOLERANCE_M
        for x, y in zip(
            (a.x_min_m, a.y_min_m, a.x_max_m, a.y_max_m),
            (b.x_min_m, b.y_min_m, b.x_max_m, b.y_max_m),
            strict=True,
        )
    )


@lru_cache(maxsize=64)
def _cached_ground_truth(
    path: Path, mtime_ns: int, is_geometry: bool, extent_json: str, mode: str | None
) -> GroundTruth:
    extent = Extent.model_validate_json(extent_json)
    if is_geometry:
        geometry = _read_geometry(path, mtime_ns)
        if not _same_extent(geometry.extent, extent):
            e = geometry.extent
            raise GroundTruthError(
                problem(
                    path,
                    "extent",
                    [e.x_min_m, e.y_min_m, e.x_max_m, e.y_max_m],
                    "differs from the setup's environment.extent "
                    f"{[extent.x_min_m, extent.y_min_m, extent.x_max_m, extent.y_max_m]}",
                    "make the two extents equal",
                )
            )
        return ground_truth_from_geometry(geometry, source=str(path))
    from mrscore.adapters.map_server import read_map

    try:
        raster = read_map(path, mode=mode)
    except AdapterError as exc:
        raise GroundTruthError(str(exc)) from None
    return GroundTruth(extent=extent, raster=raster, source=str(path))


def load_ground_truth(setup: Setup) -> GroundTruth:
    """The ground truth a setup refers to, resolved against ``setup.base_dir``.

    Geometry files (kind ``geometry``, YAML or JSON) are validated with
    :class:`mrscore.spec.geometry.Geometry` and must have the setup's extent; occupancy maps
    are read with :func:`mrscore.adapters.map_server.read_map` (ROS 1 semantics, the ref's
    ``mode`` if given). Door events must name door obstacles. Results are cached per file
    and setup content.

    Raises:
        GroundTruthError: a missing, unparsable or invalid file, an extent mismatch or an
            unknown door (one line naming the file and the field).
    """
    ref = setup.environment.ground_truth
    rel = ref.file if isinstance(ref, GeometryGroundTruth) else ref.yaml
    field_name = "file" if isinstance(ref, GeometryGroundTruth) else "yaml"
    path = _resolve(setup, rel)
    if not path.is_file():
        where = setup.base_dir if setup.base_dir is not None else Path.cwd()
        raise GroundTruthError(
            problem(
                setup.id,
                f"environment.ground_truth.{field_name}",
                rel,
                f"names a missing file (looked in {where})",
                "fix the path; it is relative to the setup file's folder",
            )
        )
    resolved = path.resolve()
    mode = ref.mode if isinstance(ref, OccupancyMapGroundTruth) else None
    gt = _cached_ground_truth(
        resolved,
        resolved.stat().st_mtime_ns,
        isinstance(ref, GeometryGroundTruth),
        setup.environment.extent.model_dump_json(),
        mode,
    )
    for i, event in enumerate(setup.environment.events):
        if isinstance(event, DoorEvent) and event.door not in gt.doors:
            raise GroundTruthError(
                problem(
                    setup.id,
                    f"environment.events.{i}.door",
                    event.door,
                    f"is not a door obstacle of {path.name}",
                    f"use one of {sorted(gt.doors)}"
                    if gt.doors
                    else "the ground truth has no doors",
                )
            )
    return gt


__all__ = ["load_geometry", "load_ground_truth"]
