"""map_server maps: a YAML file plus a PGM or PNG image, read with ROS 1 or Nav2 semantics.

The YAML keys are ``image`` (path relative to the YAML), ``resolution`` (metres per pixel),
``origin`` ``[x, y, yaw]`` (world pose of the lower-left pixel's outer corner; yaw rotates the
map counter-clockwise), ``negate``, ``occupied_thresh``, ``free_thresh`` and ``mode``
(``trinary``, the default of both, ``scale`` or ``raw``).

Per pixel, ``shade`` is the mean of the colour channels divided by 255 (16-bit images by their
maximum value) and ``p = 1 - shade`` (``p = shade`` with ``negate``). Both servers use strict
comparisons, so a pixel exactly at a threshold is unknown:

============  =============================================  =================================
mode          ROS 1 map_server (image_loader)                Nav2 map_server (map_io)
============  =============================================  =================================
trinary       ``p > occupied_thresh`` → 100, ``p <           the same; alpha, if present, is
              free_thresh`` → 0, else -1; an alpha channel   averaged in the same way
              is averaged in with the colour channels
scale         as trinary outside the thresholds, ``1 + 98 *  ``rint(100 * ratio)`` in between;
              ratio`` (truncated) in between, -1 there if    any pixel that is not fully
              alpha is 0; alpha is not averaged in           opaque is -1, checked first
raw           the (negated) channel mean as is, stored in    ``round(255 * shade)`` as is when
              int8 (so 101..255 wrap around to negatives)    in 0..100, else -1; negate ignored
============  =============================================  =================================

where ``ratio = (p - free_thresh) / (occupied_thresh - free_thresh)``. ROS 1 computes
``p = (255 - v) / 255`` and Nav2 ``p = 1 - v / 255``; in floating point these differ by one
ulp, which decides pixels exactly at a threshold (grey 204 against ``free_thresh: 0.2`` is
unknown in ROS 1 and free in Nav2). Image row 0 is the top
of the map; the grid's row 0 is the row at the origin, so rows are flipped on reading and
writing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt

from mrscore.adapters.map_images import read_image
from mrscore.adapters.map_yaml import MapMode, MapYaml
from mrscore.errors import AdapterError, problem
from mrscore.maps.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

Semantics = Literal["ros1", "nav2"]


def classify(
    shade_255: npt.NDArray[np.float64],
    alpha_255: npt.NDArray[np.float64] | None,
    *,
    mode: MapMode,
    negate: bool,
    occupied_thresh: float,
    free_thresh: float,
    semantics: Semantics,
) -> npt.NDArray[np.int8]:
    """Occupancy values (-1, 0..100) of pixels with channel mean ``shade_255`` (0..255).

    Follows the table in the module docstring; the shape of the input is kept.
    """
    if mode == "raw":
        if semantics == "nav2":
            v = np.rint(shade_255)
            return np.where((v >= 0) & (v <= 100), v, UNKNOWN).astype(np.int8)
        v = 255.0 - shade_255 if negate else shade_255
        # ROS 1 stores the unsigned value in the signed int8 cell: 255 reads back as -1.
        return v.astype(np.int64).astype(np.uint8).view(np.int8)
    # The two servers round differently: ROS 1 computes (255 - v) / 255, Nav2 1 - v / 255, so
    # a pixel exactly at a threshold may land on different sides (e.g. 204 and 0.2).
    if negate:
        p = shade_255 / 255.0
    elif semantics == "ros1":
        p = (255.0 - shade_255) / 255.0
    else:
        p = 1.0 - shade_255 / 255.0
    out = np.full(p.shape, UNKNOWN, dtype=np.int8)
    occupied = p > occupied_thresh
    free = (p < free_thresh) & ~occupied
    out[occupied] = OCCUPIED
    out[free] = FREE
    if mode == "scale":
        between = ~occupied & ~free
        ratio = (p - free_thresh) / max(occupied_thresh - free_thresh, 1e-12)
        scaled = np.rint(ratio * 100.0) if semantics == "nav2" else np.trunc(1.0 + 98.0 * ratio)
        out[between] = np.clip(scaled[between], 0, 100).astype(np.int8)
        if alpha_255 is not None:
            if semantics == "nav2":
                # Nav2 tests alpha first: any pixel that is not fully opaque is unknown.
                out[alpha_255 < 255] = UNKNOWN
            else:
                # ROS 1 tests alpha only between the thresholds, and only alpha 0 counts.
                out[between & (alpha_255 < 1.0)] = UNKNOWN
    return out


def read_map(
    yaml_path: Path, *, mode: str | None = None, semantics: Semantics = "ros1"
) -> OccupancyGrid:
    """Read a map_server map (YAML + PGM/PNG) into an :class:`OccupancyGrid`.

    Args:
        yaml_path: the map YAML; its ``image`` is resolved against the YAML's folder.
        mode: ``trinary``, ``scale`` or ``raw`` to override the YAML's ``mode``.
        semantics: ``"ros1"`` (map_server of ROS 1) or ``"nav2"`` (nav2_map_server); see the
            module docstring for where they differ.

    Returns:
        The grid: row 0 at the origin (the image's bottom row), ``resolution_m`` and
        ``origin`` (x_m, y_m, yaw_rad) from the YAML.

    Raises:
        AdapterError: a missing or malformed YAML key or image, one line naming file and key.
    """
    yaml_path = Path(yaml_path)
    meta = MapYaml(yaml_path)
    chosen = meta.mode if mode is None else mode
    if chosen not in ("trinary", "scale", "raw"):
        raise AdapterError(problem(yaml_path, "mode", chosen, "must be one of trinary, scale, raw"))
    if semantics not in ("ros1", "nav2"):
        raise AdapterError(problem(yaml_path, "semantics", semantics, "must be 'ros1' or 'nav2'"))
    image_path = meta.image_path
    if not image_path.is_file():
        raise AdapterError(
            problem(
                yaml_path,
                "image",
                meta.image,
                f"names a missing file next to {yaml_path.name}",
                "fix the image path (it is relative to the YAML's folder)",
            )
        )
    shade, alpha = read_image(image_path, average_alpha=chosen == "trinary")
    values = classify(
        shade,
        alpha,
        mode=chosen,  # type: ignore[arg-type]
        negate=meta.negate,
        occupied_thresh=meta.occupied_thresh,
        free_thresh=meta.free_thresh,
        semantics=semantics,
    )
    data = np.ascontiguousarray(values[::-1])
    return OccupancyGrid(data=data, resolution_m=meta.resolution_m, origin=meta.origin)
