"""Terminal cells: turning a rendered frame into characters and colours.

A frame is ``color`` (H, W, 3) float32, linear and unclamped, and ``mask``
(H, W) bool, True where a face covers the pixel. The functions here map it
to :class:`Cells`, a grid of code points with foreground and background
colours. No escape codes are produced here; see :mod:`termshade.output.ansi`.

Glyph sets (their sizes and choice are data in :mod:`termshade.output.glyphs`):

``ramp``
    1 pixel per cell; the character comes from the luminance ramp
    (:func:`cells_ascii`).
``half``
    Upper half block ``▀``: fg = top pixel, bg = bottom pixel.
``braille-dots``
    2x4 dots per cell (braille's wire and cull modes); a dot is set where mask is
    True (:func:`cells_braille`). Shaded braille and ASCII are fitted by their
    shapes, :mod:`termshade.output.shapes`.
``quadrant``
    2x2 quarter blocks per cell (``▘▝▖▗▚▞▌▐▙▛▜▟``...), drawn where mask is True;
    what ``half`` draws lines with (:attr:`~termshade.output.glyphs.GlyphSet.lines`).

Ramp mapping (ramp): ``Y = 0.2126 R + 0.7152 G + 0.0722 B`` of the clamped
values, computed in float32; with a ramp of ``n`` characters the index is
``min(floor(Y * n), n - 1)``, so ``[k/n, (k+1)/n)`` maps to ``ramp[k]`` and
``Y = 1`` maps to the last character. Ramps run dark to light and contain no
whitespace, so a covered pixel is never a space, even when black.

8-bit colour (:func:`to_rgb8`, for every output, PNG included): the spec's
``round(255 * clamp(c, 0, 1))`` as ``floor(255 * c + 0.5)`` in float32; NaN
counts as 0.

In a palette (256 or 16 colours; the ``palette`` argument) each pixel is first
quantised with the ordered dither of :func:`termshade.output.palette.quantize`
(at the frame's pixels, i.e. the glyph set's sub-pixels, each cell dithered as a
whole, anchored at the top left of the screen): ``ramp`` and ``half`` then draw
each pixel in its palette colour; ``braille-dots`` draws a cell's dots in the medoid
of theirs (:func:`termshade.output.fit.palette_cells`). The characters do not change.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from termshade import kernels
from termshade.classcache import dataclass
from termshade.jit import njit

if TYPE_CHECKING:  # the palette is imported when cells are drawn in one
    from .palette import Palette

RAMP_10 = ".,:-=+*#%@"
"""Default 10-step ramp, dark to light."""

_BOURKE = "$@B%8&WM#*oahkbdpqwmZO0QLCJUYXzcvunxrjft/\\|()1{}[]?-_+~<>i!lI;:,\"^`'. "
RAMP_70 = _BOURKE[::-1].lstrip()
"""Long ramp: Paul Bourke's 70-level ramp (given light to dark, here reversed
to dark to light) without its space, as a covered pixel never maps to a
space; 69 characters."""

UPPER_HALF = 0x2580  # ▀
LOWER_HALF = 0x2584  # ▄
FULL_BLOCK = 0x2588  # █
BRAILLE_BASE = 0x2800
SPACE = 0x20

# Bit of each braille dot, indexed [row 0..3, col 0..1] within a cell.
BRAILLE_BITS = np.array([[0x01, 0x08], [0x02, 0x10], [0x04, 0x20], [0x40, 0x80]], dtype=np.uint32)

# Quadrant block of each 2x2 pattern, bits: 1 top left, 2 top right, 4 bottom left,
# 8 bottom right.
QUADRANTS = np.array(
    [
        SPACE,
        0x2598,
        0x259D,
        0x2580,
        0x2596,
        0x258C,
        0x259E,
        0x259B,
        0x2597,
        0x259A,
        0x2590,
        0x259C,
        0x2584,
        0x2599,
        0x259F,
        0x2588,
    ],
    dtype=np.uint32,
)
QUADRANT_BITS = np.array([[1, 2], [4, 8]], dtype=np.uint32)


@dataclass(frozen=True, eq=False)
class Cells:
    """A grid of terminal cells.

    Attributes
    ----------
    chars : numpy.ndarray, shape (rows, cols), uint32
        Unicode code points; each must be a single-width character.
    fg : numpy.ndarray, shape (rows, cols, 3), uint8
        Foreground RGB, meaningful where ``has_fg``.
    bg : numpy.ndarray, shape (rows, cols, 3), uint8
        Background RGB, meaningful where ``has_bg``.
    has_fg : numpy.ndarray, shape (rows, cols), bool
        False: the terminal's default foreground.
    has_bg : numpy.ndarray, shape (rows, cols), bool
        False: the terminal's default background.
    """

    chars: np.ndarray
    fg: np.ndarray
    bg: np.ndarray
    has_fg: np.ndarray
    has_bg: np.ndarray

    def __post_init__(self) -> None:
        rows, cols = np.shape(self.chars)
        for name, shape in (
            ("fg", (rows, cols, 3)),
            ("bg", (rows, cols, 3)),
            ("has_fg", (rows, cols)),
            ("has_bg", (rows, cols)),
        ):
            if np.shape(getattr(self, name)) != shape:
                raise ValueError(
                    f"Cells.{name} has shape {np.shape(getattr(self, name))}, expected {shape}"
                )
        object.__setattr__(self, "chars", np.ascontiguousarray(self.chars, dtype=np.uint32))
        object.__setattr__(self, "fg", np.ascontiguousarray(self.fg, dtype=np.uint8))
        object.__setattr__(self, "bg", np.ascontiguousarray(self.bg, dtype=np.uint8))
        object.__setattr__(self, "has_fg", np.ascontiguousarray(self.has_fg, dtype=bool))
        object.__setattr__(self, "has_bg", np.ascontiguousarray(self.has_bg, dtype=bool))

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols)."""
        return self.chars.shape

    @classmethod
    def blank(cls, rows: int, cols: int) -> Cells:
        """All spaces in default colours."""
        return cls(
            np.full((rows, cols), SPACE, np.uint32),
            np.zeros((rows, cols, 3), np.uint8),
            np.zeros((rows, cols, 3), np.uint8),
            np.zeros((rows, cols), bool),
            np.zeros((rows, cols), bool),
        )

    def text(self) -> list[str]:
        """The characters of each row as strings (no colour)."""
        flat = self.chars.astype("<u4").tobytes().decode("utf-32-le")
        cols = self.chars.shape[1]
        return (
            [flat[i : i + cols] for i in range(0, len(flat), cols)]
            if cols
            else ["" for _ in range(self.chars.shape[0])]
        )


@njit(cache=True, inline="always")
def _byte(v):
    """floor(255 * clamp(v, 0, 1) + 0.5); NaN gives 0."""
    if not v > 0.0:
        return np.uint8(0)
    if v >= 1.0:
        return np.uint8(255)
    return np.uint8(np.int32(v * np.float32(255.0) + np.float32(0.5)))


@njit(cache=True)
def _rgb8_kernel(flat, out):
    for i in range(flat.size):
        out[i] = _byte(flat[i])


def to_rgb8(color: np.ndarray) -> np.ndarray:
    """Clamp linear colour to [0, 1] and convert to 8 bit.

    Parameters
    ----------
    color : numpy.ndarray, shape (..., 3), float

    Returns
    -------
    numpy.ndarray, shape (..., 3), uint8
        ``floor(255 * clamp(c) + 0.5)`` computed in float32; NaN gives 0.
    """
    c = np.ascontiguousarray(color, dtype=np.float32)
    out = np.empty(c.shape, dtype=np.uint8)
    kernels.pick(_rgb8_kernel, "cells:rgb8_kernel")(c.reshape(-1), out.reshape(-1))
    return out


def luminance(color: np.ndarray) -> np.ndarray:
    """Relative luminance ``0.2126 R + 0.7152 G + 0.0722 B`` of clamped values.

    Parameters
    ----------
    color : numpy.ndarray, shape (..., 3), float

    Returns
    -------
    numpy.ndarray, shape (...), float32, in [0, 1]
    """
    c = np.nan_to_num(np.clip(np.asarray(color, dtype=np.float32), 0.0, 1.0), nan=0.0)
    y = (
        np.float32(0.2126) * c[..., 0]
        + np.float32(0.7152) * c[..., 1]
        + np.float32(0.0722) * c[..., 2]
    )
    return np.clip(y, 0.0, 1.0)


def ramp_indices(y: np.ndarray, n: int) -> np.ndarray:
    """Ramp index ``min(floor(y * n), n - 1)`` of luminance values.

    Parameters
    ----------
    y : numpy.ndarray, float, in [0, 1]
    n : int
        Ramp length, >= 1.

    Returns
    -------
    numpy.ndarray, same shape, int64, in 0..n-1
    """
    idx = np.floor(np.asarray(y, dtype=np.float32) * np.float32(n)).astype(np.int64)
    return np.clip(idx, 0, n - 1)


def _check_frame(color: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    color = np.asarray(color)
    mask = np.asarray(mask, dtype=bool)
    if color.ndim != 3 or color.shape[2] != 3 or mask.shape != color.shape[:2]:
        raise ValueError(
            f"expected color (H, W, 3) and mask (H, W), got {color.shape} and {mask.shape}"
        )
    return color, mask


def _ramp_codes(ramp: str) -> np.ndarray:
    if not ramp or any(ch.isspace() for ch in ramp):
        raise ValueError("a ramp must be non-empty and contain no whitespace")
    return np.array([ord(ch) for ch in ramp], dtype=np.uint32)


def snapped(
    color: np.ndarray, palette: Palette, cell: tuple[int, int] = (1, 1), dither: bool = True
) -> np.ndarray:
    """Each pixel's dithered palette colour (``dither`` False: its nearest) as frame
    values (bytes / 255), whose 8-bit codes (:func:`to_rgb8`) are the palette's bytes.

    Parameters
    ----------
    color : ndarray, shape (H, W, 3), float
    palette : Palette
    cell : (across, down)
        Pixels per terminal cell: each cell is dithered as a whole (``quantize``'s
        ``cell``).
    dither : bool
        False: each pixel the palette colour nearest it (``quantize``'s ``dither``).

    Returns
    -------
    ndarray, shape (H, W, 3), float32
    """
    from .palette import quantize

    idx = quantize(to_rgb8(color), palette, cell=cell, dither=dither)
    return palette.rgb[idx].astype(np.float32) / np.float32(255.0)


def cells_ascii(
    color: np.ndarray,
    mask: np.ndarray,
    ramp: str = RAMP_10,
    use_color: bool = True,
    palette: Palette | None = None,
) -> Cells:
    """One pixel per cell: a ramp character by luminance, coloured by the pixel.

    Parameters
    ----------
    color : numpy.ndarray, shape (rows, cols, 3), float32
        Linear, unclamped.
    mask : numpy.ndarray, shape (rows, cols), bool
        True where a face covers the pixel; False cells are default spaces.
    ramp : str
        Characters from dark to light, no whitespace.
    use_color : bool
        False: characters only, default colours everywhere.
    palette : Palette, optional
        Colours in this palette, dithered (the character by the colour itself).

    Returns
    -------
    Cells
    """
    color, mask = _check_frame(color, mask)
    codes = _ramp_codes(ramp)
    chars = np.where(
        mask, codes[ramp_indices(luminance(color), len(codes))], np.uint32(SPACE)
    ).astype(np.uint32)
    rows, cols = mask.shape
    has_fg = mask.copy() if use_color else np.zeros((rows, cols), bool)
    shown = snapped(color, palette) if use_color and palette is not None else color
    fg = to_rgb8(shown) if use_color else np.zeros((rows, cols, 3), np.uint8)
    return Cells(
        chars, fg, np.zeros((rows, cols, 3), np.uint8), has_fg, np.zeros((rows, cols), bool)
    )


@njit(cache=True)
def _half_kernel(color, mask, use_color, chars, fg, bg, has_fg, has_bg):
    """Fill the cell arrays of :func:`cells_half` (one pass over the pixels)."""
    rows, cols = chars.shape
    for r in range(rows):
        for c in range(cols):
            t = mask[2 * r, c]
            b = mask[2 * r + 1, c]
            has_fg[r, c] = use_color and (t or b)
            has_bg[r, c] = use_color and t and b
            if not use_color:
                chars[r, c] = (
                    (FULL_BLOCK if b else UPPER_HALF) if t else (LOWER_HALF if b else SPACE)
                )
                continue
            chars[r, c] = UPPER_HALF if t else (LOWER_HALF if b else SPACE)
            for k in range(3):
                top = _byte(color[2 * r, c, k])
                bot = _byte(color[2 * r + 1, c, k])
                fg[r, c, k] = top if t else bot
                bg[r, c, k] = bot


def cells_half(
    color: np.ndarray, mask: np.ndarray, use_color: bool = True, palette: Palette | None = None
) -> Cells:
    """Two vertical pixels per cell with half blocks.

    Per cell (top covered, bottom covered): both: ``▀`` fg = top, bg = bottom;
    top only: ``▀`` fg = top, default bg; bottom only: ``▄`` fg = bottom,
    default bg; neither: a default space. Without colour the shape alone is
    drawn: ``█``, ``▀``, ``▄`` or space. The rgb arrays hold the pixel
    colours even where the has_ flags are False.

    Parameters
    ----------
    color : numpy.ndarray, shape (2 * rows, cols, 3), float32
        Linear, unclamped.
    mask : numpy.ndarray, shape (2 * rows, cols), bool
    use_color : bool
    palette : Palette, optional
        Each half in its dithered colour of this palette.

    Returns
    -------
    Cells, shape (rows, cols)
    """
    color, mask = _check_frame(color, mask)
    if use_color and palette is not None:
        color = snapped(color, palette, (1, 2))
    if mask.shape[0] % 2:
        raise ValueError(f"half blocks need an even pixel height, got {mask.shape[0]}")
    rows, cols = mask.shape[0] // 2, mask.shape[1]
    chars = np.empty((rows, cols), np.uint32)
    fg = np.zeros((rows, cols, 3), np.uint8)
    bg = np.zeros((rows, cols, 3), np.uint8)
    has_fg = np.empty((rows, cols), bool)
    has_bg = np.empty((rows, cols), bool)
    kernels.pick(_half_kernel, "cells:half_kernel")(
        np.ascontiguousarray(color, dtype=np.float32),
        np.ascontiguousarray(mask),
        bool(use_color),
        chars,
        fg,
        bg,
        has_fg,
        has_bg,
    )
    return Cells(chars, fg, bg, has_fg, has_bg)


def cells_braille(
    color: np.ndarray, mask: np.ndarray, use_color: bool = True, palette: Palette | None = None
) -> Cells:
    """2x4 braille dots per cell; a dot is set where ``mask`` is True.

    The cell's fg is the mean of the clamped colours of its set dots
    (then converted to 8 bit); the bg is the default. A cell without dots
    is a default space (not the blank braille pattern U+2800).

    Parameters
    ----------
    color : numpy.ndarray, shape (4 * rows, 2 * cols, 3), float32
        Linear, unclamped.
    mask : numpy.ndarray, shape (4 * rows, 2 * cols), bool
    use_color : bool
    palette : Palette, optional
        The dots in the medoid of their dithered colours of this palette.

    Returns
    -------
    Cells, shape (rows, cols)
    """
    color, mask = _check_frame(color, mask)
    h, w = mask.shape
    if h % 4 or w % 2:
        raise ValueError(f"braille needs a pixel size that is a multiple of 4x2, got {h}x{w}")
    rows, cols = h // 4, w // 2
    m = mask.reshape(rows, 4, cols, 2)
    bits = (m * BRAILLE_BITS[None, :, None, :]).sum(axis=(1, 3), dtype=np.uint32)
    any_dot = bits > 0
    chars = np.where(any_dot, BRAILLE_BASE + bits, SPACE).astype(np.uint32)
    if not use_color:
        z3, z = np.zeros((rows, cols, 3), np.uint8), np.zeros((rows, cols), bool)
        return Cells(chars, z3, z3.copy(), z, z.copy())
    if palette is not None:
        from .fit import palette_cells, palette_rgb

        _, fgi, _ = palette_cells(color, mask, 2, 4, palette, single=True)
        fg_rgb, _ = palette_rgb(palette, fgi)
        return Cells(
            chars,
            fg_rgb,
            np.zeros((rows, cols, 3), np.uint8),
            any_dot,
            np.zeros((rows, cols), bool),
        )
    c = np.nan_to_num(np.clip(color.astype(np.float32), 0.0, 1.0), nan=0.0)
    c = c.reshape(rows, 4, cols, 2, 3) * m[..., None]
    total = c.sum(axis=(1, 3))
    count = m.sum(axis=(1, 3))
    mean = total / np.maximum(count, 1)[..., None]
    fg = to_rgb8(mean)
    return Cells(
        chars, fg, np.zeros((rows, cols, 3), np.uint8), any_dot, np.zeros((rows, cols), bool)
    )


def cells_quadrant(color: np.ndarray, mask: np.ndarray, use_color: bool = True) -> Cells:
    """2x2 quarter blocks per cell; a quarter is drawn where ``mask`` is True.

    As :func:`cells_braille`: fg is the mean colour of the drawn quarters, the bg
    the default; a cell without any is a default space.

    Parameters
    ----------
    color : numpy.ndarray, shape (2 * rows, 2 * cols, 3), float32
    mask : numpy.ndarray, shape (2 * rows, 2 * cols), bool
    use_color : bool

    Returns
    -------
    Cells, shape (rows, cols)
    """
    color, mask = _check_frame(color, mask)
    h, w = mask.shape
    if h % 2 or w % 2:
        raise ValueError(f"quadrants need an even pixel size, got {h}x{w}")
    rows, cols = h // 2, w // 2
    # the four quarters as strided views (faster than reducing a reshaped array)
    quarters = [(dy, dx) for dy in (0, 1) for dx in (0, 1)]
    bits = np.zeros((rows, cols), np.uint32)
    for (dy, dx), bit in zip(quarters, (1, 2, 4, 8), strict=True):
        bits |= mask[dy::2, dx::2].astype(np.uint32) * np.uint32(bit)
    chars = QUADRANTS[bits]
    any_on = bits > 0
    z = np.zeros((rows, cols), bool)
    if not use_color:
        z3 = np.zeros((rows, cols, 3), np.uint8)
        return Cells(chars, z3, z3.copy(), z, z.copy())
    c = np.nan_to_num(np.clip(color.astype(np.float32), 0.0, 1.0), nan=0.0)
    total = np.zeros((rows, cols, 3), np.float32)
    for dy, dx in quarters:
        total += c[dy::2, dx::2] * mask[dy::2, dx::2, None]
    count = np.zeros((rows, cols), np.float32)
    for dy, dx in quarters:
        count += mask[dy::2, dx::2]
    fg = to_rgb8(total / np.maximum(count, 1)[..., None])
    return Cells(chars, fg, np.zeros((rows, cols, 3), np.uint8), any_on, z)
