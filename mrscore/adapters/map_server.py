"""map_server maps: a YAML file plus a PGM or PNG image, read with ROS 1 or Nav2 semantics.

The public names of the map_server adapter, gathered from the modules that do each part:
:mod:`~mrscore.adapters.map_reading` (reading a map; the ROS 1 and Nav2 rules for pixels),
:mod:`~mrscore.adapters.map_yaml` (the YAML keys and their number rules),
:mod:`~mrscore.adapters.map_images` (decoding the image), :mod:`~mrscore.adapters.map_writing`
(writing a map atomically) and :mod:`~mrscore.adapters.map_lint` (findings for
``mrscore validate``).
"""

from __future__ import annotations

from mrscore.adapters.map_images import PGM_FREE, PGM_OCCUPIED, PGM_UNKNOWN, read_image
from mrscore.adapters.map_lint import lint_map_problems, lint_map_yaml
from mrscore.adapters.map_reading import Semantics, classify, read_map
from mrscore.adapters.map_writing import map_image_pixels, write_map
from mrscore.adapters.map_yaml import (
    KNOWN_KEYS,
    MAX_ORIGIN_M,
    PLAUSIBLE_RESOLUTION_M,
    MapMode,
    MapYaml,
)

__all__ = [
    "KNOWN_KEYS",
    "MAX_ORIGIN_M",
    "PGM_FREE",
    "PGM_OCCUPIED",
    "PGM_UNKNOWN",
    "PLAUSIBLE_RESOLUTION_M",
    "MapMode",
    "MapYaml",
    "Semantics",
    "classify",
    "lint_map_problems",
    "lint_map_yaml",
    "map_image_pixels",
    "read_image",
    "read_map",
    "write_map",
]
