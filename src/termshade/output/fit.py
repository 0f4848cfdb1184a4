"""Block glyphs fitted to a cell's sub-pixels: a pattern and two colours of least error.

A block glyph set divides a cell into ``across`` x ``down`` sub-pixels
(quadrants 2x2, sextants 2x3, octants 2x4) and can draw any of the
``2**n`` on/off patterns of its ``n`` sub-pixels, each sub-pixel in the
foreground (pattern bit set) or the background colour. Sub-pixels are
numbered row by row, left to right, as Unicode names them
(``BLOCK SEXTANT-1`` is the top left one, ``-6`` the bottom right one);
bit ``i`` of a pattern is sub-pixel ``i + 1``.

Fitting a cell whose sub-pixels are all covered (the colours ``c_i``, clamped
to [0, 1], which are the 8-bit codes / 255 a terminal shows): for a split of
the sub-pixels into sets A and B with means ``m_A``, ``m_B``, the squared error
is ``sum |c_i|^2 - |S_A|^2 / n_A - |S_B|^2 / n_B`` (``S`` the sums), so the best
split maximises ``|S_A|^2 / n_A + |S_B|^2 / n_B``. A split and its complement
draw the same picture, so only the ``2**(n-1)`` patterns with sub-pixel 1 in A
are tried (8, 32 or 128), exhaustively, as notcurses' blitters do; A is the
foreground. The whole cell in A is the full block ``█`` in the mean colour.

Cells that are partly covered keep the terminal's default background on
their uncovered sub-pixels (its colour is not known, so it cannot be fitted):
the pattern is the coverage and the foreground the mean of the covered
sub-pixels. Uncovered cells are default spaces.

In a palette (256 or 16 colours, :func:`palette_cells`) the sub-pixels are
first quantised with the ordered dither of :func:`~termshade.output.palette.quantize`,
each cell as a whole (``cell=(across, down)``: its count of pixels in the second
colour is the one nearest its ratio, in a fixed order within the cell, ranked by a
Bayer matrix at cell resolution anchored at the screen). Each cell then draws its
sub-pixels' palette colours: a cell of two colours exactly (pattern: the
sub-pixels of sub-pixel 1's colour in the foreground); a cell of more colours in
the two of them that lose least (each sub-pixel drawn in the nearer, squared
OKLab distances summed; the first pair in sub-pixel order of equals); a partly
covered cell, or a set of one colour per cell (braille), in the medoid of its
covered sub-pixels' colours (least summed squared OKLab distance to them, the
first of equals).
"""

from __future__ import annotations

import numpy as np

from termshade import kernels
from termshade.jit import njit

from .cells import FULL_BLOCK, LOWER_HALF, QUADRANTS, SPACE, UPPER_HALF, Cells, _byte, to_rgb8
from .palette import Palette, quantize

SEXTANT_BASE = 0x1FB00
OCTANT_BASE = 0x1CD00

# Sextant patterns that are older block elements (bits: 1 2 / 4 8 / 16 32).
SEXTANT_OLDER = {0: SPACE, 0b010101: 0x258C, 0b101010: 0x2590, 0b111111: FULL_BLOCK}

# Octant patterns that Unicode 16 does not encode as BLOCK OCTANT-n but as other
# characters (bits: 1 2 / 4 8 / 16 32 / 64 128): the sixteen quadrant patterns,
# the horizontal quarter bands and the single corner eighths.
OCTANT_OLDER = {
    0b00000001: 0x1CEA8,  # LEFT HALF UPPER ONE QUARTER BLOCK (octant 1)
    0b00000010: 0x1CEAB,  # RIGHT HALF UPPER ONE QUARTER BLOCK (octant 2)
    0b00000011: 0x1FB82,  # UPPER ONE QUARTER BLOCK (12)
    0b00010100: 0x1FBE6,  # MIDDLE LEFT ONE QUARTER BLOCK (35)
    0b00101000: 0x1FBE7,  # MIDDLE RIGHT ONE QUARTER BLOCK (46)
    0b00111111: 0x1FB85,  # UPPER THREE QUARTERS BLOCK (123456)
    0b01000000: 0x1CEA3,  # LEFT HALF LOWER ONE QUARTER BLOCK (octant 7)
    0b10000000: 0x1CEA0,  # RIGHT HALF LOWER ONE QUARTER BLOCK (octant 8)
    0b11000000: 0x2582,  # LOWER ONE QUARTER BLOCK (78)
    0b11111100: 0x2586,  # LOWER THREE QUARTERS BLOCK (345678)
}


def _quadrant_as_octant(q: int) -> int:
    """The octant pattern of quadrant pattern ``q`` (bits 1 TL, 2 TR, 4 BL, 8 BR):
    each quadrant is two octant rows of its column."""
    out = 0
    for bit, (row, col) in enumerate(((0, 0), (0, 1), (1, 0), (1, 1))):
        if q >> bit & 1:
            out |= (1 << (4 * row + col)) | (1 << (4 * row + 2 + col))
    return out


def sextant_table() -> np.ndarray:
    """Code point of each 2x3 pattern: U+1FB00..U+1FB3B in pattern order, skipping
    the four patterns in :data:`SEXTANT_OLDER`.

    Returns
    -------
    ndarray, shape (64,), uint32
    """
    table = np.zeros(64, np.uint32)
    nxt = SEXTANT_BASE
    for p in range(64):
        if p in SEXTANT_OLDER:
            table[p] = SEXTANT_OLDER[p]
        else:
            table[p], nxt = nxt, nxt + 1
    return table


def octant_table() -> np.ndarray:
    """Code point of each 2x4 pattern: U+1CD00..U+1CDE5 in pattern order, skipping the
    26 patterns drawn by quadrant blocks and :data:`OCTANT_OLDER`.

    Returns
    -------
    ndarray, shape (256,), uint32
    """
    older = dict(OCTANT_OLDER)
    for q in range(16):
        older[_quadrant_as_octant(q)] = int(QUADRANTS[q])
    table = np.zeros(256, np.uint32)
    nxt = OCTANT_BASE
    for p in range(256):
        if p in older:
            table[p] = older[p]
        else:
            table[p], nxt = nxt, nxt + 1
    return table


HALF_TABLE = np.array([SPACE, UPPER_HALF, LOWER_HALF, FULL_BLOCK], np.uint32)
"""Code point of each 1x2 pattern (bit 1 top, bit 2 bottom)."""
SEXTANTS = sextant_table()
OCTANTS = octant_table()


TIE = 4e-6
"""How much a split must lower a cell's squared error (colours in [0, 1], summed over
sub-pixels and channels) to be drawn instead of the full block in the mean colour:
well under one 8-bit step in one channel of one sub-pixel, (1/255)^2 ~ 1.5e-5, so
that rounding never splits a uniform cell."""


def split_patterns(n: int) -> np.ndarray:
    """The patterns tried for ``n`` sub-pixels: those with sub-pixel 1 set, the full
    pattern first, then the others in Gray-code order of bits 2..n (each differs
    from the one before in one sub-pixel, which the compiled fit updates in O(1)).

    Returns
    -------
    ndarray, shape (2**(n-1),), int64
    """
    q = np.arange(2 ** (n - 1), dtype=np.int64)
    gray = (q ^ (q >> 1)) * 2 + 1
    full = 2**n - 1
    return np.concatenate([[full], gray[gray != full]])


def sub_pixels(image: np.ndarray, across: int, down: int) -> np.ndarray:
    """The sub-pixels of each cell, row by row.

    Parameters
    ----------
    image : ndarray, shape (down * rows, across * cols, ...)

    Returns
    -------
    ndarray, shape (rows, cols, down * across, ...)
    """
    h, w = image.shape[:2]
    rows, cols = h // down, w // across
    blocks = image.reshape(rows, down, cols, across, *image.shape[2:])
    blocks = np.moveaxis(blocks, 2, 1)  # (rows, cols, down, across, ...)
    return blocks.reshape(rows, cols, down * across, *image.shape[2:])


@njit(cache=True, inline="always")
def _clamp(v):
    """clamp(v, 0, 1) in float64; NaN gives 0."""
    if not v > 0.0:
        return 0.0
    return min(float(v), 1.0)


@njit(cache=True)
def _fit_kernel(color, mask, across, down, table, use_color, chars, fg, bg, has_fg, has_bg):
    """Fill the cell arrays of :func:`fit_cells` (cell by cell; the splits in
    Gray-code order, moving one sub-pixel between the sums per step)."""
    rows, cols = chars.shape
    n = across * down
    full = (1 << n) - 1
    c = np.empty((n, 3))
    inv = np.zeros(n + 1)  # 1 / set size
    for m in range(1, n + 1):
        inv[m] = 1.0 / m
    flip = np.zeros(1 << (n - 1), np.int64)  # sub-pixel moved at each Gray-code step
    for step in range(1, 1 << (n - 1)):
        low = 0
        while not (step >> low) & 1:
            low += 1
        flip[step] = low + 1
    for r in range(rows):
        for q in range(cols):
            bits = 0
            for i in range(n):
                y, x = r * down + i // across, q * across + i % across
                if mask[y, x]:
                    bits |= 1 << i
                for k in range(3):
                    c[i, k] = _clamp(color[y, x, k])
            chars[r, q] = table[bits]
            has_fg[r, q] = use_color and bits > 0
            has_bg[r, q] = False
            if not use_color or bits == 0:
                continue
            if bits != full:  # partly covered: coverage over the default background
                cnt = 0
                for i in range(n):
                    cnt += (bits >> i) & 1
                for k in range(3):
                    s = 0.0
                    for i in range(n):
                        if (bits >> i) & 1:
                            s += c[i, k]
                    fg[r, q, k] = _byte(np.float32(s / cnt))
                continue
            t0 = 0.0
            t1 = 0.0
            t2 = 0.0
            for i in range(n):
                t0 += c[i, 0]
                t1 += c[i, 1]
                t2 += c[i, 2]
            score_full = (t0 * t0 + t1 * t1 + t2 * t2) / n
            # Gray code over bits 1..n-1, starting from pattern 1 (sub-pixel 1 alone)
            a0, a1, a2 = c[0, 0], c[0, 1], c[0, 2]
            na = 1
            pattern = 1
            best, best_score = 1, -1.0
            for step in range(1, (1 << (n - 1)) + 1):
                if pattern != full:
                    b0, b1, b2 = t0 - a0, t1 - a1, t2 - a2
                    score = (a0 * a0 + a1 * a1 + a2 * a2) * inv[na] + (
                        b0 * b0 + b1 * b1 + b2 * b2
                    ) * inv[n - na]
                    if score > best_score:
                        best, best_score = pattern, score
                if step == 1 << (n - 1):
                    break
                i = flip[step]
                if (pattern >> i) & 1:
                    a0, a1, a2, na = a0 - c[i, 0], a1 - c[i, 1], a2 - c[i, 2], na - 1
                else:
                    a0, a1, a2, na = a0 + c[i, 0], a1 + c[i, 1], a2 + c[i, 2], na + 1
                pattern ^= 1 << i
            if not best_score > score_full + TIE:
                chars[r, q] = table[full]
                for k in range(3):
                    fg[r, q, k] = _byte(np.float32((t0, t1, t2)[k] / n))
                continue
            chars[r, q] = table[best]
            has_bg[r, q] = True
            cnt = 0
            for i in range(n):
                cnt += (best >> i) & 1
            for k in range(3):
                s = 0.0
                tk = t0 if k == 0 else (t1 if k == 1 else t2)
                for i in range(n):
                    if (best >> i) & 1:
                        s += c[i, k]
                fg[r, q, k] = _byte(np.float32(s / cnt))
                bg[r, q, k] = _byte(np.float32((tk - s) / (n - cnt)))


@njit(cache=True)
def _palette_kernel(idx, mask, across, down, single, dist, pattern, fg, bg):
    """Fill ``pattern`` (rows, cols) int64 and the palette indices ``fg``, ``bg``
    (rows, cols) int64 (-1: none) of :func:`palette_cells`."""
    rows, cols = pattern.shape
    n = across * down
    full = (1 << n) - 1
    ids = np.empty(n, np.int64)
    cov = np.empty(n, np.bool_)
    for r in range(rows):
        for q in range(cols):
            bits = 0
            for i in range(n):
                y, x = r * down + i // across, q * across + i % across
                ids[i] = idx[y, x]
                cov[i] = mask[y, x]
                if cov[i]:
                    bits |= 1 << i
            pattern[r, q] = bits
            fg[r, q] = -1
            bg[r, q] = -1
            if bits == 0:
                continue
            if single or bits != full:  # one colour: the medoid of the covered ones
                best_j = -1
                best = 0.0
                for j in range(n):
                    if not cov[j]:
                        continue
                    s = 0.0
                    for k in range(n):
                        if cov[k]:
                            s += dist[ids[k], ids[j]]
                    if best_j < 0 or s < best:
                        best = s
                        best_j = j
                fg[r, q] = ids[best_j]
                continue
            bi = -1
            bj = -1
            best = 0.0
            for i in range(n):
                for j in range(i + 1, n):
                    if ids[i] == ids[j]:
                        continue
                    s = 0.0
                    for k in range(n):
                        s += min(dist[ids[k], ids[i]], dist[ids[k], ids[j]])
                    if bi < 0 or s < best:
                        best = s
                        bi = i
                        bj = j
            if bi < 0:  # one colour
                fg[r, q] = ids[0]
                continue
            cx, cy = ids[bi], ids[bj]
            first = dist[ids[0], cx] <= dist[ids[0], cy]
            p = 0
            for k in range(n):
                if (dist[ids[k], cx] <= dist[ids[k], cy]) == first:
                    p |= 1 << k
            pattern[r, q] = p
            fg[r, q] = cx if first else cy
            if p != full:
                bg[r, q] = cy if first else cx


def palette_cells(
    color: np.ndarray,
    mask: np.ndarray,
    across: int,
    down: int,
    palette: Palette,
    single: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pattern and palette colours of each cell, from the dithered sub-pixels (see the
    module docstring).

    Parameters
    ----------
    color : ndarray, shape (down * rows, across * cols, 3), float
        Linear, unclamped.
    mask : ndarray, shape (down * rows, across * cols), bool
    across, down : int
    palette : Palette
    single : bool
        One colour per cell over its coverage (braille).

    Returns
    -------
    pattern : ndarray, shape (rows, cols), int64
        Bit ``i``: sub-pixel ``i + 1`` (row by row) is drawn in the foreground.
    fg, bg : ndarray, shape (rows, cols), int64
        Palette indices, -1 for none (the default colour).
    """
    mask = np.ascontiguousarray(mask, dtype=bool)
    h, w = mask.shape
    rows, cols = h // down, w // across
    idx = quantize(to_rgb8(color), palette, cell=(across, down), single=single)
    pattern = np.empty((rows, cols), np.int64)
    fg = np.empty((rows, cols), np.int64)
    bg = np.empty((rows, cols), np.int64)
    kernels.pick(_palette_kernel, "fit:palette_kernel")(
        idx, mask, int(across), int(down), bool(single), palette.distances(), pattern, fg, bg
    )
    return pattern, fg, bg


def palette_rgb(palette: Palette, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The bytes (..., 3) uint8 of palette indices (...) and where there is one (index
    >= 0; the bytes are 0 where there is none)."""
    has = index >= 0
    return np.where(has[..., None], palette.rgb[np.where(has, index, 0)], 0).astype(np.uint8), has


def cell_frame(
    color: np.ndarray, mask: np.ndarray, across: int, down: int
) -> tuple[np.ndarray, np.ndarray, int, int]:
    """``color`` and ``mask`` as arrays, checked to be a frame of cells of ``across`` x
    ``down`` sub-pixels, and its (rows, cols).

    Raises
    ------
    ValueError
        For a colour that is not (down * rows, across * cols, 3) or a mask of another
        size.
    """
    color = np.asarray(color)
    mask = np.asarray(mask, dtype=bool)
    h, w = mask.shape
    if color.shape != (h, w, 3) or h % down or w % across:
        raise ValueError(
            f"expected color ({down}k, {across}j, 3) and a matching mask, "
            f"got {color.shape} and {mask.shape}"
        )
    return color, mask, h // down, w // across


def fit_cells(
    color: np.ndarray,
    mask: np.ndarray,
    across: int,
    down: int,
    table: np.ndarray,
    use_color: bool = True,
    palette: Palette | None = None,
) -> Cells:
    """Cells of a block glyph set fitted to a frame (see the module docstring).

    Parameters
    ----------
    color : ndarray, shape (down * rows, across * cols, 3), float
        Linear, unclamped.
    mask : ndarray, shape (down * rows, across * cols), bool
    across, down : int
        Sub-pixels per cell.
    table : ndarray, shape (2 ** (across * down),), uint32
        Code point of each pattern.
    use_color : bool
        False: the coverage pattern alone, default colours.
    palette : Palette, optional
        Draw in these colours (:func:`palette_cells`); None: any colour.

    Returns
    -------
    Cells, shape (rows, cols)
    """
    color, mask, rows, cols = cell_frame(color, mask, across, down)
    if palette is not None and use_color:
        pattern, fgi, bgi = palette_cells(color, mask, across, down, palette)
        fg_rgb, has_fg = palette_rgb(palette, fgi)
        bg_rgb, has_bg = palette_rgb(palette, bgi)
        chars = np.asarray(table, np.uint32)[pattern]
        return Cells(chars, fg_rgb, bg_rgb, has_fg, has_bg)
    chars = np.empty((rows, cols), np.uint32)
    fg = np.zeros((rows, cols, 3), np.uint8)
    bg = np.zeros((rows, cols, 3), np.uint8)
    has_fg = np.empty((rows, cols), bool)
    has_bg = np.empty((rows, cols), bool)
    kernels.pick(_fit_kernel, "fit:fit_kernel")(
        np.ascontiguousarray(color, dtype=np.float32),
        np.ascontiguousarray(mask),
        int(across),
        int(down),
        np.ascontiguousarray(table, dtype=np.uint32),
        bool(use_color),
        chars,
        fg,
        bg,
        has_fg,
        has_bg,
    )
    return Cells(chars, fg, bg, has_fg, has_bg)


def cells_quadrant_fit(
    color: np.ndarray, mask: np.ndarray, use_color: bool = True, palette: Palette | None = None
) -> Cells:
    """2x2 quadrant blocks fitted to each cell (:func:`fit_cells`)."""
    return fit_cells(color, mask, 2, 2, QUADRANTS, use_color, palette)


def cells_sextant(
    color: np.ndarray, mask: np.ndarray, use_color: bool = True, palette: Palette | None = None
) -> Cells:
    """2x3 sextant blocks fitted to each cell (:func:`fit_cells`)."""
    return fit_cells(color, mask, 2, 3, SEXTANTS, use_color, palette)


def cells_octant(
    color: np.ndarray, mask: np.ndarray, use_color: bool = True, palette: Palette | None = None
) -> Cells:
    """2x4 octant blocks fitted to each cell (:func:`fit_cells`)."""
    return fit_cells(color, mask, 2, 4, OCTANTS, use_color, palette)


BLOCK_SETS = ("half", "quadrant", "sextant", "octant")
"""The glyph sets whose cells are two-colour block patterns."""
TWO_COLOUR_SETS = (*BLOCK_SETS, "ascii", "braille", "mosaic", "wedge")
"""The glyph sets that fit two colours per cell, and so can draw a known background
(:func:`on_background`)."""


def on_background(
    color: np.ndarray,
    mask: np.ndarray,
    across: int,
    down: int,
    background: tuple[float, float, float],
) -> tuple[np.ndarray, np.ndarray]:
    """A frame for a terminal whose background colour is known: each cell with any
    covered sub-pixel becomes fully covered, its uncovered sub-pixels in
    ``background``, so that the fit chooses both colours (and may draw the
    background explicitly); cells without any stay uncovered.

    Parameters
    ----------
    color : ndarray, shape (down * rows, across * cols, 3), float
    mask : ndarray, shape (down * rows, across * cols), bool
    background : (r, g, b)
        The terminal's background as frame values (8-bit / 255).

    Returns
    -------
    (color (same shape) float32, mask (same shape) bool)
    """
    h, w = mask.shape
    any_on = mask.reshape(h // down, down, w // across, across).any(axis=(1, 3))
    cell_mask = np.repeat(np.repeat(any_on, down, 0), across, 1)
    bg = np.asarray(background, np.float32)
    return np.where(mask[..., None], np.asarray(color, np.float32), bg), cell_mask


def block_sum(a: np.ndarray, down: int, across: int) -> np.ndarray:
    """Sums of ``across`` x ``down`` blocks of ``a`` (down*H, across*W, C) -> (H, W, C),
    one axis at a time (numpy reduces one strided axis much faster than two)."""
    h, w, ch = a.shape[0] // down, a.shape[1] // across, a.shape[2]
    rows = a.reshape(h, down, w * across * ch).sum(axis=1)
    return rows.reshape(h, w, across, ch).sum(axis=2)


def downsample(
    color: np.ndarray,
    mask: np.ndarray,
    depth: np.ndarray,
    face: np.ndarray,
    k: int,
    background: tuple[float, float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Area-average ``k`` x ``k`` samples to one pixel.

    Without ``background`` (the terminal's is not known) a pixel is covered
    when more than half its samples are; its colour is the mean of its covered
    samples (of its uncovered ones, the frame's background, when it is not
    covered), so an edge pixel is never blended with a colour the terminal may
    not have. With ``background``, a pixel is covered when any sample is, and
    its colour is the mean of all samples, uncovered ones counting as
    ``background``. Depth and face are those of the nearest covered sample.

    Parameters
    ----------
    color : ndarray, shape (k * H, k * W, 3), float32
    mask : ndarray, shape (k * H, k * W), bool
    depth : ndarray, shape (k * H, k * W), float32
    face : ndarray, shape (k * H, k * W), int32
    k : int
    background : (r, g, b), optional

    Returns
    -------
    (color (H, W, 3) float32, mask (H, W) bool, depth (H, W) float32, face (H, W) int32)
    """
    c = np.asarray(color, np.float32)
    m = np.asarray(mask, bool)
    count = block_sum(m[..., None].astype(np.int32), k, k)[..., 0]
    covered_sum = block_sum(np.where(m[..., None], c, np.float32(0)), k, k)
    others = k * k - count
    if background is None:
        covered = 2 * count > k * k
        rest = block_sum(c, k, k) - covered_sum
        out = np.where(
            covered[..., None],
            covered_sum / np.maximum(count, 1)[..., None],
            rest / np.maximum(others, 1)[..., None],
        )
    else:
        covered = count > 0
        out = (covered_sum + others[..., None] * np.asarray(background, np.float32)) / (k * k)
    out = out.astype(np.float32)
    d = sub_pixels(np.where(m, depth, np.float32(np.inf)), k, k)  # (H, W, k*k)
    near = np.argmin(d, axis=2)[..., None]
    out_depth = np.where(covered, np.take_along_axis(d, near, 2)[..., 0], np.float32(np.inf))
    out_face = np.where(covered, np.take_along_axis(sub_pixels(face, k, k), near, 2)[..., 0], -1)
    return out, covered, out_depth.astype(np.float32), out_face.astype(np.int32)
