"""Twins of the kernels of :mod:`termshade.output.color`.

``_to_256_kernel`` -> :func:`to_256_kernel`; ``_to_16_kernel`` -> :func:`to_16_kernel`.
"""

from __future__ import annotations

import numpy as np


def to_256_kernel(rgb: np.ndarray, cube_lut: np.ndarray, cube_levels: np.ndarray,
                  out: np.ndarray) -> None:
    """Nearest xterm-256 index (cube or grey ramp; a tie goes to the cube).

    Parameters
    ----------
    rgb : numpy.ndarray, shape (N, 3), int32, values 0..255
    cube_lut : numpy.ndarray, shape (256,), int32
        Nearest cube level (0..5) of each byte value.
    cube_levels : numpy.ndarray, shape (6,), int32
    out : numpy.ndarray, shape (N,), uint8, out
    """
    rgb = rgb.astype(np.int64)
    level = cube_lut[rgb]                                   # (N, 3) in 0..5
    d_cube = ((rgb - cube_levels[level]) ** 2).sum(axis=1)
    # nearest grey 8 + 10 k: k = round((mean - 8) / 10) = floor((sum - 9) / 30), clamped
    k = np.clip((rgb.sum(axis=1) - 9) // 30, 0, 23)
    d_grey = ((rgb - (8 + 10 * k)[:, None]) ** 2).sum(axis=1)
    cube = 16 + 36 * level[:, 0] + 6 * level[:, 1] + level[:, 2]
    out[:] = np.where(d_grey < d_cube, 232 + k, cube)


def to_16_kernel(rgb: np.ndarray, palette: np.ndarray, out: np.ndarray) -> None:
    """Nearest palette entry by squared RGB distance; a tie goes to the lower index.

    Parameters
    ----------
    rgb : numpy.ndarray, shape (N, 3), int32
    palette : numpy.ndarray, shape (P, 3), int32
    out : numpy.ndarray, shape (N,), uint8, out
    """
    d = ((rgb.astype(np.int64)[:, None, :] - palette[None, :, :]) ** 2).sum(axis=2)
    out[:] = np.argmin(d, axis=1) if len(palette) else 0   # argmin: first of equals
