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

import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import yaml
from PIL import Image, UnidentifiedImageError

from mrscore._atomic import atomic_write_bytes, atomic_write_text
from mrscore.errors import AdapterError, problem
from mrscore.maps.grid import (
    FREE,
    FREE_THRESHOLD,
    OCCUPIED,
    OCCUPIED_THRESHOLD,
    UNKNOWN,
    OccupancyGrid,
)
from mrscore.spec.problems import Problem

Semantics = Literal["ros1", "nav2"]
MapMode = Literal["trinary", "scale", "raw"]

KNOWN_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")
_REQUIRED = ("image", "resolution", "origin")
#: Keys both servers require but which this reader defaults (negate 0, thresholds 0.65/0.196).
_EXPECTED = ("negate", "occupied_thresh", "free_thresh")

#: Grey levels map_saver writes: free, occupied and unknown.
PGM_FREE = 254
PGM_OCCUPIED = 0
PGM_UNKNOWN = 205

#: Plausible map resolutions in metres per pixel; outside this a unit mistake is likely.
PLAUSIBLE_RESOLUTION_M = (0.001, 5.0)
#: A map origin farther than this from its frame's origin (metres, |x| or |y|) is a corrupt
#: value: 100 000 km is beyond any place on Earth (UTM coordinates stay below 10 000 km).
MAX_ORIGIN_M = 1e8


# --------------------------------------------------------------------------- images


def _unreadable(path: Path, exc: OSError, what: str) -> str:
    reason = exc.strerror or type(exc).__name__
    return problem(
        path, None, None, f"the {what} cannot be read ({reason})", "give read permission to it"
    )


def _read_pnm(path: Path) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64] | None]:
    """Grey values in 0..255 of a binary (P5) or ASCII (P2) PGM, 8- or 16-bit."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise AdapterError(_unreadable(path, exc, "map image")) from None
    tokens: list[bytes] = []
    pos = 0
    # Header: magic, width, height, maxval, separated by whitespace, '#' comments allowed.
    while len(tokens) < 4:
        if pos >= len(raw):
            raise AdapterError(problem(path, None, None, "PGM header is truncated"))
        ch = raw[pos : pos + 1]
        if ch == b"#":
            end = raw.find(b"\n", pos)
            pos = len(raw) if end < 0 else end + 1
        elif ch.isspace():
            pos += 1
        else:
            start = pos
            while (
                pos < len(raw) and not raw[pos : pos + 1].isspace() and raw[pos : pos + 1] != b"#"
            ):
                pos += 1
            tokens.append(raw[start:pos])
    magic = tokens[0]
    try:
        width, height, maxval = (int(t) for t in tokens[1:4])
    except ValueError:
        raise AdapterError(
            problem(path, None, None, "PGM header has a non-numeric width, height or maxval")
        ) from None
    if not (0 < maxval < 65536) or width <= 0 or height <= 0:
        raise AdapterError(
            problem(path, "maxval", maxval, "PGM size or maxval out of range (1..65535)")
        )
    if magic == b"P5":
        pos += 1  # exactly one whitespace byte ends the header
        dtype = np.dtype(">u2") if maxval > 255 else np.dtype(np.uint8)
        count = width * height
        body = raw[pos : pos + count * dtype.itemsize]
        if len(body) < count * dtype.itemsize:
            msg = f"PGM body has {len(body)} bytes, the header promises {count * dtype.itemsize}"
            raise AdapterError(problem(path, None, None, msg))
        values = np.frombuffer(body, dtype=dtype).reshape(height, width)
    elif magic == b"P2":
        try:
            numbers = np.array(raw[pos:].split(), dtype=np.int64)
        except ValueError:
            raise AdapterError(problem(path, None, None, "ASCII PGM body is not numbers")) from None
        if numbers.size < width * height:
            raise AdapterError(problem(path, None, None, "ASCII PGM body is truncated"))
        values = numbers[: width * height].reshape(height, width)
    else:
        raise AdapterError(problem(path, "magic", magic.decode("latin-1"), "not a PGM (P5 or P2)"))
    return values.astype(np.float64) * (255.0 / maxval), None


def read_image(
    path: Path, *, average_alpha: bool
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64] | None]:
    """Channel mean (0..255) and alpha (0..255, or None) of a map image, image row order.

    Args:
        path: a PGM (P5/P2, 8- or 16-bit) or any image Pillow reads (PNG grey, grey+alpha,
            RGB, RGBA, palette, 16-bit grey).
        average_alpha: average the alpha channel in with the colour channels (trinary mode).

    Raises:
        AdapterError: the file is missing or not a readable image.
    """
    if not path.is_file():
        raise AdapterError(problem(path, None, None, "image file does not exist"))
    try:
        with path.open("rb") as fh:
            magic = fh.read(2)
    except OSError as exc:
        raise AdapterError(_unreadable(path, exc, "map image")) from None
    if magic in (b"P5", b"P2"):
        return _read_pnm(path)
    try:
        with Image.open(path) as opened:
            opened.load()
            im: Image.Image = opened
            if im.mode in ("I;16", "I;16B", "I;16L", "I"):
                arr = np.asarray(im, dtype=np.float64)
                top = 65535.0 if arr.max(initial=0) > 255 or im.mode.startswith("I;16") else 255.0
                return arr * (255.0 / top), None
            if im.mode == "P":
                im = im.convert("RGBA")
            elif im.mode not in ("L", "LA", "RGB", "RGBA", "1"):
                im = im.convert("RGBA" if "A" in im.mode else "RGB")
            arr = np.asarray(im, dtype=np.float64)
    except (UnidentifiedImageError, OSError) as exc:
        raise AdapterError(problem(path, None, None, f"not a readable image ({exc})")) from None
    if arr.ndim == 2:
        if im.mode == "1":
            arr = arr * 255.0
        return arr, None
    channels = arr.shape[2]
    has_alpha = channels in (2, 4)
    alpha = arr[:, :, -1] if has_alpha else None
    colour = arr[:, :, : channels - 1] if has_alpha else arr
    if has_alpha and average_alpha:
        return arr.mean(axis=2), alpha
    return colour.mean(axis=2), alpha


# --------------------------------------------------------------------------- YAML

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


def _as_number(value: object) -> float | None:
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


def _load_yaml(yaml_path: Path) -> dict[str, Any]:
    if not yaml_path.is_file():
        raise AdapterError(problem(yaml_path, None, None, "map YAML file does not exist"))
    try:
        text = yaml_path.read_text(encoding="utf-8")
    except OSError as exc:
        raise AdapterError(_unreadable(yaml_path, exc, "map YAML")) from None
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
    number = _as_number(value)
    if number is None:
        raise AdapterError(problem(yaml_path, key, value, "must be a finite number"))
    return number


class MapYaml:
    """The parsed and checked keys of a map_server YAML file."""

    def __init__(self, yaml_path: Path) -> None:
        doc = _load_yaml(yaml_path)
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
        values = [_as_number(v) for v in origin] if isinstance(origin, list | tuple) else [None]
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


# --------------------------------------------------------------------------- writing


def map_image_pixels(grid: OccupancyGrid) -> npt.NDArray[np.uint8]:
    """The trinary grey image of ``grid`` in image row order: 254 free, 0 occupied, 205 unknown."""
    classes = grid.trinary()
    img = np.full(classes.shape, PGM_UNKNOWN, dtype=np.uint8)
    img[classes == FREE] = PGM_FREE
    img[classes == OCCUPIED] = PGM_OCCUPIED
    return np.ascontiguousarray(img[::-1])


def write_map(
    grid: OccupancyGrid, yaml_path: Path, *, image_format: Literal["pgm", "png"] = "pgm"
) -> Path:
    """Write ``grid`` as a map_server map: ``<stem>.pgm``/``.png`` next to ``yaml_path``.

    Cells are classified with the grid's trinary classes (map_server's default thresholds)
    and written as 254 free, 0 occupied, 205 unknown, with ``mode: trinary``,
    ``negate: 0``, ``occupied_thresh: 0.65`` and ``free_thresh: 0.196``, so that both ROS 1 and
    Nav2 read the same grid back. Both files are written atomically (temporary file, rename).

    Returns:
        ``yaml_path``.

    Raises:
        AdapterError: ``image_format`` is not ``pgm`` or ``png``, or the files cannot be
            written (then neither is).
    """
    yaml_path = Path(yaml_path)
    if image_format not in ("pgm", "png"):
        raise AdapterError(
            problem(yaml_path, "image_format", image_format, "must be 'pgm' or 'png'")
        )
    image_path = yaml_path.with_suffix(f".{image_format}")
    pixels = map_image_pixels(grid)
    if image_format == "pgm":
        rows, cols = pixels.shape
        payload = f"P5\n# mrscore map\n{cols} {rows}\n255\n".encode("ascii") + pixels.tobytes()
    else:
        import io

        buf = io.BytesIO()
        Image.fromarray(pixels, mode="L").save(buf, format="PNG")
        payload = buf.getvalue()
    x, y, yaw = grid.origin
    doc = {
        "image": image_path.name,
        "mode": "trinary",
        "resolution": float(grid.resolution_m),
        "origin": [float(x), float(y), float(yaw)],
        "negate": 0,
        "occupied_thresh": OCCUPIED_THRESHOLD,
        "free_thresh": FREE_THRESHOLD,
    }
    text = yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)
    image_existed = image_path.exists()
    target = yaml_path.parent
    try:
        yaml_path.parent.mkdir(parents=True, exist_ok=True)
        target = image_path
        atomic_write_bytes(image_path, payload)
        try:
            target = yaml_path
            atomic_write_text(yaml_path, text)
        except BaseException:
            if not image_existed:  # the pair is written whole or not at all
                image_path.unlink(missing_ok=True)
            raise
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise AdapterError(
            problem(
                target,
                None,
                None,
                f"cannot be written ({reason})",
                "give a folder you may write to, on a disk with room",
            )
        ) from None
    return yaml_path


# --------------------------------------------------------------------------- linting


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
        doc = _load_yaml(yaml_path)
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
    for key in _REQUIRED:
        if key not in doc:
            out.append(Problem(file, key, None, "is missing", f"add '{key}:' to the map YAML"))
    for key in _EXPECTED:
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
            number = _as_number(value)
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
        res_m = _as_number(res)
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


__all__ = [
    "KNOWN_KEYS",
    "PGM_FREE",
    "PGM_OCCUPIED",
    "PGM_UNKNOWN",
    "MapYaml",
    "classify",
    "lint_map_problems",
    "lint_map_yaml",
    "map_image_pixels",
    "read_image",
    "read_map",
    "write_map",
]
