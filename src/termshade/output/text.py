"""A frame as plain text: one character per pixel, by luminance (docs/spec/shading.md §9)."""

from __future__ import annotations

import numpy as np

from termshade.output.ansi import encode_text
from termshade.output.cells import RAMP_10, RAMP_70, cells_ascii

RAMPS = {"short": RAMP_10, "long": RAMP_70}


def frame_text(color: np.ndarray, mask: np.ndarray, ramp: str | None = "short") -> str:
    """Plain text of a frame, ``rows`` lines joined by newlines, no escape codes.

    Parameters
    ----------
    color : ndarray, shape (rows, cols, 3), float32
    mask : ndarray, shape (rows, cols), bool
    ramp : {"short", "long"} or a string of characters from dark to light
    """
    name = ramp or "short"
    chars = RAMPS.get(name, name)
    return encode_text(cells_ascii(color, mask, ramp=chars, use_color=False))
