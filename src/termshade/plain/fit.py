"""Twins of the kernels of :mod:`termshade.output.fit`: ``_fit_kernel`` -> :func:`fit_kernel`,
``_palette_kernel`` -> :func:`palette_kernel`.

The same fit with whole-array numpy: the score of every split of every cell
from three matrix products (see :func:`best_splits`).
"""

from __future__ import annotations

import numpy as np

from termshade.output.fit import TIE, split_patterns, sub_pixels
from termshade.plain.cells import to_byte


def best_splits(samples: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The least-squares two-colour split of each cell.

    For a split into sets A (with sub-pixel 1) and B, of sums ``S_A``, ``S_B``
    and sizes ``n_A``, ``n_B``, the squared error is ``sum |c_i|^2 - score`` with
    ``score = |S_A|^2 / n_A + |S_B|^2 / n_B``. With ``T = S_A + S_B``,
    ``|S_A|^2 = sum_ij A_i A_j c_i.c_j`` and ``T.S_A = sum_i A_i c_i.T``, so
    ``score = |S_A|^2 (1/n_A + 1/n_B) - 2 T.S_A / n_B + |T|^2 / n_B``: matrix
    products of the cells' Gram matrices and dot products with the patterns.

    Parameters
    ----------
    samples : ndarray, shape (N, n, 3), float64
        The clamped sub-pixel colours of N cells.

    Returns
    -------
    pattern : ndarray, shape (N,), int64
        Bit i set: sub-pixel i + 1 is in A, the foreground (sub-pixel 1 always is).
        The full pattern unless a split scores :data:`~termshade.output.fit.TIE` more.
    fg, bg : ndarray, shape (N, 3), float64
        Means of A and B (bg is 0 for the full pattern).
    error : ndarray, shape (N,), float64
        Sum over the sub-pixels and channels of the squared difference.
    """
    count, n, _ = samples.shape
    patterns = split_patterns(n)
    member = ((patterns[:, None] >> np.arange(n)) & 1).astype(np.float64)  # (P, n)
    n_fg = member.sum(axis=1)
    inv_bg = np.where(n_fg < n, 1.0 / np.maximum(n - n_fg, 1), 0.0)
    gram = np.matmul(samples, np.swapaxes(samples, 1, 2)).reshape(count, n * n)
    pairs = (member[:, :, None] * member[:, None, :]).reshape(len(patterns), n * n)
    total = samples.sum(axis=1)  # (N, 3)
    dots = np.matmul(samples, total[:, :, None])[..., 0]  # (N, n): c_i.T
    score = (
        gram @ (pairs.T * (1.0 / n_fg + inv_bg))
        - dots @ (member.T * (2.0 * inv_bg))
        + (total * total).sum(axis=1)[:, None] * inv_bg
    )  # (N, P)
    split = 1 + np.argmax(score[:, 1:], axis=1) if len(patterns) > 1 else np.zeros(count, int)
    rows = np.arange(count)
    best = np.where(score[rows, split] > score[:, 0] + TIE, split, 0)
    chosen = member[best]  # (N, n)
    sum_fg = (samples * chosen[..., None]).sum(axis=1)
    fg = sum_fg / n_fg[best, None]
    bg = (total - sum_fg) * inv_bg[best, None]
    error = (samples * samples).sum(axis=(1, 2)) - score[rows, best]
    return patterns[best], fg, bg, np.maximum(error, 0.0)


def fit_kernel(
    color: np.ndarray,
    mask: np.ndarray,
    across: int,
    down: int,
    table: np.ndarray,
    use_color: bool,
    chars: np.ndarray,
    fg: np.ndarray,
    bg: np.ndarray,
    has_fg: np.ndarray,
    has_bg: np.ndarray,
) -> None:
    """Fill the cell arrays of ``fit_cells``.

    Parameters
    ----------
    color : ndarray, shape (down * rows, across * cols, 3), float32
    mask : ndarray, shape (down * rows, across * cols), bool
    across, down : int
    table : ndarray, shape (2 ** (across * down),), uint32
    use_color : bool
    chars : ndarray, shape (rows, cols), uint32 (out)
    fg, bg : ndarray, shape (rows, cols, 3), uint8 (out, zero on entry)
    has_fg, has_bg : ndarray, shape (rows, cols), bool (out)
    """
    n = across * down
    full_bits = 2**n - 1
    on = sub_pixels(mask, across, down)  # (rows, cols, n)
    bits = (on.astype(np.int64) << np.arange(n)).sum(axis=2)
    chars[:] = table[bits]
    has_fg[:] = use_color & (bits > 0)
    has_bg[:] = False
    if not use_color:
        return
    v = np.asarray(color, np.float32)
    c = np.minimum(np.where(v > 0, v, np.float32(0)), np.float32(1)).astype(np.float64)
    subs = sub_pixels(c, across, down)  # (rows, cols, n, 3)
    part = (bits > 0) & (bits != full_bits)
    if part.any():
        w = on[part]
        mean = (subs[part] * w[..., None]).sum(axis=1) / w.sum(axis=1)[:, None]
        fg[part] = to_byte(mean.astype(np.float32))
    full = bits == full_bits
    if full.any():
        pattern, f, b, _ = best_splits(subs[full])
        chars[full] = table[pattern]
        fg[full] = to_byte(f.astype(np.float32))
        split = pattern != full_bits
        bg[full] = np.where(split[:, None], to_byte(b.astype(np.float32)), 0)
        has_bg[full] = split


def palette_kernel(
    idx: np.ndarray,
    mask: np.ndarray,
    across: int,
    down: int,
    single: bool,
    dist: np.ndarray,
    pattern: np.ndarray,
    fg: np.ndarray,
    bg: np.ndarray,
) -> None:
    """Fill the pattern and palette colours of ``palette_cells`` (the compiled
    ``_palette_kernel``, cell for cell; sums taken in sub-pixel order as it does).

    Parameters
    ----------
    idx : ndarray, shape (down * rows, across * cols), uint8
        Palette index of each sub-pixel.
    mask : ndarray, shape (down * rows, across * cols), bool
    across, down : int
    single : bool
        One colour per cell over its coverage.
    dist : ndarray, shape (N, N), float64
        Squared OKLab distances of the palette's entries.
    pattern, fg, bg : ndarray, shape (rows, cols), int64 (out)
    """
    n = across * down
    full = 2**n - 1
    ids = sub_pixels(idx, across, down).astype(np.int64)  # (rows, cols, n)
    cov = sub_pixels(mask, across, down)
    bits = (cov.astype(np.int64) << np.arange(n)).sum(axis=2)
    pattern[:] = bits
    fg[:] = -1
    bg[:] = -1
    d = dist[ids[..., :, None], ids[..., None, :]]  # (rows, cols, n, n): [k, j]
    one = (bits > 0) & (single | (bits != full))
    if one.any():
        best = np.full(bits.shape, np.inf)
        best_j = np.full(bits.shape, -1)
        for j in range(n):
            s = np.zeros(bits.shape)
            for k in range(n):
                s = s + np.where(cov[..., k], d[..., k, j], 0.0)
            better = cov[..., j] & ((best_j < 0) | (s < best))
            best = np.where(better, s, best)
            best_j = np.where(better, j, best_j)
        chosen = np.take_along_axis(ids, np.maximum(best_j, 0)[..., None], 2)[..., 0]
        fg[one] = chosen[one]
    if single:
        return
    two = bits == full
    if not two.any():
        return
    best = np.full(bits.shape, np.inf)
    bi = np.full(bits.shape, -1)
    bj = np.full(bits.shape, -1)
    for i in range(n):
        for j in range(i + 1, n):
            s = np.zeros(bits.shape)
            for k in range(n):
                s = s + np.minimum(d[..., k, i], d[..., k, j])
            better = (ids[..., i] != ids[..., j]) & ((bi < 0) | (s < best))
            best = np.where(better, s, best)
            bi = np.where(better, i, bi)
            bj = np.where(better, j, bj)
    split = two & (bi >= 0)
    fg[two & (bi < 0)] = ids[..., 0][two & (bi < 0)]
    cx = np.take_along_axis(ids, np.maximum(bi, 0)[..., None], 2)[..., 0]
    cy = np.take_along_axis(ids, np.maximum(bj, 0)[..., None], 2)[..., 0]
    to_x = dist[ids, cx[..., None]] <= dist[ids, cy[..., None]]  # (rows, cols, n)
    first = to_x[..., 0]
    p = ((to_x == first[..., None]).astype(np.int64) << np.arange(n)).sum(axis=2)
    pattern[split] = p[split]
    fg[split] = np.where(first, cx, cy)[split]
    has_bg = split & (p != full)
    bg[has_bg] = np.where(first, cy, cx)[has_bg]
