"""PNG bytes written with zlib: Pillow reads back exactly what was written."""

from __future__ import annotations

import io
import struct
import zlib

import numpy as np
import pytest
from PIL import Image

from termshade.output.png import SIGNATURE, png_bytes, sub_filtered


def decoded(data: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(data)) as im:
        im.load()
        return np.array(im)


@pytest.mark.parametrize("channels, mode", [(3, "RGB"), (4, "RGBA")])
@pytest.mark.parametrize("level", [0, 1, 3, 9])
def test_pillow_reads_back_every_byte(channels, mode, level):
    image = np.random.default_rng(channels + level).integers(0, 256, (7, 5, channels), np.uint8)
    data = png_bytes(image, level)
    assert data.startswith(SIGNATURE)
    with Image.open(io.BytesIO(data)) as im:
        assert im.mode == mode and im.size == (5, 7)
    assert np.array_equal(decoded(data), image)


def test_one_pixel_and_a_long_row():
    for shape in [(1, 1, 4), (1, 3000, 3), (3000, 1, 4)]:
        image = np.full(shape, 200, np.uint8)
        assert np.array_equal(decoded(png_bytes(image)), image)


def test_sub_filter_by_hand():
    # two RGB pixels (10, 20, 250) and (5, 30, 4): the second minus the first, mod 256
    image = np.array([[[10, 20, 250], [5, 30, 4]]], np.uint8)
    assert sub_filtered(image) == bytes([1, 10, 20, 250, 251, 10, 10])


def test_chunks_carry_their_crc():
    data = png_bytes(np.zeros((2, 3, 4), np.uint8))
    at = len(SIGNATURE)
    kinds = []
    while at < len(data):
        (length,) = struct.unpack(">I", data[at : at + 4])
        kind, body = data[at + 4 : at + 8], data[at + 8 : at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length : at + 12 + length])
        assert crc == zlib.crc32(kind + body)
        kinds.append(kind)
        at += 12 + length
    assert kinds == [b"IHDR", b"IDAT", b"IEND"]
    assert struct.unpack(">IIBBBBB", data[16:29]) == (3, 2, 8, 6, 0, 0, 0)


@pytest.mark.parametrize(
    "image, level",
    [
        (np.zeros((0, 3, 4), np.uint8), 3),
        (np.zeros((2, 3, 2), np.uint8), 3),
        (np.zeros((2, 3, 4), np.float32), 3),
        (np.zeros((2, 3), np.uint8), 3),
        (np.zeros((2, 3, 4), np.uint8), 10),
    ],
)
def test_what_has_no_png_form_is_refused(image, level):
    with pytest.raises(ValueError, match="png:"):
        png_bytes(image, level)
