"""Writing map_server maps: a trinary PGM or PNG and its YAML, both atomically."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt
import yaml
from PIL import Image

from mrscore._atomic import atomic_write_bytes, atomic_write_text
from mrscore.adapters.map_images import PGM_FREE, PGM_OCCUPIED, PGM_UNKNOWN
from mrscore.errors import AdapterError, problem
from mrscore.maps.grid import FREE, FREE_THRESHOLD, OCCUPIED, OCCUPIED_THRESHOLD, OccupancyGrid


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
