"""How ``src/termshade/data/ascii_shapes.npy`` was made (kept for the record; users never run it).

``python docs/make_ascii_shapes.py [FONT.ttf] [OUT.npy]`` draws the printable ASCII
characters U+0020..U+007E with DejaVu Sans Mono (Book) the way a terminal lays a
monospace font into its cells: the font size makes the advance width the cell's
width, the line (ascent + descent) is centred in the cell's height, and the glyph
sits on the baseline at ascent. Each glyph is drawn 4x larger and area-averaged,
so the coverage is anti-aliased as a terminal draws it.

The result is an array of shape (95, CELL_H, CELL_W) = (95, 32, 16), uint8: each
pixel's ink coverage x 255, character ``0x20 + k`` at index ``k``. termshade's
``ascii`` glyph set fits these shapes to a cell's samples
(:mod:`termshade.output.shapes`).
"""

from __future__ import annotations

import sys

import numpy as np
from PIL import Image, ImageDraw, ImageFont

CELL_W, CELL_H = 16, 32
OVER = 4
FONT = "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"


def shapes(font_path: str = FONT) -> np.ndarray:
    """Coverage (95, CELL_H, CELL_W) uint8 of the characters U+0020..U+007E."""
    probe = ImageFont.truetype(font_path, 2048)
    ascent, descent = probe.getmetrics()
    advance = probe.getlength("M")
    size = CELL_W * OVER * 2048 / advance  # the advance is the cell's width
    font = ImageFont.truetype(font_path, round(size))
    line = (ascent + descent) * size / 2048
    baseline = (CELL_H * OVER - line) / 2 + ascent * size / 2048
    out = np.zeros((95, CELL_H, CELL_W), np.uint8)
    for k in range(95):
        img = Image.new("L", (CELL_W * OVER, CELL_H * OVER), 0)
        ImageDraw.Draw(img).text((0, baseline), chr(0x20 + k), fill=255, font=font, anchor="ls")
        a = np.asarray(img, np.float64).reshape(CELL_H, OVER, CELL_W, OVER).mean(axis=(1, 3))
        out[k] = np.clip(np.rint(a), 0, 255).astype(np.uint8)
    return out


if __name__ == "__main__":
    font_path = sys.argv[1] if len(sys.argv) > 1 else FONT
    target = sys.argv[2] if len(sys.argv) > 2 else "src/termshade/data/ascii_shapes.npy"
    np.save(target, shapes(font_path))
