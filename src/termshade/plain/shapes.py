"""Twin of the kernel of :mod:`termshade.output.shapes`: ``_pick_kernel`` ->
:func:`pick_kernel`, the same choice with whole-array numpy."""

from __future__ import annotations

import numpy as np

SHORTLIST = 2
"""The glyphs of largest gain measured exactly: the kernel's two
(``termshade.output.shapes.SHORTLIST``; this module imports no kernel module)."""


def off_angle(angle: np.ndarray, edge: np.ndarray, tolerance: float | np.floating) -> np.ndarray:
    """Where a glyph's edge ``angle`` (K,) and a cell's ``edge`` (N,) (radians in
    [0, pi)) lie more than ``tolerance`` apart, as lines: (K, N) bool, False where
    either is NaN."""
    apart = np.abs(angle[:, None] - edge[None, :])
    return np.minimum(apart, np.float32(np.pi) - apart) > tolerance


def clamped_pair(
    a: np.ndarray, b: np.ndarray, inv: np.ndarray, g: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The least-squares ``(f, b)`` clamped to [0, 1], the other solved again where only
    one had to be clamped (``_clamped_pair``), channel by channel: a, b (..., 3),
    inv and g (..., 3) as (m00, m01, m11) and (G0, G1, G2)."""
    zero, one = np.float32(0), np.float32(1)
    m00, m01, m11 = inv[..., 0:1], inv[..., 1:2], inv[..., 2:3]
    g0, g1, g2 = g[..., 0:1], g[..., 1:2], g[..., 2:3]
    f0 = m00 * a + m01 * b
    q0 = m01 * a + m11 * b
    f = np.minimum(np.maximum(f0, zero), one)
    q = np.minimum(np.maximum(q0, zero), one)
    redo_q = (f != f0) & (q == q0) & (g2 > zero)
    redo_f = (q != q0) & (f == f0) & (g0 > zero)
    with np.errstate(divide="ignore", invalid="ignore"):
        q_again = np.minimum(np.maximum((b - g1 * f) / np.where(g2 > zero, g2, one), zero), one)
        f_again = np.minimum(np.maximum((a - g1 * q) / np.where(g0 > zero, g0, one), zero), one)
    return np.where(redo_f, f_again, f), np.where(redo_q, q_again, q)


def pick_kernel(
    ra: np.ndarray,
    total: np.ndarray,
    inverse: np.ndarray,
    gram: np.ndarray,
    bias: np.ndarray,
    angle: np.ndarray,
    edge: np.ndarray,
    tolerance: np.float32,
    index: np.ndarray,
    fg: np.ndarray,
    bg: np.ndarray,
) -> None:
    """Each cell's glyph and colours (see ``_pick_kernel``).

    Parameters
    ----------
    ra : ndarray, shape (K, 3, N), float32
        The ink-weighted sums of each glyph, channel and cell.
    total : ndarray, shape (3, N), float32
        The sums of each cell's samples.
    inverse, gram : ndarray, shape (K, 3), float32
        ``M+`` as (m00, m01, m11) and ``(G0, G1, G2)`` of each glyph.
    bias : ndarray, shape (K,), float32
    angle : ndarray, shape (K,), float32
    edge : ndarray, shape (N,), float32
    tolerance : float32
    index : ndarray, shape (N,), int64, out
    fg, bg : ndarray, shape (N, 3), float32, out
    """
    cells = ra.shape[2]
    # the least error's gain [RA, RB] M+ [RA, RB] with RB = T - RA, summed over channels:
    # (m00 - 2 m01 + m11) |RA|^2 + 2 (m01 - m11) RA.T + m11 |T|^2
    m00, m01, m11 = (inverse[:, j, None] for j in range(3))
    ra2 = ra[:, 0] * ra[:, 0] + ra[:, 1] * ra[:, 1] + ra[:, 2] * ra[:, 2]
    rat = ra[:, 0] * total[0] + ra[:, 1] * total[1] + ra[:, 2] * total[2]
    tt = total[0] * total[0] + total[1] * total[1] + total[2] * total[2]
    gain = (m00 - np.float32(2) * m01 + m11) * ra2 + np.float32(2) * (m01 - m11) * rat + m11 * tt
    gain = gain - bias[:, None]
    gain[off_angle(angle, edge, tolerance)] = -np.inf
    cols = np.arange(cells)
    short = np.zeros((SHORTLIST + 1, cells), np.int64)  # [0]: the space
    for j in range(1, SHORTLIST + 1):  # the largest gains, one at a time
        short[j] = np.argmax(gain, axis=0)
        if gain.shape[0] > 1:
            gain[short[j], cols] = -np.inf
    a = ra[short, :, cols]  # (L + 1, cells, 3)
    b = total.T[None] - a
    inv, g = inverse[short], gram[short]  # (L + 1, cells, 3)
    two = np.float32(2)
    f, q = clamped_pair(a, b, inv, g)
    term = -two * (f * a + q * b) + g[..., 0:1] * f * f
    term = term + two * g[..., 1:2] * f * q + g[..., 2:3] * q * q
    err = (term[..., 0] + term[..., 1]) + term[..., 2]  # E - Q, (L + 1, cells)
    err = err + bias[short]
    best = np.argmin(err, axis=0)
    index[:] = short[best, cols]
    fg[:] = f[best, cols]
    bg[:] = q[best, cols]
