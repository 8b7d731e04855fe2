"""PNG files of a drawn figure's pixels, encoded with zlib.

A figure drawn by Matplotlib's Agg renderer is an opaque RGBA buffer (white
background).  Matplotlib saves it through Pillow, whose PNG encoder tries five
row filters on every row before it compresses; for a figure's large flat areas
the unfiltered rows compress about as well (the PNG specification, W3C 2003,
sec. 9: filter type 0, "None"), so this writes them as they are, as RGB when every
pixel is opaque (:data:`COMPRESS_LEVEL`).
"""
from __future__ import annotations

import struct
import zlib

import numpy as np

#: zlib level of the image data: at 1 the time history is written in about a third
#: of the time of Pillow's encoder at its default level 6, as a file about a sixth
#: larger (``benchmarks/figures.py --encoders``)
COMPRESS_LEVEL = 1
_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_METRES_PER_INCH = 0.0254


def _chunk(kind: bytes, data: bytes) -> bytes:
    """One PNG chunk: length, type, data, CRC-32 of type and data (PNG spec. sec. 5.3)."""
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data)))


def png_bytes(rgba, dpi: float, software: str = "") -> bytes:
    """The PNG file of the ``(height, width, 4)`` uint8 pixels ``rgba``: 8 bits per
    channel, RGB if every alpha is 255, else RGBA; its resolution ``dpi`` [1/in]
    (pHYs, pixels per metre) and ``software`` (tEXt) recorded."""
    pixels = np.asarray(rgba)
    if pixels.dtype != np.uint8 or pixels.ndim != 3 or pixels.shape[2] != 4:
        raise ValueError(f"rgba: {pixels.dtype} array of shape {pixels.shape}; "
                         f"valid: uint8 of shape (height, width, 4)")
    height, width = pixels.shape[:2]
    opaque = bool((pixels[..., 3] == 255).all())
    channels, colour_type = (3, 2) if opaque else (4, 6)
    # each row: its filter type (0, none), then its pixels, copied in one pass
    # through a view of the rows' pixel part
    rows = np.empty((height, 1 + width * channels), np.uint8)
    rows[:, 0] = 0
    rows[:, 1:].reshape(height, width, channels)[...] = pixels[..., :channels]
    per_metre = round(dpi / _METRES_PER_INCH)
    header = struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0)
    text = b"Software\x00" + software.encode("latin-1", "replace") if software else b""
    return b"".join([_SIGNATURE, _chunk(b"IHDR", header),
                     _chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1)),
                     *([_chunk(b"tEXt", text)] if text else []),
                     _chunk(b"IDAT", zlib.compress(rows.tobytes(), COMPRESS_LEVEL)),
                     _chunk(b"IEND", b"")])


def write_png(path, rgba, dpi: float, software: str = "") -> None:
    """Write :func:`png_bytes` of ``rgba`` to ``path``."""
    data = png_bytes(rgba, dpi, software)
    with open(path, "wb") as f:
        f.write(data)
