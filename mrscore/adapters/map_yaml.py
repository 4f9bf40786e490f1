"""The YAML file of a map_server map: its keys, read with the map servers' number rules.

Both map servers read the YAML with yaml-cpp, so a scalar is a number when its whole text is
a decimal number (C's ``strtod``); see :class:`MapYaml` for the checks on each key.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

import yaml

from mrscore.adapters.map_images import unreadable
from mrscore.errors import AdapterError, problem
from mrscore.maps.grid import FREE_THRESHOLD, OCCUPIED_THRESHOLD

MapMode = Literal["trinary", "scale", "raw"]

KNOWN_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")
REQUIRED_KEYS = ("image", "resolution", "origin")
#: Keys both servers require but which this reader defaults (negate 0, thresholds 0.65/0.196).
EXPECTED_KEYS = ("negate", "occupied_thresh", "free_thresh")

#: Plausible map resolutions in metres per pixel; outside this a unit mistake is likely.
PLAUSIBLE_RESOLUTION_M = (0.001, 5.0)
#: A map origin farther than this from its frame's origin (metres, |x| or |y|) is a corrupt
#: value: 100 000 km is beyond any place on Earth (UTM coordinates stay below 10 000 km).
MAX_ORIGIN_M = 1e8


#: A decimal number as C's ``strtod`` (and so yaml-cpp, which both map_servers use) reads it
#: in full: ``2e-1``, ``1E5``, ``.05``, ``+3``, ``-0.5``.
_DECIMAL = re.compile(r"^[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?$")
_INT_TAG = "tag:yaml.org,2002:int"
_FLOAT_TAG = "tag:yaml.org,2002:float"


class _MapYamlLoader(yaml.SafeLoader):
    """PyYAML's safe loader, reading plain scalars as numbers the way the map servers do.

    Both map servers read the YAML with yaml-cpp, which converts a scalar to a number when
    the whole text is a decimal number (C's ``strtod``). YAML 1.1 (PyYAML) differs: it
    needs a dot in a float (``resolution: 2e-1`` would be the string ``'2e-1'``), reads
    ``010`` as octal 8, ``0x10`` as 16, ``1_000`` as 1000 and ``1:30`` as 90. Here a plain
    scalar is an int when it is decimal digits, a float when it is any other decimal
    number, and a string otherwise (which the number fields then refuse).
    """


_MapYamlLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag not in (_INT_TAG, _FLOAT_TAG)]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_MapYamlLoader.add_implicit_resolver(_INT_TAG, re.compile(r"^[-+]?[0-9]+$"), list("-+0123456789"))
_MapYamlLoader.add_implicit_resolver(_FLOAT_TAG, _DECIMAL, list("-+0123456789."))


def _decimal_int(loader: yaml.SafeLoader, node: yaml.Node) -> int:
    assert isinstance(node, yaml.ScalarNode)
    return int(loader.construct_scalar(node), 10)  # "010" is ten, not octal eight


_MapYamlLoader.add_constructor(_INT_TAG, _decimal_int)


def as_number(value: object) -> float | None:
    """``value`` as a finite float the way map_server converts a scalar, or None: numbers,
    and strings that are a decimal number in full (yaml-cpp converts quoted scalars too)."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int | float):
        number = float(value)
    elif isinstance(value, str) and _DECIMAL.match(value.strip()):
        number = float(value.strip())
    else:
        return None
    return number if math.isfinite(number) else None


def load_yaml(yaml_path: Path) -> dict[str, Any]:
    """The mapping of a map YAML file, numbers read as the map servers read them.

    Raises:
        AdapterError: the file is missing, unreadable, not YAML or not a mapping.
    """
    if not yaml_path.is_file():
        raise AdapterError(problem(yaml_path, None, None, "map YAML file does not exist"))
    try:
        text = yaml_path.read_text(encoding="utf-8")
    except OSError as exc:
        raise AdapterError(unreadable(yaml_path, exc, "map YAML")) from None
    try:
        doc = yaml.load(text, Loader=_MapYamlLoader)
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise AdapterError(problem(yaml_path, None, None, f"not valid YAML ({first})")) from None
    if not isinstance(doc, dict):
        raise AdapterError(problem(yaml_path, None, None, "map YAML must be a mapping of keys"))
    return doc


def _number(yaml_path: Path, doc: Mapping[str, Any], key: str, default: float | None) -> float:
    if key not in doc:
        if default is None:
            raise AdapterError(
                problem(yaml_path, key, None, "is missing", f"add '{key}:' to the map YAML")
            )
        return default
    value = doc[key]
    number = as_number(value)
    if number is None:
        raise AdapterError(problem(yaml_path, key, value, "must be a finite number"))
    return number


class MapYaml:
    """The parsed and checked keys of a map_server YAML file."""

    def __init__(self, yaml_path: Path) -> None:
        doc = load_yaml(yaml_path)
        self.path = yaml_path
        image = doc.get("image")
        if not isinstance(image, str) or not image:
            raise AdapterError(problem(yaml_path, "image", image, "must name the map image file"))
        self.image = image
        self.resolution_m = _number(yaml_path, doc, "resolution", None)
        if self.resolution_m <= 0:
            raise AdapterError(
                problem(yaml_path, "resolution", doc["resolution"], "must be > 0 metres per pixel")
            )
        origin = doc.get("origin")
        values = [as_number(v) for v in origin] if isinstance(origin, list | tuple) else [None]
        if len(values) != 3 or any(v is None for v in values):
            raise AdapterError(
                problem(yaml_path, "origin", origin, "must be a list [x, y, yaw] of 3 numbers")
            )
        x, y, yaw = (float(v) for v in values if v is not None)
        if max(abs(x), abs(y)) > MAX_ORIGIN_M:
            raise AdapterError(
                problem(
                    yaml_path,
                    "origin",
                    origin,
                    f"lies more than {MAX_ORIGIN_M:g} m from the frame's origin",
                    "give the origin in metres (the pose of the lower-left pixel)",
                )
            )
        self.origin = (x, y, yaw)
        negate = doc.get("negate", 0)
        if negate not in (0, 1, True, False):
            raise AdapterError(problem(yaml_path, "negate", negate, "must be 0 or 1"))
        self.negate = bool(negate)
        self.occupied_thresh = _number(yaml_path, doc, "occupied_thresh", OCCUPIED_THRESHOLD)
        self.free_thresh = _number(yaml_path, doc, "free_thresh", FREE_THRESHOLD)
        for key, value in (
            ("occupied_thresh", self.occupied_thresh),
            ("free_thresh", self.free_thresh),
        ):
            if not 0.0 <= value <= 1.0:
                raise AdapterError(problem(yaml_path, key, value, "must lie in [0, 1]"))
        mode = doc.get("mode", "trinary")
        if mode not in ("trinary", "scale", "raw"):
            raise AdapterError(
                problem(yaml_path, "mode", mode, "must be one of trinary, scale, raw")
            )
        self.mode: MapMode = mode

    @property
    def image_path(self) -> Path:
        """The image file, resolved against the YAML's folder."""
        p = Path(self.image)
        return p if p.is_absolute() else self.path.parent / p
