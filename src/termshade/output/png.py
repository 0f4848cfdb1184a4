"""PNG bytes written with the standard library's zlib.

A PNG file (ISO/IEC 15948, the PNG specification) is an 8-byte signature and
chunks: ``IHDR`` (size, 8 bits a channel, colour type 2 RGB or 6 RGBA), one
``IDAT`` holding the zlib stream of the filtered rows, and ``IEND``. Each chunk
is its length, type, data and the CRC-32 of type and data. Every row here is
filtered with "Sub" (filter type 1, spec section 9.2): each byte minus the
byte one pixel to its left, modulo 256, which makes a rendered frame's flat
background and smooth shading into runs of zeros and small values.

termshade reads PNG files with Pillow; it writes them here because Pillow's
``Image.save`` first imports its PNG, JPEG, BMP, GIF and PPM plugins (20-25 ms
of a new process's start, more than encoding a 640x480 frame takes).
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"

#: PNG colour type by channels: 2 is truecolour (RGB), 6 truecolour with alpha (RGBA).
COLOR_TYPE = {3: 2, 4: 6}

#: A side of a PNG image is at most 2^31 - 1 pixels (spec section 11.2.2).
MAX_SIDE = 2**31 - 1

SUB = 1
"""Filter type "Sub"."""


def png_bytes(image: np.ndarray, compress_level: int = 3) -> bytes:
    """Encode an 8-bit RGB or RGBA image as PNG bytes.

    Parameters
    ----------
    image : ndarray, shape (H, W, 3) or (H, W, 4), uint8
        H, W >= 1.
    compress_level : int
        zlib level 0-9 (1 for frames that are shown once: about twice as fast).

    Returns
    -------
    bytes
    """
    image = np.asarray(image)
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] not in COLOR_TYPE:
        raise ValueError(f"png: need (H, W, 3|4) uint8, got {image.shape} {image.dtype}")
    height, width, channels = image.shape
    if not (1 <= height <= MAX_SIDE and 1 <= width <= MAX_SIDE):
        raise ValueError(f"png: a {width}x{height} image has no PNG form")
    if not 0 <= compress_level <= 9:
        raise ValueError(f"png: compress_level {compress_level} is not 0-9")
    header = struct.pack(">IIBBBBB", width, height, 8, COLOR_TYPE[channels], 0, 0, 0)
    data = zlib.compress(sub_filtered(image), compress_level)
    return SIGNATURE + _chunk(b"IHDR", header) + _chunk(b"IDAT", data) + _chunk(b"IEND", b"")


def sub_filtered(image: np.ndarray) -> bytes:
    """The rows of ``image`` (H, W, C) uint8, each led by the filter type byte 1 and
    filtered by "Sub": ``x[i] - x[i - C]`` modulo 256 (the first pixel as it is)."""
    height, width, channels = image.shape
    rows = image.reshape(height, width * channels)
    raw = np.empty((height, 1 + width * channels), np.uint8)
    raw[:, 0] = SUB
    raw[:, 1 : 1 + channels] = rows[:, :channels]
    np.subtract(rows[:, channels:], rows[:, :-channels], out=raw[:, 1 + channels :])  # wraps
    return raw.tobytes()


def _chunk(kind: bytes, data: bytes) -> bytes:
    """A chunk: length, type, data, CRC-32 of type and data (big-endian)."""
    crc = zlib.crc32(data, zlib.crc32(kind))
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)
