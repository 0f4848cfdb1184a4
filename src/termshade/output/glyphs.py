"""Glyph sets as data: how many pixels a cell holds and how its glyph is chosen.

A glyph set (after chafa's symbol classes) says how a frame is sampled for
a terminal of ``cols`` x ``rows`` cells and which function of
:mod:`termshade.output.cells` turns the pixels of each cell into a glyph and
its colours. Adding a glyph set is one entry in :data:`GLYPH_SETS`.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import numpy as np

from termshade.classcache import dataclass
from termshade.errors import UsageError

from . import kinds
from .cells import RAMP_10, Cells, cells_ascii, cells_braille, cells_half

if TYPE_CHECKING:
    from .palette import Palette

CellFunction = Callable[[np.ndarray, np.ndarray, bool, str, "Palette | None"], Cells]
"""``(color (H, W, 3) float32, mask (H, W) bool, use_color, ramp, palette) -> Cells``;
``palette``: draw in its colours (256 or 16), None: any colour."""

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
        return (self.across * cols, self.down * rows, float(cell_aspect) * self.across / self.down)


def _ramp(
    color: np.ndarray,
    mask: np.ndarray,
    use_color: bool,
    ramp: str,
    palette: Palette | None = None,
) -> Cells:
    return cells_ascii(color, mask, ramp=ramp, use_color=use_color, palette=palette)


def _without_ramp(cells: Callable[..., Cells]) -> CellFunction:
    """The cell function of a set drawn by ``cells(color, mask, use_color=...,
    palette=...)``, which takes no ramp."""

    def call(
        color: np.ndarray,
        mask: np.ndarray,
        use_color: bool,
        ramp: str,
        palette: Palette | None = None,
    ) -> Cells:
        return cells(color, mask, use_color=use_color, palette=palette)

    return call


def _later(module: str, name: str) -> Callable[..., Cells]:
    """The function ``name`` of ``termshade.output.<module>``, imported when first called:
    a start draws with one set, and the fitted sets' modules (their tables, the shapes'
    kernels, :mod:`unicodedata`) are some milliseconds of it."""

    def call(*args: object, **kwargs: object) -> Cells:
        found: Callable[..., Cells] = getattr(
            importlib.import_module(f"termshade.output.{module}"), name
        )
        return found(*args, **kwargs)

    return call


def _by_shape(module: str, name: str) -> CellFunction:
    """The cell function of the shape set ``name()`` of ``termshade.output.<module>``
    (:func:`~termshade.output.shapes.cells_shapes`), its table made when first drawn."""

    def draw(
        color: np.ndarray, mask: np.ndarray, use_color: bool, palette: Palette | None
    ) -> Cells:
        from .shapes import cells_shapes

        shapes = getattr(importlib.import_module(f"termshade.output.{module}"), name)()
        return cells_shapes(color, mask, shapes, use_color=use_color, palette=palette)

    return _without_ramp(draw)


GLYPH_SETS: dict[str, GlyphSet] = {
    "ramp": GlyphSet("ramp", 1, 1, False, _ramp),
    "ascii": GlyphSet("ascii", 4, 8, False, _by_shape("shapes", "ascii_shapes"), lines="ramp"),
    "half": GlyphSet("half", 1, 2, True, _without_ramp(cells_half), lines="quadrant"),
    "quadrant": GlyphSet(
        "quadrant", 2, 2, True, _without_ramp(_later("fit", "cells_quadrant_fit"))
    ),
    "sextant": GlyphSet("sextant", 2, 3, True, _without_ramp(_later("fit", "cells_sextant"))),
    "octant": GlyphSet("octant", 2, 4, True, _without_ramp(_later("fit", "cells_octant"))),
    "mosaic": GlyphSet(
        "mosaic", 4, 12, True, _by_shape("blocks", "mosaic_shapes"), lines="sextant"
    ),
    "wedge": GlyphSet("wedge", 4, 12, True, _by_shape("wedges", "wedge_shapes"), lines="sextant"),
    "braille": GlyphSet(
        "braille", 2, 4, True, _by_shape("shapes", "braille_shapes"), lines="braille-dots"
    ),
    "braille-dots": GlyphSet("braille-dots", 2, 4, True, _without_ramp(cells_braille)),
}
"""Every glyph set by name. ``ramp`` is the luminance ramp, one pixel per cell.
``half`` keeps its rule (fg top, bg bottom), which is already the least-squares
fit of two sub-pixels; ``quadrant``, ``sextant`` and ``octant`` are fitted block
patterns (:mod:`termshade.output.fit`); ``ascii`` (4 x 8 samples per cell) and
``braille`` (a sample per dot) are glyph shapes fitted with two colours
(:mod:`termshade.output.shapes`), and so are ``mosaic``, the sextants with the block
elements (eighths, halves, quadrants; 4 x 12 samples, :mod:`termshade.output.blocks`)
and ``wedge``, those with the smooth mosaics' diagonal wedges too
(:mod:`termshade.output.wedges`); their line modes are drawn in sextants.
``braille-dots``, a dot wherever a line is, draws braille's line modes."""

CHOICES = kinds.CHOICES
"""The sets a user chooses with ``--glyphs`` (and ``g`` in the viewer)."""

SEXTANT_TERMINALS = ("kitty", "foot", "VTE", "WezTerm", "Contour", "Ghostty")
"""Terminals whose own glyph drawing has sextants (notcurses' table)."""
WEDGE_TERMINALS = ("kitty", "Ghostty")
"""Of those, the ones known to draw the smooth mosaics' wedges too, where ``g``
offers ``wedge``: kitty (seen drawing them here, 0.26.5; it puts their sloped
points at quarters of the height before 0.34, at thirds after), Ghostty (its
sprite font draws them)."""


_COERCED = ("C.UTF-8", "C.utf8", "UTF-8")
"""LC_CTYPE values Python itself sets when it starts in the C locale (PEP 538)."""


def _is_utf8(value: str) -> bool:
    low = value.lower()
    return "utf-8" in low or "utf8" in low


def utf8_locale(env: Mapping[str, str]) -> bool:
    """Whether the locale (``LC_ALL``, else ``LC_CTYPE``, else ``LANG``) is UTF-8.

    Python coerces a C locale to UTF-8 at start-up by setting ``LC_CTYPE``
    (PEP 538), so ``LANG=C`` reaches us as ``LANG=C, LC_CTYPE=C.UTF-8``;
    such an ``LC_CTYPE`` next to a C or missing ``LANG`` is taken as that
    coercion, and the locale as not UTF-8.
    """
    if env.get("LC_ALL"):
        return _is_utf8(env["LC_ALL"])
    lang = env.get("LANG", "")
    ctype = env.get("LC_CTYPE", "")
    if ctype and not (ctype in _COERCED and lang in ("", "C", "POSIX")):
        return _is_utf8(ctype)
    return _is_utf8(lang)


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
        raise ValueError(
            f"unknown glyph set {name!r}; expected one of {tuple(GLYPH_SETS)}"
        ) from None
    if mode in LINE_MODES and chosen.lines is not None:
        return GLYPH_SETS[chosen.lines]
    return chosen


def sextant_terminal(env: Mapping[str, str]) -> str | None:
    """Which of :data:`SEXTANT_TERMINALS` the environment says we run in, if any.

    Inside tmux or screen (``TMUX``, ``STY``, ``TERM=tmux*`` or ``screen*``) the
    outer terminal is not known: None.
    """
    term = env.get("TERM", "")
    program = env.get("TERM_PROGRAM", "").lower()
    if env.get("TMUX") or env.get("STY") or term.startswith(("tmux", "screen")):
        return None
    if env.get("KITTY_WINDOW_ID") or term == "xterm-kitty":
        return "kitty"
    if term.startswith("foot"):
        return "foot"
    if env.get("WEZTERM_PANE") or program == "wezterm" or term == "wezterm":
        return "WezTerm"
    if program == "ghostty" or term == "xterm-ghostty" or env.get("GHOSTTY_RESOURCES_DIR"):
        return "Ghostty"
    if program == "contour" or term.startswith("contour") or env.get("TERMINAL_NAME") == "contour":
        return "Contour"
    if env.get("VTE_VERSION"):
        return "VTE"
    return None


def default_glyphs(
    depth: int,
    utf8: bool = True,
    env: Mapping[str, str] | None = None,
    terminal: bool = True,
    still: bool = False,
) -> str:
    """The glyph set used when none is asked for.

    ``TERMSHADE_GLYPHS`` when set (one of :data:`CHOICES`); else ``ramp`` without
    colour (shapes of blocks without colour read poorly), ``ascii`` in colour without
    UTF-8; else
    on a terminal known to draw sextants (:func:`sextant_terminal`), ``mosaic`` for a
    ``still`` frame in 256 colours or more (``render``; RMSE 12 % below ``sextant`` in
    truecolor, docs/decisions.md; in 16 colours its 2 x 2-sample dither drew dashes
    and measured worse than ``sextant``, which it keeps) and
    ``sextant`` for the viewer's live frames (``mosaic`` draws at 4 x 12 samples a
    cell, about 30 ms a 160x48 frame against 9); ``half`` elsewhere (and inside tmux,
    whose outer terminal is not known). Not ``wedge``, though it measures closer: its
    silhouettes still show some teeth, and it has been looked at in few scenes.
    ``terminal=False`` (a file shown later elsewhere: ``.ans``, ``.cast``) skips
    the detection.

    Raises
    ------
    UsageError
        For a ``TERMSHADE_GLYPHS`` that is not a glyph set.
    """
    env = os.environ if env is None else env
    asked = env.get("TERMSHADE_GLYPHS", "").strip()
    if asked:
        if asked not in CHOICES:
            raise UsageError(
                f"TERMSHADE_GLYPHS={asked} is not a glyph set (known: {', '.join(CHOICES)})"
            )
        return asked
    if depth <= 0:
        return "ramp"
    if not utf8:
        return "ascii"
    if terminal and sextant_terminal(env):
        return "mosaic" if still and depth > 16 else "sextant"
    return "half"


def showable(
    order: tuple[str, ...], keep: str | None = None, env: Mapping[str, str] | None = None
) -> tuple[str, ...]:
    """The sets of ``order`` the terminal can show: without sextants, mosaics, octants
    and wedges unless :func:`sextant_terminal` knows it has them, without wedges unless
    it is one of :data:`WEDGE_TERMINALS` (``keep`` stays in any case).
    """
    env = os.environ if env is None else env
    known = sextant_terminal(env)
    if known in WEDGE_TERMINALS:
        hidden: tuple[str, ...] = ()
    elif known:
        hidden = ("wedge",)
    else:
        hidden = ("sextant", "mosaic", "octant", "wedge")
    return tuple(g for g in order if g not in hidden or g == keep)


def pixel_grid(
    glyphs: str, cols: int, rows: int, cell_aspect: float = 2.0
) -> tuple[int, int, float]:
    """``glyph_set(glyphs).grid(cols, rows, cell_aspect)``: (width_px, height_px,
    pixel_aspect) of ``cols`` x ``rows`` cells of the set."""
    return glyph_set(glyphs).grid(cols, rows, cell_aspect)


def cells_for(
    glyphs: str,
    color: np.ndarray,
    mask: np.ndarray,
    use_color: bool = True,
    ramp: str = RAMP_10,
    palette: Palette | None = None,
) -> Cells:
    """A frame as cells of the glyph set ``glyphs`` (no line-mode substitution).

    Parameters
    ----------
    color : ndarray, shape (H, W, 3), float32;  mask : ndarray, shape (H, W), bool
        Sized for the set by :func:`pixel_grid`.
    ramp : str
        Characters, dark to light, for ``ramp``.
    palette : Palette, optional
        Draw in its colours (:func:`termshade.output.palette.for_depth`); None: any.
    """
    return glyph_set(glyphs).cells(color, mask, use_color, ramp, palette)
