"""Linting map_server maps for ``mrscore validate``: every finding about a map YAML and its
image as a :class:`~mrscore.spec.problems.Problem`, including the grey-205 trap."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mrscore.adapters.map_images import PGM_UNKNOWN, read_image
from mrscore.adapters.map_reading import classify
from mrscore.adapters.map_yaml import (
    EXPECTED_KEYS,
    KNOWN_KEYS,
    PLAUSIBLE_RESOLUTION_M,
    REQUIRED_KEYS,
    MapYaml,
    as_number,
    load_yaml,
)
from mrscore.errors import AdapterError
from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN
from mrscore.spec.problems import Problem


def _grey_205_problem(yaml_path: Path, meta: MapYaml) -> Problem | None:
    """The grey-205 trap: unknown cells stored as 205 that the YAML classifies as known."""
    try:
        shade, _alpha = read_image(meta.image_path, average_alpha=False)
    except AdapterError:
        return None
    levels = np.rint(shade).astype(np.int64).ravel()
    counts = np.bincount(np.clip(levels, 0, 255), minlength=256)
    middle = counts.copy()
    # Extremes are black/white ink (occupied/free in every convention).
    middle[:6] = 0
    middle[250:] = 0
    if middle.sum() == 0:
        return None
    level = int(np.argmax(middle))
    if abs(level - PGM_UNKNOWN) > 1 or middle[level] < 0.001 * levels.size:
        return None
    if meta.mode == "raw":
        return None
    cls = classify(
        np.array([float(level)]),
        None,
        mode=meta.mode,
        negate=meta.negate,
        occupied_thresh=meta.occupied_thresh,
        free_thresh=meta.free_thresh,
        semantics="ros1",
    )[0]
    if cls == UNKNOWN:
        return None
    became = "FREE" if cls == FREE else "OCCUPIED" if cls == OCCUPIED else f"{int(cls)} %"
    share = 100.0 * middle[level] / levels.size
    field, value = (
        ("negate", 1)
        if meta.negate
        else ("free_thresh", meta.free_thresh)
        if cls == FREE
        else ("occupied_thresh", meta.occupied_thresh)
        if cls == OCCUPIED
        else ("mode", meta.mode)
    )
    p = level / 255.0 if meta.negate else (255 - level) / 255.0
    return Problem(
        file=str(yaml_path),
        field=field,
        value=value,
        message=(
            f"the image's most common grey level {level} ({share:.1f} % of pixels, map_saver's "
            f"'unknown') gives p = {p:.3f} and loads as {became}, so unknown cells silently "
            "become known"
        ),
        fix="use negate: 0, free_thresh: 0.196, occupied_thresh: 0.65 and mode: trinary",
        severity="error",
    )


def lint_map_problems(yaml_path: Path) -> list[Problem]:
    """Findings about a map_server YAML: unreadable YAML or image, missing image file,
    unknown keys, thresholds outside [0, 1] or inverted, the grey-205 trap, an implausible
    resolution. Never raises for bad input; each finding is a :class:`Problem`."""
    yaml_path = Path(yaml_path)
    file = str(yaml_path)
    out: list[Problem] = []
    try:
        doc = load_yaml(yaml_path)
    except AdapterError as exc:
        return [Problem(file, None, None, str(exc).split(": ", 1)[-1])]
    for key in doc:
        if key not in KNOWN_KEYS:
            out.append(
                Problem(
                    file,
                    str(key),
                    doc[key],
                    "is not a map_server key (ignored by ROS 1 and Nav2)",
                    f"remove it or fix the spelling; known keys: {', '.join(KNOWN_KEYS)}",
                    "warning",
                )
            )
    for key in REQUIRED_KEYS:
        if key not in doc:
            out.append(Problem(file, key, None, "is missing", f"add '{key}:' to the map YAML"))
    for key in EXPECTED_KEYS:
        if key not in doc:
            out.append(
                Problem(
                    file,
                    key,
                    None,
                    "is missing; ROS 1 and Nav2 map_server refuse the file",
                    f"add '{key}:' (the usual value: "
                    f"{ {'negate': 0, 'occupied_thresh': 0.65, 'free_thresh': 0.196}[key] })",
                    "warning",
                )
            )
    image = doc.get("image")
    if isinstance(image, str) and image:
        img = Path(image)
        img = img if img.is_absolute() else yaml_path.parent / img
        if not img.is_file():
            out.append(
                Problem(
                    file,
                    "image",
                    image,
                    f"names a missing file next to {yaml_path.name}",
                    "fix the image path (it is relative to the YAML's folder)",
                )
            )
    elif "image" in doc:
        out.append(Problem(file, "image", image, "must name the map image file"))
    thresholds: dict[str, float] = {}
    for key in ("occupied_thresh", "free_thresh"):
        if key in doc:
            value = doc[key]
            number = as_number(value)
            if number is None:
                out.append(Problem(file, key, value, "must be a number in [0, 1]"))
            elif not 0.0 <= number <= 1.0:
                out.append(
                    Problem(file, key, value, "lies outside [0, 1]", "thresholds are probabilities")
                )
            else:
                thresholds[key] = number
    if len(thresholds) == 2 and thresholds["free_thresh"] >= thresholds["occupied_thresh"]:
        out.append(
            Problem(
                file,
                "free_thresh",
                thresholds["free_thresh"],
                f"is not below occupied_thresh = {thresholds['occupied_thresh']} (inverted "
                "thresholds)",
                "swap them; the usual values are free_thresh 0.196, occupied_thresh 0.65",
            )
        )
    if "resolution" in doc:
        res = doc["resolution"]
        res_m = as_number(res)
        if res_m is None or not res_m > 0:
            out.append(Problem(file, "resolution", res, "must be a positive number of metres"))
        elif not PLAUSIBLE_RESOLUTION_M[0] <= res_m <= PLAUSIBLE_RESOLUTION_M[1]:
            lo, hi = PLAUSIBLE_RESOLUTION_M
            out.append(
                Problem(
                    file,
                    "resolution",
                    res,
                    f"is implausible for a map (expected {lo}..{hi} metres per pixel)",
                    "give the resolution in metres per pixel (e.g. 0.05), not cm or mm",
                    "warning",
                )
            )
    if "mode" in doc and doc["mode"] not in ("trinary", "scale", "raw"):
        out.append(Problem(file, "mode", doc["mode"], "must be one of trinary, scale, raw"))
    if not any(p.severity == "error" for p in out):
        try:
            meta = MapYaml(yaml_path)
        except AdapterError as exc:
            out.append(Problem(file, None, None, str(exc).split(": ", 1)[-1]))
        else:
            trap = _grey_205_problem(yaml_path, meta)
            if trap is not None:
                out.append(trap)
    return out


def lint_map_yaml(yaml_path: Path) -> list[str]:
    """One line per finding of :func:`lint_map_problems`, prefixed ``error:`` or ``warning:``."""
    return [f"{p.severity}: {p.line()}" for p in lint_map_problems(yaml_path)]
