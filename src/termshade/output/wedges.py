"""Sextants with the smooth mosaics: block patterns and diagonal wedges in one set.

Unicode 13's Symbols for Legacy Computing put beside the 2x3 sextants 44 "smooth
mosaic terminal graphic characters" (U+1FB3C..U+1FB67): the cell cut by a straight
line between two points of the sextant grid, one side filled. Their names say the
geometry, for example ``LOWER LEFT BLOCK DIAGONAL LOWER MIDDLE LEFT TO LOWER
CENTRE``: the line runs from the left edge at 2/3 of the height to the middle of
the bottom edge, and the side that holds the lower left corner is ink. Points
(x across, y down, the cell being [0, 1] x [0, 1]): the corners, the CENTREs of
the top and bottom edges (x = 1/2), and the MIDDLE LEFT / RIGHT points of the side
edges at y = 1/3 (UPPER) and 2/3 (LOWER), where the sextants' rows meet.

Silhouettes that run diagonally through a cell, which the sextants draw as steps,
are drawn by a wedge at the right slope. The ``wedge`` glyph set fits all 64
sextant patterns, the block elements of the ``mosaic`` set (:mod:`.blocks`) and
the 44 wedges by their shapes (:mod:`.shapes`), 4 x 12 samples per cell.
"""

from __future__ import annotations

import unicodedata
from functools import lru_cache

import numpy as np

from .blocks import FINE, mosaic_glyphs, mosaic_table
from .shapes import Shapes

FIRST, LAST = 0x1FB3C, 0x1FB67
"""The smooth mosaics used: the wedges between sextant grid points."""

POINTS = {
    "UPPER LEFT": (0.0, 0.0),
    "UPPER CENTRE": (0.5, 0.0),
    "UPPER RIGHT": (1.0, 0.0),
    "UPPER MIDDLE LEFT": (0.0, 1 / 3),
    "LOWER MIDDLE LEFT": (0.0, 2 / 3),
    "UPPER MIDDLE RIGHT": (1.0, 1 / 3),
    "LOWER MIDDLE RIGHT": (1.0, 2 / 3),
    "LOWER LEFT": (0.0, 1.0),
    "LOWER CENTRE": (0.5, 1.0),
    "LOWER RIGHT": (1.0, 1.0),
}
"""The points that the mosaics' names use, (x, y) in the cell."""

WEDGE_BIAS = 0.1
"""What a wedge must win by over the other glyphs (squared error in frame values over
the cell's 48 samples). Unbiased, smooth shading inside the model was drawn in wedges
along its bands, a scaly texture; a bias leaves those cells to the blocks and keeps
the wedges at edges. At 4x6 samples (session 8) 0.05 was chosen: RMSE, teapot 80x24,
3x3 samples, background known, 7.28 at 0, 7.43 at 0.05, 7.54 at 0.1, 7.67 at 0.2. At
4x12 the error sums over twice the samples, so 0.1 keeps that strength (at 0.05 the
teapot's two-colour wedge cells went from 9 to 18): teapot / bunny, k=1 background
unknown, k=3 known: 7.48 / 6.71, 7.50 / 6.66 at 0.1; 7.47 / 6.68, 7.47 / 6.60 at
0.05."""

OVER = 4
"""Anti-aliasing: samples per fine pixel along each axis."""


def wedge_geometry(
    code: int,
) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
    """The line's two points and the inked corner of the smooth mosaic ``code``,
    read from its Unicode name.

    Raises
    ------
    ValueError
        For a code point outside U+1FB3C..U+1FB67.
    """
    if not FIRST <= code <= LAST:
        raise ValueError(f"U+{code:04X} is not a wedge of the sextant grid")
    corner, line = unicodedata.name(chr(code)).split(" BLOCK DIAGONAL ")
    start, end = line.split(" TO ")
    return POINTS[start], POINTS[end], POINTS[corner]


def wedge_mask(code: int, width: int, height: int, over: int = OVER) -> np.ndarray:
    """Coverage (height, width) in [0, 1] of the wedge ``code`` drawn over
    ``width`` x ``height`` pixels, each the mean of ``over`` x ``over`` samples.
    """
    (x0, y0), (x1, y1), (cx, cy) = wedge_geometry(code)
    yy, xx = np.mgrid[0 : height * over, 0 : width * over] + 0.5
    # a nudge off the grid, so that no sample lies on a line: the two wedges of one
    # line then split every sample between them
    xx, yy = xx / (width * over) + 1e-9, yy / (height * over) + 3.7e-9  # no line's slope

    def side(x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray | float:
        # the cross product (end - start) x (p - start): its sign says the side of p
        return (x1 - x0) * (y - y0) - (y1 - y0) * (x - x0)

    inked = np.asarray(side(xx, yy)) * np.sign(side(cx, cy)) >= 0
    return inked.reshape(height, over, width, over).mean(axis=(1, 3))


def wedge_angle(code: int, aspect: float = 2.0) -> float:
    """The direction of the wedge's line on screen (y down, the cell ``aspect`` times
    as high as wide): radians in [0, pi)."""
    (x0, y0), (x1, y1), _ = wedge_geometry(code)
    return float(np.mod(np.arctan2((y1 - y0) * aspect, x1 - x0), np.pi))


@lru_cache(maxsize=1)
def wedge_shapes() -> Shapes:
    """The ``mosaic`` set's glyphs (the 64 sextant patterns, the empty one first as the
    space, and the block elements: :func:`.blocks.mosaic_glyphs`) and the 44 wedges
    (each biased by :data:`WEDGE_BIAS`), sampled 4 x 12 per cell; with the background
    unknown a cell less covered than :data:`.blocks.WHOLE_FROM` is drawn by its
    coverage; in a palette dithered at 2 x 2 samples (``dither_step`` 2)."""
    w, h = FINE
    wedges = range(FIRST, LAST + 1)
    codes, masks = mosaic_glyphs()
    plain = len(codes)
    codes += list(wedges)
    masks += [wedge_mask(c, w, h) for c in wedges]
    extra = np.r_[np.zeros(plain), np.full(len(wedges), WEDGE_BIAS)]
    angle = np.r_[np.full(plain, np.nan), [wedge_angle(c) for c in wedges]].astype(np.float32)
    return mosaic_table("wedge", codes, masks, bias=extra, angle=angle)
