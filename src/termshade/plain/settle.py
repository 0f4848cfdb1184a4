"""Colour tolerance of the viewer's frames, in numpy and Python.

The twin of ``_settle_kernel`` in :mod:`termshade.output.screen` (see
:func:`termshade.output.screen.settle` for the rule), with the same results.
A new frame's colours move by at most ``tol`` levels per channel so that
fewer bytes are sent:

* a cell whose glyph and colour flags are what the screen shows, and whose
  colours are within ``tol`` of the screen's, is not re-sent: it takes the
  screen's colours. Whether a cell is kept depends only on the screen and the
  new frame, so all cells are decided at once.
* a re-sent cell takes the colour of the pen (the colour of the cell sent
  just before it, as it was sent) when that is within ``tol``. The pen
  depends on every cell sent before, so this part is a loop over the re-sent
  cells in screen order; foreground and background pens are independent.
"""

from __future__ import annotations

import numpy as np

__all__ = ["settle_kernel"]


def _within(a: np.ndarray, b: np.ndarray, tol: int) -> np.ndarray:
    """Every channel of ``a`` within ``tol`` of ``b``: (..., 3) uint8 -> (...) bool."""
    d = a.astype(np.int32) - b.astype(np.int32)
    return np.all((d <= tol) & (d >= -tol), axis=-1)


def _follow_pen(colour: np.ndarray, has: np.ndarray, sent: np.ndarray, tol: int) -> None:
    """Apply the pen rule to one colour (foreground or background) in place.

    Parameters
    ----------
    colour : ndarray, shape (N, 3), uint8
        The colour of every cell, in screen order.
    has : ndarray, shape (N,), bool
        The cell has an explicit colour (else the terminal's default).
    sent : ndarray, shape (S,), int64
        The cells re-sent, in screen order.
    tol : int

    Re-sent cell i with a colour takes the pen's colour when the cell sent
    just before it had a colour too and the pen is within ``tol`` of its own;
    else it keeps its colour and the pen takes it ("anchor"). So every such
    cell ends up with the colour of the last anchor up to it.
    """
    pos = np.flatnonzero(has[sent])  # positions in sending order
    if pos.size == 0:
        return
    cells = sent[pos]
    fresh = np.ones(pos.size, bool)  # the cell sent before has no colour:
    fresh[1:] = pos[1:] != pos[:-1] + 1  # the pen is empty (default colours)
    rgb = colour[cells]
    r, g, b = rgb.T.tolist()
    anchor = []
    here = pr = pg = pb = 0
    for i, new_pen, x, y, z in zip(range(pos.size), fresh.tolist(), r, g, b, strict=True):
        if (
            new_pen
            or x - pr > tol
            or pr - x > tol
            or y - pg > tol
            or pg - y > tol
            or z - pb > tol
            or pb - z > tol
        ):
            here, pr, pg, pb = i, x, y, z
        anchor.append(here)
    colour[cells] = rgb[anchor]


def settle_kernel(
    s_chars: np.ndarray,
    s_fg: np.ndarray,
    s_bg: np.ndarray,
    s_hf: np.ndarray,
    s_hb: np.ndarray,
    chars: np.ndarray,
    fg: np.ndarray,
    bg: np.ndarray,
    hf: np.ndarray,
    hb: np.ndarray,
    tol: int,
) -> int:
    """Move the new frame's colours ``fg``/``bg`` in place; return the cells re-sent.

    Parameters
    ----------
    s_chars, s_fg, s_bg, s_hf, s_hb : ndarray
        What the screen shows: (rows, cols) uint32, (rows, cols, 3) uint8 twice,
        (rows, cols) bool twice.
    chars, fg, bg, hf, hb : ndarray
        The new frame, the same shapes; ``fg`` and ``bg`` are modified.
    tol : int
        Largest change per channel.

    Returns
    -------
    int
        Cells not kept as the screen shows them (the encoder re-sends them).
    """
    same = (chars == s_chars) & (hf == s_hf) & (hb == s_hb)
    keep = same & (~hf | _within(fg, s_fg, tol)) & (~hb | _within(bg, s_bg, tol))
    fg[keep] = s_fg[keep]  # both colours, as the screen has them
    bg[keep] = s_bg[keep]
    sent = np.flatnonzero(~keep)  # screen order: row by row
    for colour, has in ((fg, hf), (bg, hb)):
        flat = colour.reshape(-1, 3)  # a view, unless colour is not contiguous
        _follow_pen(flat, has.reshape(-1), sent, int(tol))
        if not np.may_share_memory(flat, colour):
            colour[...] = flat.reshape(colour.shape)
    return int(sent.size)
