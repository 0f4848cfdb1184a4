"""Glyph sets as data: how many pixels a cell holds and how its glyph is chosen.

A glyph set (after chafa's symbol classes) says how a frame is sampled for
a terminal of ``cols`` x ``rows`` cells and which function of
:mod:`termshade.output.cells` turns the pixels of each cell into a glyph and
its colours. Adding a glyph set is one entry in :data:`GLYPH_SETS`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .cells import RAMP_10, Cells, cells_ascii, cells_braille, cells_half, cells_quadrant

CellFunction = Callable[[np.ndarray, np.ndarray, bool, str], Cells]
"""``(color (H, W, 3) float32, mask (H, W) bool, use_color, ramp) -> Cells``."""

LINE_MODES = ("wire", "cull")
"""Render modes that draw lines (see :attr:`GlyphSet.lines`)."""


@dataclass(frozen=True)
class GlyphSet:
    """One way of drawing pixels with characters.

    Attributes
    ----------
    name : str
    across, down : int
        Pixels per cell, horizontally and vertically.
    unicode : bool
        Whether the glyphs need a UTF-8 terminal (False: ASCII only).
    cells : CellFunction
        The pixels of a frame sized by :meth:`grid` to :class:`Cells`.
    lines : str or None
        The glyph set that draws the line modes (``wire``, ``cull``) in its
        place, or None for itself.
    """

    name: str
    across: int
    down: int
    unicode: bool
    cells: CellFunction
    lines: str | None = None

    def grid(self, cols: int, rows: int, cell_aspect: float = 2.0) -> tuple[int, int, float]:
        """Pixel size of ``cols`` x ``rows`` cells.

        Returns
        -------
        (width_px, height_px, pixel_aspect) : tuple[int, int, float]
            ``pixel_aspect`` is displayed pixel height / width,
            ``cell_aspect * across / down``; the renderer corrects its
            projection with it so that a sphere is round.
        """
        return (self.across * cols, self.down * rows,
                float(cell_aspect) * self.across / self.down)


def _ascii(color: np.ndarray, mask: np.ndarray, use_color: bool, ramp: str) -> Cells:
    return cells_ascii(color, mask, ramp=ramp, use_color=use_color)


def _half(color: np.ndarray, mask: np.ndarray, use_color: bool, ramp: str) -> Cells:
    return cells_half(color, mask, use_color=use_color)


def _braille(color: np.ndarray, mask: np.ndarray, use_color: bool, ramp: str) -> Cells:
    return cells_braille(color, mask, use_color=use_color)


def _quadrant(color: np.ndarray, mask: np.ndarray, use_color: bool, ramp: str) -> Cells:
    return cells_quadrant(color, mask, use_color=use_color)


GLYPH_SETS: dict[str, GlyphSet] = {
    "ascii": GlyphSet("ascii", 1, 1, False, _ascii),
    "half": GlyphSet("half", 1, 2, True, _half, lines="quadrant"),
    "braille": GlyphSet("braille", 2, 4, True, _braille),
    "quadrant": GlyphSet("quadrant", 2, 2, True, _quadrant),
}
"""Every glyph set by name."""

CHOICES = ("ascii", "half", "braille")
"""The sets a user chooses with ``--glyphs`` (and ``g`` in the viewer)."""


def glyph_set(name: str, mode: str = "shade") -> GlyphSet:
    """The glyph set ``name`` draws a frame of render ``mode`` with.

    Raises
    ------
    ValueError
        For an unknown name.
    """
    try:
        chosen = GLYPH_SETS[name]
    except KeyError:
        raise ValueError(f"unknown glyph set {name!r}; expected one of "
                         f"{tuple(GLYPH_SETS)}") from None
    if mode in LINE_MODES and chosen.lines is not None:
        return GLYPH_SETS[chosen.lines]
    return chosen


def default_glyphs(depth: int, utf8: bool = True) -> str:
    """The glyph set used when none is asked for: ``half`` with colour on a UTF-8
    terminal, else ``ascii`` (shapes of blocks without colour read poorly)."""
    return "half" if depth > 0 and utf8 else "ascii"


def pixel_grid(glyphs: str, cols: int, rows: int,
               cell_aspect: float = 2.0) -> tuple[int, int, float]:
    """``glyph_set(glyphs).grid(cols, rows, cell_aspect)``: (width_px, height_px,
    pixel_aspect) of ``cols`` x ``rows`` cells of the set."""
    return glyph_set(glyphs).grid(cols, rows, cell_aspect)


def cells_for(glyphs: str, color: np.ndarray, mask: np.ndarray, use_color: bool = True,
              ramp: str = RAMP_10) -> Cells:
    """A frame as cells of the glyph set ``glyphs`` (no line-mode substitution).

    Parameters
    ----------
    color : ndarray, shape (H, W, 3), float32;  mask : ndarray, shape (H, W), bool
        Sized for the set by :func:`pixel_grid`.
    ramp : str
        Characters, dark to light, for ``ascii``.
    """
    return glyph_set(glyphs).cells(color, mask, use_color, ramp)
