"""Sixel images: a palette of at most 256 colours and bands of six pixel rows.

Data only, no terminal I/O. Format (DEC's VT330/VT340 manual; xterm's
ctlseqs): ``ESC P 0;P2;0 q "1;1;W;H`` (raster attributes: 1:1 pixels, W x H),
colour registers ``#n;2;R;G;B`` (R, G, B in percent), then the picture band
by band: for each colour used in a band, ``#n`` and one character per column
whose six bits (``char - 63``, least significant bit at the top) say which of
the band's six pixels take that colour, ``!N c`` repeating ``c`` N times; ``$``
returns to the band's first column for the next colour and ``-`` starts the
next band. ``P2 = 1``: pixels no colour sets keep what the terminal had
(the terminal's background for a new image), so uncovered pixels are left out.

A frame's palette (:func:`palette_for`) is median-cut from the frame itself,
at most the registers the terminal has (:data:`REGISTERS` unless it reports
another number). Pixels are mapped to it with ordered dithering fixed in
screen space (:func:`indices`), two ways, chosen by the palette's size:

- up to :data:`PAIR_MAX` colours the palette is coarse, and each pixel is a
  dithered mix of two of its colours chosen in OKLab
  (:func:`termshade.output.palette.quantize`);
- above, the palette is dense (a median cut of 256 colours of one shaded
  material lies about one level apart), and a mix of two colours per 8-level
  cell of the colour cube shows as contours. Instead each pixel, offset by
  the 8 x 8 Bayer threshold times the palette's spacing (the median distance
  of a colour to its nearest neighbour), takes the nearest palette colour
  (squared RGB distance) of its node on a 128-level grid, found the first
  time a frame meets the node. Measured on the teapot at 640 x 384 with 256
  registers: RMSE 2.0 against 2.2 for the pairs, without their contours.
"""

from __future__ import annotations

import numpy as np

from termshade import kernels
from termshade.jit import njit

from .kinds import REGISTERS
from .palette import BAYER, Palette, quantize

START = b"\x1bP0;1;0q"
"""DCS with P2 = 1 (pixels left out stay as they are)."""
END = b"\x1b\\"


PAIR_MAX = 64
"""Largest palette mapped by pairs of colours (see the module docstring)."""

GRID_SHIFT = 1
"""Bits dropped per channel for the nearest-colour cache: a 128-level grid (a coarser
one merges the few levels the dither moves a pixel by in a dense palette)."""

PALETTE_SAMPLES = 16384
"""Pixels the median cut of :func:`palette_for` looks at, at most (a regular
subsample): 1/15 of a 640 x 384 frame cuts in about 2 ms instead of 30."""


@njit(cache=True)
def _digits(value, out, pos):
    """Write ``value`` >= 0 in decimal at ``out[pos:]``; return the new position."""
    if value == 0:
        out[pos] = 48
        return pos + 1
    n = 0
    v = value
    while v > 0:
        n += 1
        v //= 10
    for k in range(n - 1, -1, -1):
        out[pos + k] = 48 + value % 10
        value //= 10
    return pos + n


@njit(cache=True)
def _bands_kernel(index, drawn, colors, out):
    """Sixel data of an indexed image into ``out``; returns the bytes written.

    index (H, W) uint8, drawn (H, W) bool, colors: palette size, out uint8 of
    at least :func:`data_bound` bytes.
    """
    height, width = index.shape
    bits = np.zeros((colors, width), np.uint8)
    first = np.full(colors, width, np.int64)
    last = np.full(colors, -1, np.int64)
    order = np.empty(colors, np.int64)
    pos = 0
    for top in range(0, height, 6):
        n = 0
        for k in range(min(6, height - top)):
            for x in range(width):
                if drawn[top + k, x]:
                    c = index[top + k, x]
                    if last[c] < 0:
                        order[n] = c
                        n += 1
                    bits[c, x] |= np.uint8(1 << k)
                    first[c] = min(first[c], x)
                    last[c] = max(last[c], x)
        for j in range(n):
            c = order[j]
            out[pos] = 35  # '#'
            pos = _digits(c, out, pos + 1)
            x = 0
            while x <= last[c]:
                v = bits[c, x] if x >= first[c] else 0
                run = 1
                while x + run <= last[c] and (bits[c, x + run] if x + run >= first[c] else 0) == v:
                    run += 1
                if run > 3:
                    out[pos] = 33  # '!'
                    pos = _digits(run, out, pos + 1)
                    out[pos] = 63 + v
                    pos += 1
                else:
                    for _ in range(run):
                        out[pos] = 63 + v
                        pos += 1
                x += run
            for x in range(first[c], last[c] + 1):
                bits[c, x] = 0
            first[c] = width
            last[c] = -1
            if j < n - 1:
                out[pos] = 36  # '$'
                pos += 1
        out[pos] = 45  # '-'
        pos += 1
    return pos


@njit(cache=True)
def _nearest_kernel(rgb, palette, threshold, spread, shift, cache, out):
    """Nearest palette colour of each pixel offset by its Bayer threshold; see
    :func:`nearest`. ``cache`` (2 ** (3 * (8 - shift)),) int32, -1 = unknown."""
    height, width = rgb.shape[:2]
    levels = 256 >> shift
    half = (1 << shift) >> 1
    n = palette.shape[0]
    for y in range(height):
        for x in range(width):
            t = threshold[y % threshold.shape[0], x % threshold.shape[1]] * spread
            node = 0
            for k in range(3):
                v = int(np.floor(rgb[y, x, k] + t + 0.5))
                v = min(max(v, 0), 255)
                node = node * levels + (v >> shift)
            best = cache[node]
            if best < 0:
                r = (node // (levels * levels)) * (1 << shift) + half
                g = (node // levels % levels) * (1 << shift) + half
                b = (node % levels) * (1 << shift) + half
                best_d = 1 << 30
                for j in range(n):
                    dr = r - palette[j, 0]
                    dg = g - palette[j, 1]
                    db = b - palette[j, 2]
                    d = dr * dr + dg * dg + db * db
                    if d < best_d:
                        best_d = d
                        best = j
                cache[node] = best
            out[y, x] = best


def spacing(palette: np.ndarray) -> float:
    """Median distance (RGB levels) of a palette colour to its nearest other colour;
    0 for a single colour.

    Parameters
    ----------
    palette : ndarray, shape (N, 3), uint8
    """
    p = np.asarray(palette, dtype=np.float64)
    if len(p) < 2:
        return 0.0
    d = _squared_distances(p, p)
    np.fill_diagonal(d, np.inf)
    return float(np.median(np.sqrt(d.min(axis=1))))


def _squared_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a_i - b_j|^2 for (N, 3) and (M, 3) float64 as |a|^2 + |b|^2 - 2 a.b (one matrix
    product instead of an (N, M, 3) array; exact for byte values in float64)."""
    return np.maximum((a * a).sum(1)[:, None] + (b * b).sum(1)[None, :] - 2.0 * a @ b.T, 0.0)


THRESHOLDS = (BAYER.astype(np.float64) + 0.5) / BAYER.size - 0.5
"""The 8 x 8 Bayer thresholds (:data:`termshade.output.palette.BAYER`) as offsets in
(-1/2, 1/2), float64."""


def nearest(rgb: np.ndarray, palette: np.ndarray, dither: bool = True) -> np.ndarray:
    """Palette indices of an image: the nearest colour after an ordered-dither offset.

    Pixel (y, x) is moved by ``t(y, x) * spacing(palette)`` on every channel,
    ``t`` the 8 x 8 Bayer threshold at the pixel's screen position (0 without
    ``dither``), and takes the palette colour nearest to the centre of its node
    on a 128-level grid.

    Parameters
    ----------
    rgb : ndarray, shape (H, W, 3), uint8
    palette : ndarray, shape (N, 3), uint8

    Returns
    -------
    ndarray, shape (H, W), uint8
    """
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    out = np.empty(rgb.shape[:2], np.uint8)
    cache = np.full(1 << (3 * (8 - GRID_SHIFT)), -1, np.int32)
    kernels.pick(_nearest_kernel, "sixel:nearest_kernel")(
        rgb,
        np.ascontiguousarray(palette, dtype=np.int32),
        THRESHOLDS,
        spacing(palette) if dither else 0.0,
        GRID_SHIFT,
        cache,
        out,
    )
    return out


def indices(rgb: np.ndarray, palette: np.ndarray, dither: bool = True) -> np.ndarray:
    """Palette indices of an image by the rule of the module docstring.

    Parameters
    ----------
    rgb : ndarray, shape (H, W, 3), uint8
    palette : ndarray, shape (N, 3), uint8

    Returns
    -------
    ndarray, shape (H, W), uint8
    """
    if len(palette) <= PAIR_MAX:
        return quantize(rgb, Palette.from_rgb(palette, "frame"), dither=dither)
    return nearest(rgb, palette, dither)


def data_bound(height: int, width: int, colors: int) -> int:
    """Most bytes :func:`_bands_kernel` can write: per band, per colour used in it
    (at most ``min(colors, 6 * width)``), ``#nnn``, ``$`` and a character per column."""
    bands = -(-height // 6)
    return bands * (min(colors, 6 * width) * (width + 6) + 1) + 1


def bands(index: np.ndarray, drawn: np.ndarray, colors: int) -> bytes:
    """The sixel picture data of an indexed image (without header or palette).

    Parameters
    ----------
    index : ndarray, shape (H, W), uint8
        Palette index of each pixel.
    drawn : ndarray, shape (H, W), bool
        Pixels to set; the others are left out.
    colors : int
        Palette size (every index is below it), 1..256.
    """
    index = np.ascontiguousarray(index, dtype=np.uint8)
    drawn = np.ascontiguousarray(drawn, dtype=np.bool_)
    height, width = index.shape
    out = np.empty(data_bound(height, width, colors), np.uint8)
    n = kernels.pick(_bands_kernel, "sixel:bands_kernel")(index, drawn, colors, out)
    return out[:n].tobytes()


def registers(palette: np.ndarray) -> bytes:
    """Colour register definitions ``#n;2;R;G;B`` (percent, rounded) of a palette.

    Parameters
    ----------
    palette : ndarray, shape (N, 3), uint8
    """
    percent = (np.asarray(palette, dtype=np.int32) * 200 + 255) // 510
    return b"".join(
        b"#%d;2;%d;%d;%d" % (n, r, g, b) for n, (r, g, b) in enumerate(percent.tolist())
    )


def palette_for(rgb: np.ndarray, drawn: np.ndarray, colors: int = REGISTERS) -> np.ndarray:
    """A palette of at most ``colors`` entries for the drawn pixels of a frame:
    median cut (Pillow) of a regular subsample of at most :data:`PALETTE_SAMPLES`.

    Parameters
    ----------
    rgb : ndarray, shape (H, W, 3), uint8
    drawn : ndarray, shape (H, W), bool

    Returns
    -------
    ndarray, shape (N, 3), uint8, 1 <= N <= colors
    """
    from PIL import Image

    pixels = np.asarray(rgb)[np.asarray(drawn)]
    if len(pixels) == 0:
        return np.zeros((1, 3), np.uint8)
    step = max(1, len(pixels) // PALETTE_SAMPLES)
    sample = np.ascontiguousarray(pixels[::step][None, :, :])
    cut = Image.fromarray(sample, "RGB").quantize(
        colors=int(colors), method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    used = np.unique(np.asarray(cut))
    flat = np.asarray((cut.getpalette() or [])[: 3 * (int(used.max()) + 1)], dtype=np.uint8)
    return flat.reshape(-1, 3)[used]


def palette_error(rgb: np.ndarray, drawn: np.ndarray, palette: np.ndarray) -> float:
    """RMS distance (RGB levels) of a regular subsample of the drawn pixels (every
    8th row and column, at most :data:`ERROR_SAMPLES`) to their nearest palette
    colour: how well ``palette`` still fits a frame.

    Parameters
    ----------
    rgb : ndarray, shape (H, W, 3), uint8
    drawn : ndarray, shape (H, W), bool
    palette : ndarray, shape (N, 3), uint8
    """
    pixels = np.asarray(rgb)[::8, ::8][np.asarray(drawn)[::8, ::8]]
    if len(pixels) == 0:
        return 0.0
    sample = pixels[:: max(1, -(-len(pixels) // ERROR_SAMPLES))].astype(np.float64)
    d = _squared_distances(sample, np.asarray(palette, np.float64))
    return float(np.sqrt(d.min(axis=1).mean()))


ERROR_SAMPLES = 512
"""Pixels :func:`palette_error` measures at most."""


def image(
    rgba: np.ndarray,
    *,
    colors: int = REGISTERS,
    background: tuple[int, int, int] | None = None,
    dither: bool = True,
    palette: np.ndarray | None = None,
) -> bytes:
    """A sixel image of an RGBA frame.

    Parameters
    ----------
    rgba : ndarray, shape (H, W, 4), uint8
        Pixels with alpha 0 are left out (the terminal's background shows),
        unless ``background`` is given.
    colors : int
        Colour registers to use, 2..256 (one more is taken for ``background``).
    background : (r, g, b) 8-bit, optional
        Paint uncovered pixels in this colour, so that the image replaces what
        was there (the viewer's frames).
    dither : bool
        Ordered dithering (:func:`indices`).
    palette : ndarray, shape (N, 3), uint8, optional
        The colours to use (at most ``colors``, less one with ``background``);
        default: :func:`palette_for` the frame.
    """
    rgba = np.asarray(rgba)
    height, width = rgba.shape[:2]
    rgb, covered = rgba[..., :3], rgba[..., 3] > 0
    limit = max(int(colors) - (background is not None), 1)
    palette = palette_for(rgb, covered, limit) if palette is None else np.asarray(palette)
    index = indices(rgb, palette, dither)
    drawn = covered
    if background is not None:
        index = np.where(covered, index, len(palette)).astype(np.uint8)
        palette = np.vstack([palette, np.asarray(background, np.uint8)[None]])
        drawn = np.ones_like(covered)
    head = START + b'"1;1;%d;%d' % (width, height)
    return head + registers(palette) + bands(index, drawn, len(palette)) + END
