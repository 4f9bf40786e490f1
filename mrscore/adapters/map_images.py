"""Map images of map_server maps: the grey levels map_saver writes, and the channel mean and
alpha of a PGM (P5/P2, 8- or 16-bit) or any image Pillow reads, in image row order."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt
from PIL import Image, UnidentifiedImageError

from mrscore.errors import AdapterError, problem

#: Grey levels map_saver writes: free, occupied and unknown.
PGM_FREE = 254
PGM_OCCUPIED = 0
PGM_UNKNOWN = 205


def unreadable(path: Path, exc: OSError, what: str) -> str:
    """The one-line error for a ``what`` file at ``path`` that cannot be opened."""
    reason = exc.strerror or type(exc).__name__
    return problem(
        path, None, None, f"the {what} cannot be read ({reason})", "give read permission to it"
    )


def _read_pnm(path: Path) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64] | None]:
    """Grey values in 0..255 of a binary (P5) or ASCII (P2) PGM, 8- or 16-bit."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise AdapterError(unreadable(path, exc, "map image")) from None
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
        raise AdapterError(unreadable(path, exc, "map image")) from None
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
