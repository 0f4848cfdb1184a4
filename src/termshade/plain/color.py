"""Twins of the kernels of :mod:`termshade.output.color`.

``_to_256_kernel`` -> :func:`to_256_kernel`; ``_to_16_kernel`` -> :func:`to_16_kernel`.
"""

from __future__ import annotations

import numpy as np


def to_256_kernel(
    rgb: np.ndarray, cube_lut: np.ndarray, cube_levels: np.ndarray, out: np.ndarray
) -> None:
    """Nearest xterm-256 index (cube or grey ramp; a tie goes to the cube).

    Parameters
    ----------
    rgb : numpy.ndarray, shape (N, 3), int32, values 0..255
    cube_lut : numpy.ndarray, shape (256,), int32
        Nearest cube level (0..5) of each byte value.
    cube_levels : numpy.ndarray, shape (6,), int32
    out : numpy.ndarray, shape (N,), uint8, out
    """
    r, g, b = np.ascontiguousarray(rgb.T, dtype=np.int32)  # channels, each (N,)
    ir, ig, ib = np.take(cube_lut, r), np.take(cube_lut, g), np.take(cube_lut, b)
    d_cube = (
        (r - np.take(cube_levels, ir)) ** 2
        + (g - np.take(cube_levels, ig)) ** 2
        + (b - np.take(cube_levels, ib)) ** 2
    )
    # nearest grey 8 + 10 k: k = round((mean - 8) / 10) = floor((sum - 9) / 30), clamped
    k = np.clip((r + g + b - 9) // 30, 0, 23)
    v = 8 + 10 * k
    d_grey = (r - v) ** 2 + (g - v) ** 2 + (b - v) ** 2
    out[:] = np.where(d_grey < d_cube, 232 + k, 16 + 36 * ir + 6 * ig + ib)


def to_16_kernel(rgb: np.ndarray, palette: np.ndarray, out: np.ndarray) -> None:
    """Nearest palette entry by squared RGB distance; a tie goes to the lower index.

    ``|c - p|^2 = |c|^2 + (|p|^2 - 2 c.p)``: the bracket decides. For values
    0..255 it is an integer below 2^24 in magnitude, so float32 (a matrix
    product) holds it exactly and ties stay ties.

    Parameters
    ----------
    rgb : numpy.ndarray, shape (N, 3), int32, values 0..255
    palette : numpy.ndarray, shape (P, 3), int32, values 0..255, P >= 1
    out : numpy.ndarray, shape (N,), uint8, out
    """
    c = rgb.astype(np.float32)
    p = palette.astype(np.float32)
    score = (p * p).sum(axis=1)[None, :] - 2 * (c @ p.T)  # (N, P)
    out[:] = np.argmin(score, axis=1)  # the first of equals
