"""Block elements beside the sextants: the ``mosaic`` glyph set.

Unicode's Block Elements (U+2580..U+259F), in every font that has the half
blocks, fill a cell's lower ``k`` eighths (U+2581..U+2587, ``k`` = 1..7), its left
``k`` eighths (U+258F..U+2589), its top or right eighth (U+2594, U+2595), its top
half (U+2580) or quadrants (U+2596..U+259F). Their edges fall where the sextants'
2 x 3 grid has none: an edge at 5/8 of the height, which sextants draw at 2/3,
is drawn where it is. The ``mosaic`` set fits the 64 sextant patterns and these
26 block elements by their shapes (:mod:`.shapes`) at 4 x 12 samples per cell: 12 rows,
so that both the sextants' thirds and the blocks' eighths (1.5 samples) are seen
by the fit. (chafa's class ``block+sextant`` holds the same glyphs.)
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .fit import SEXTANTS
from .shapes import Shapes, shapes_from_masks

ACROSS, DOWN = 4, 12
"""Samples per cell of the sets with block elements (``mosaic``, ``wedge``). At 4 x 6
(the sextants' 2 x 2 per sub-cell) the teapot at 80x24 measured RMSE 8.46 (1 sample
a pixel, background unknown) and 7.46 (3 x 3, background known); at 4 x 12, 8.13 and
7.14; at 8 x 12, 8.10 and 7.12 for twice the samples."""

FINE = (16, 24)
"""Pixels (width, height) a glyph is drawn at for its shape: eighths of the height are
3 pixels, of the width 2, a sextant's third 8."""

LOWER, LEFT = 0x2580, 0x2590
"""U+2580 + k (k = 1..8) fills the lower k eighths; U+2590 - k the left k eighths."""

WHOLE_FROM = 0.9
"""With the background unknown, a cell at least this covered is fitted with two colours
(its few uncovered samples taken as the covered mean), one less covered draws its
coverage over the terminal's background. At 1 (every sample covered), a cell with
the model's edge in one corner drew as one solid colour, the mean of what it held:
the teapot's lid stood on dark legs. RMSE, teapot / bunny 80x24, one sample a pixel:
mosaic 8.13 / 8.13 at 1, 7.94 / 8.06 at 0.95, 7.87 / 8.01 at 0.9, 7.92 / 8.16 at
0.85, 8.51 / 8.52 at 0.75; wedge 7.66 / 7.50, 7.45 / 7.41, 7.47 / 7.47, 7.59 / 7.73,
8.21 / 8.16."""

UPPER_EIGHTH, RIGHT_EIGHTH, UPPER_HALF = 0x2594, 0x2595, 0x2580

QUADRANTS = {
    0x2596: (0, 0, 1, 0),
    0x2597: (0, 0, 0, 1),
    0x2598: (1, 0, 0, 0),
    0x2599: (1, 0, 1, 1),
    0x259A: (1, 0, 0, 1),
    0x259B: (1, 1, 1, 0),
    0x259C: (1, 1, 0, 1),
    0x259D: (0, 1, 0, 0),
    0x259E: (0, 1, 1, 0),
    0x259F: (0, 1, 1, 1),
}
"""The quadrant characters by their (upper left, upper right, lower left, lower right)
quarters. (▌ ▐ and █, also quadrant patterns, are sextant patterns too; ▄ is U+2584.)"""


LEFT_HALF = 0x258C
"""▌, the left four eighths: a sextant pattern already."""


def block_codes() -> list[int]:
    """The 26 block elements that are no sextant pattern, in code order: U+2580..U+2587,
    U+2589..U+258F but ▌, U+2594, U+2595 and the 10 quadrants."""
    eighths = [UPPER_HALF, *range(LOWER + 1, LOWER + 8), *range(LEFT - 7, LEFT)]
    return [c for c in eighths if c != LEFT_HALF] + [UPPER_EIGHTH, RIGHT_EIGHTH, *QUADRANTS]


def block_mask(code: int, width: int, height: int) -> np.ndarray:
    """Coverage (height, width) of the block element ``code`` of :func:`block_codes`;
    ``width`` a multiple of 8 and of 2, ``height`` of 8 and of 2 for exact edges.

    Raises
    ------
    ValueError
        For a code point that is not one of them.
    """
    m = np.zeros((height, width))
    if LOWER < code < LOWER + 8:  # lower k eighths
        m[height - round(height * (code - LOWER) / 8) :] = 1
    elif LEFT - 8 < code < LEFT:  # left k eighths
        m[:, : round(width * (LEFT - code) / 8)] = 1
    elif code == UPPER_HALF:
        m[: height // 2] = 1
    elif code == UPPER_EIGHTH:
        m[: round(height / 8)] = 1
    elif code == RIGHT_EIGHTH:
        m[:, width - round(width / 8) :] = 1
    elif code in QUADRANTS:
        quarters = np.array(QUADRANTS[code], float).reshape(2, 2)
        m = np.kron(quarters, np.ones((height // 2, width // 2)))
    else:
        raise ValueError(f"U+{code:04X} is not one of the block elements of the mosaic set")
    return m


def sextant_mask(pattern: int, width: int, height: int) -> np.ndarray:
    """Coverage (height, width) of sextant ``pattern`` (bit i: sub-cell i + 1, row by
    row); ``width`` even and ``height`` a multiple of 3."""
    bits = (pattern >> np.arange(6)) & 1
    return np.kron(bits.reshape(3, 2), np.ones((height // 3, width // 2)))


def mosaic_glyphs() -> tuple[list[int], list[np.ndarray]]:
    """The codes and fine masks (:data:`FINE`) of the 64 sextant patterns (the empty one
    first, as the space) and the 26 block elements."""
    w, h = FINE
    codes = [int(SEXTANTS[p]) for p in range(64)] + block_codes()
    masks = [sextant_mask(p, w, h) for p in range(64)] + [block_mask(c, w, h) for c in codes[64:]]
    return codes, masks


@lru_cache(maxsize=1)
def mosaic_shapes() -> Shapes:
    """The ``mosaic`` set: sextants and block elements fitted by shape at
    :data:`ACROSS` x :data:`DOWN` samples; with the background unknown a cell less
    covered than :data:`WHOLE_FROM` is drawn by its coverage; in a palette dithered at
    2 x 2 samples (``dither_step`` 2)."""
    codes, masks = mosaic_glyphs()
    return mosaic_table("mosaic", codes, masks)


def mosaic_table(
    name: str,
    codes: list[int],
    masks: list[np.ndarray],
    bias: np.ndarray | None = None,
    angle: np.ndarray | None = None,
) -> Shapes:
    """A shape set of ``codes`` and their fine masks (:data:`FINE`) on the mosaic sets'
    grid: :data:`ACROSS` x :data:`DOWN` samples, :data:`WHOLE_FROM`, dithered at 2 x 2
    samples; ``bias`` and ``angle`` as in :func:`.shapes.shapes_from_masks`."""
    return shapes_from_masks(
        name,
        np.array(codes, np.uint32),
        np.array(masks),
        ACROSS,
        DOWN,
        dither_step=2,
        whole_from=WHOLE_FROM,
        bias=bias,
        angle=angle,
    )
