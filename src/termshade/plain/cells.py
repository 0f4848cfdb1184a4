"""Twins of the kernels of :mod:`termshade.output.cells`.

``_rgb8_kernel``  -> :func:`rgb8_kernel` (used by ``to_rgb8``, hence by
``cells_ascii`` and ``cells_braille``); ``_half_kernel`` -> :func:`half_kernel`.
"""

from __future__ import annotations

import numpy as np

from termshade.output.cells import FULL_BLOCK, LOWER_HALF, SPACE, UPPER_HALF


def to_byte(v: np.ndarray) -> np.ndarray:
    """``floor(255 * clamp(v, 0, 1) + 0.5)`` computed in float32; NaN gives 0.

    Parameters
    ----------
    v : numpy.ndarray, any shape, float32

    Returns
    -------
    numpy.ndarray, same shape, uint8
    """
    return _scaled(v).astype(np.uint8)  # truncates: the values are in [0.5, 255.5]


def _scaled(v: np.ndarray) -> np.ndarray:
    """``255 * clamp(v, 0, 1) + 0.5`` in float32, in one new array."""
    c = np.fmax(np.asarray(v, dtype=np.float32), np.float32(0))  # fmax takes 0 over NaN
    np.fmin(c, np.float32(1), out=c)
    c *= np.float32(255.0)
    c += np.float32(0.5)
    return c


def rgb8_kernel(flat: np.ndarray, out: np.ndarray) -> None:
    """Fill ``out`` (N,) uint8 with :func:`to_byte` of ``flat`` (N,) float32."""
    np.copyto(out, _scaled(flat), casting="unsafe")  # truncates, as to_byte


def half_kernel(
    color: np.ndarray,
    mask: np.ndarray,
    use_color: bool,
    chars: np.ndarray,
    fg: np.ndarray,
    bg: np.ndarray,
    has_fg: np.ndarray,
    has_bg: np.ndarray,
) -> None:
    """Fill the cell arrays of ``cells_half`` from pixel rows ``2r`` (top) and ``2r + 1``.

    Parameters
    ----------
    color : numpy.ndarray, shape (2 * rows, cols, 3), float32
    mask : numpy.ndarray, shape (2 * rows, cols), bool
    use_color : bool
    chars : numpy.ndarray, shape (rows, cols), uint32, out
    fg, bg : numpy.ndarray, shape (rows, cols, 3), uint8, out
        Written only with colour (top pixel where covered, else bottom; bg the
        bottom pixel); left as they are without.
    has_fg, has_bg : numpy.ndarray, shape (rows, cols), bool, out
    """
    rows = chars.shape[0]
    top, bot = mask[0 : 2 * rows : 2], mask[1 : 2 * rows : 2]
    if not use_color:
        has_fg[:] = False
        has_bg[:] = False
        chars[:] = np.where(
            top, np.where(bot, FULL_BLOCK, UPPER_HALF), np.where(bot, LOWER_HALF, SPACE)
        )
        return
    has_fg[:] = top | bot
    has_bg[:] = top & bot
    chars[:] = np.where(top, UPPER_HALF, np.where(bot, LOWER_HALF, SPACE))
    top_rgb = to_byte(color[0 : 2 * rows : 2])
    bot_rgb = to_byte(color[1 : 2 * rows : 2])
    fg[:] = np.where(top[..., None], top_rgb, bot_rgb)
    bg[:] = bot_rgb
