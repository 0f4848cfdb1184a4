"""A terminal screen: what it shows, and the bytes that bring it to a new frame.

:class:`Screen` keeps the cells on screen and encodes each new frame as a
diff against them (the viewer, ``compare``, ``.cast`` recordings).

Colour tolerance
----------------
With ``tolerance = t > 0`` (truecolor only) :func:`settle` changes a new
frame before it is encoded, so that fewer bytes are sent while every cell
on screen stays within ``t`` levels (of 255, per channel) of the frame's
exact colour:

* a cell whose glyph is unchanged and whose colours are within ``t`` of what
  the screen shows is not re-sent (the screen keeps its colour);
* a cell that is re-sent takes the colour of the pen (the SGR colour the
  encoder wrote last) when that is within ``t``, so no new SGR is written.

The comparison is always against what the screen shows, never against the
previous frame, so the error cannot accumulate beyond ``t``. With ``t = 0``
the frames are exact.
"""

from __future__ import annotations

import numpy as np

from termshade import kernels
from termshade.jit import njit
from termshade.plain import settle as plain_settle

from .ansi import encode_diff, wrap_frame
from .cells import Cells
from .color import TRUECOLOR


@njit(cache=True, inline="always")
def _close(a, b, r, c, tol):
    for k in range(3):
        d = np.int32(a[r, c, k]) - np.int32(b[r, c, k])
        if d > tol or d < -tol:
            return False
    return True


@njit(cache=True, inline="always")
def _close_pen(a, r, c, pen, tol):
    for k in range(3):
        d = np.int32(a[r, c, k]) - pen[k]
        if d > tol or d < -tol:
            return False
    return True


@njit(cache=True)
def _settle_kernel(s_chars, s_fg, s_bg, s_hf, s_hb, chars, fg, bg, hf, hb, tol):
    """Modify ``fg``/``bg`` in place (see :func:`settle`); return the cells re-sent."""
    rows, cols = chars.shape
    pen_f = np.zeros(3, np.int32)
    pen_b = np.zeros(3, np.int32)
    pen_hf = False  # the encoder starts from ESC[0m: default colours
    pen_hb = False
    sent = 0
    for r in range(rows):
        for c in range(cols):
            same = (
                chars[r, c] == s_chars[r, c] and hf[r, c] == s_hf[r, c] and hb[r, c] == s_hb[r, c]
            )
            if (
                same
                and (not hf[r, c] or _close(fg, s_fg, r, c, tol))
                and (not hb[r, c] or _close(bg, s_bg, r, c, tol))
            ):
                for k in range(3):
                    fg[r, c, k] = s_fg[r, c, k]
                    bg[r, c, k] = s_bg[r, c, k]
                continue
            sent += 1
            if hf[r, c] and pen_hf and _close_pen(fg, r, c, pen_f, tol):
                for k in range(3):
                    fg[r, c, k] = pen_f[k]
            if hb[r, c] and pen_hb and _close_pen(bg, r, c, pen_b, tol):
                for k in range(3):
                    bg[r, c, k] = pen_b[k]
            pen_hf = hf[r, c]
            pen_hb = hb[r, c]
            for k in range(3):
                pen_f[k] = fg[r, c, k]
                pen_b[k] = bg[r, c, k]
    return sent


def settle(shown: Cells | None, cells: Cells, tolerance: int) -> Cells:
    """``cells`` with colours moved, by at most ``tolerance`` levels, to save bytes.

    Parameters
    ----------
    shown : Cells or None
        What the screen shows (None or another shape: nothing is kept).
    cells : Cells
        The exact new frame.
    tolerance : int
        Largest allowed difference per channel (0..255) between the result
        and ``cells``; 0 returns ``cells`` unchanged.

    Returns
    -------
    Cells
        Same glyphs and colour flags as ``cells``; for truecolor encoding
        only (the pen rule assumes colours are compared exactly).
    """
    if tolerance <= 0:
        return cells
    fg, bg = cells.fg.copy(), cells.bg.copy()
    if shown is None or shown.shape != cells.shape:
        shown = Cells.blank(*cells.shape)
        shown.chars[:] = 0  # matches no glyph: every cell is re-sent
    kernel = _settle_kernel if kernels.compiled() else plain_settle.settle_kernel
    kernel(
        shown.chars,
        shown.fg,
        shown.bg,
        shown.has_fg,
        shown.has_bg,
        cells.chars,
        fg,
        bg,
        cells.has_fg,
        cells.has_bg,
        int(tolerance),
    )
    return Cells(cells.chars, fg, bg, cells.has_fg, cells.has_bg)


class Screen:
    """What the terminal shows, and the bytes that bring it to a new frame.

    Parameters
    ----------
    depth : int
        Colour depth of the encoding.
    tolerance : int
        See :func:`settle`; used only at truecolor.
    """

    def __init__(self, depth: int, tolerance: int = 0) -> None:
        self.depth = depth
        self.tolerance = tolerance if depth == TRUECOLOR else 0
        self.shown: Cells | None = None

    def invalidate(self) -> None:
        """The screen content is unknown (resize, resume): the next frame is full."""
        self.shown = None

    def frame(self, cells: Cells, before: bytes = b"") -> bytes:
        """Bytes that turn the screen into ``cells``, wrapped in synchronized output,
        with ``before`` (images removed) in the same update.

        ``b""`` when nothing changed.
        """
        new = settle(self.shown, cells, self.tolerance)
        payload = encode_diff(self.shown, new, self.depth)
        self.shown = new
        return wrap_frame(before + payload)


__all__ = ["Screen", "settle"]
