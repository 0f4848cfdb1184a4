"""Glyphs fitted by their shapes: coloured ASCII and braille, two colours per cell.

A shape set knows each glyph as its ink coverage ``alpha`` over a cell drawn
finely (anti-aliased, in [0, 1]); the terminal paints a pixel of the cell
``alpha f + (1 - alpha) b`` for foreground ``f`` and background ``b``. The frame
gives each cell ``n = across x down`` samples ``s_i`` (clamped colours, uniform
over their part of the cell). For glyph ``k`` let ``a_i`` be the mean ``alpha``
over sample ``i``'s fine pixels and, over the whole cell, in units of a sample's
area, ``G0 = sum alpha^2``, ``G1 = sum alpha (1 - alpha)``, ``G2 = sum (1 -
alpha)^2`` (so ``G0 + 2 G1 + G2 = n``). The squared error of drawing the cell
with ``(k, f, b)``, per channel, is::

    E = Q - 2 (f RA + b RB) + G0 f^2 + 2 G1 f b + G2 b^2,
    Q = sum s_i^2,  RA = sum a_i s_i,  RB = sum (1 - a_i) s_i,

least for ``[f, b] = M+ [RA, RB]`` (``M = [[G0, G1], [G1, G2]]``, ``M+`` its
pseudo-inverse), where it is ``Q - [RA, RB] M+ [RA, RB]``. For all glyphs at
once the ``RA`` are one matrix product (ink (K, n) by samples (n, cells x 3)),
so every glyph's least error is computed: the glyphs of the largest gains form
a shortlist (:data:`SHORTLIST`), whose colours are clamped to [0, 1] and whose
exact error ``E`` at the clamped colours then decides (chafa shortlists by
bitmap distance, then measures; here the shortlist is by the unclamped error
itself). A glyph must win over the space (the cell in its mean colour) by more
than :data:`TIE`, so a uniform cell is a space.

The terminal's background unknown, a partly covered cell cannot be fitted: with
at least ``whole_from`` (a half) of its samples covered, the uncovered ones take
the covered mean and the cell is fitted whole; with fewer, the glyph is the one
whose ink best matches the coverage (``f = 1``, ``b = 0`` on the covered/uncovered samples),
drawn in the covered mean over the default background. Without colour each
cell's glyph is the one whose mean ink per sample is nearest its luminance (ink =
the terminal's default foreground, assumed light on dark): a ramp that follows
the shapes.

In a palette (256 or 16 colours) the samples are first dithered
(:func:`~termshade.output.palette.quantize`, each cell as a whole, anchored at the
screen), the cell is fitted to the dithered colours, and ``f`` and ``b`` are drawn
in the colours of the cell's own samples nearest them (when both are the same
colour, the ink takes the sample colour farthest from it): the glyph's shape
carries the dither. A cell that is a space (a uniform cell, or a dithered one
whose samples no glyph's shape fits) shows one colour: its mean, dithered at cell
resolution (the 8x8 Bayer matrix over cells), so that a region between two
palette colours alternates them from cell to cell in a fixed pattern. Fitting
in direct colour and then dithering ``f`` and ``b`` from cell to cell was tried:
faster, but on the teapot at 80x24 in 256 colours, time 4, the cells' mean OKLab
distance (x 100) was 4.9 against 2.6 (``benchmarks/bench_fidelity.py --palette``).
"""

from __future__ import annotations

import os
from dataclasses import field
from functools import lru_cache

import numpy as np

from termshade import DATA, kernels
from termshade.classcache import dataclass
from termshade.jit import njit
from termshade.plain.shapes import off_angle

from .cells import BRAILLE_BASE, BRAILLE_BITS, RAMP_10, SPACE, Cells, luminance, to_rgb8
from .fit import block_sum, cell_frame, sub_pixels
from .palette import Palette, quantize

SHORTLIST = 2
"""Glyphs of largest unclamped gain whose clamped error is measured exactly (the
kernel keeps two; 1, 2, 4 and 8 measured the same on the teapot)."""
TIE = 1e-4
"""A glyph must beat the space by more than this (squared error in frame values,
over the cell's samples; one 8-bit step in one sample is 1.5e-5)."""
ANGLE_TOLERANCE = float(np.radians(25.0))
"""How far (radians) a cell's edge may run from a glyph's edge (:attr:`Shapes.angle`).
Wedges unconstrained drew an edge that runs nearly level as a row of teeth (a sloped
wedge halves a sextant's error there); the shallowest wedge slopes 34 degrees on
screen. Teapot 80x24, wedge at 4x6 samples (session 8), RMSE (k=1 / k=3, background
known): unconstrained 8.32 / 7.43; within 15 degrees 9.02 / 7.68, 20: 8.86 / 7.66,
25: 8.86 / 7.60, 30: 8.86 / 7.48 (at 30 teeth came back along the bottom)."""
CHUNK = 2048
"""Cells fitted at a time, so the work arrays stay a few MB whatever the frame."""

BRAILLE_DOT_RADIUS = 0.32
"""A braille dot's radius as a fraction of the smaller side of its 1/2 x 1/4
share of the cell (round dots, as terminals that draw braille themselves do)."""


@dataclass(frozen=True, eq=False)
class Shapes:
    """The glyphs of a shape set as the fit needs them.

    Attributes
    ----------
    name : str
    across, down : int
        Samples per cell, horizontally and vertically.
    codes : ndarray, shape (K,), uint32
        Code points; ``codes[0]`` is the space.
    ink : ndarray, shape (K, down * across), float32
        Mean coverage of each sample, row by row.
    gram : ndarray, shape (K, 3), float64
        ``(G0, G1, G2)`` (module docstring), in sample areas.
    inverse : ndarray, shape (K, 3), float64
        ``M+`` as ``(m00, m01, m11)``.
    ink_and_one : ndarray, shape (K + 1, down * across), float32
        ``ink`` and a row of ones (whose product with the samples is their sum).
    dither_step : int
        In a palette, samples per dithered pixel along each axis (divides ``across``
        and ``down``).
    whole_from : float
        With the background unknown, the share of covered samples from which a cell
        is fitted whole (module docstring): 0.5 for glyphs whose ink covers little
        of a cell (ASCII, braille), 0.9 for those that draw coverage (mosaic, wedge:
        :data:`termshade.output.blocks.WHOLE_FROM`).
    bias : ndarray, shape (K,), float32
        What each glyph must win by (squared error over the cell's samples): 0 for
        the space, :data:`TIE` for the others unless the set says more.
    dense_flat : bool
        In a palette, draw a flat cell's dither by the glyph whose mean ink is the
        share of its second colour (:func:`_by_density`): for glyphs whose ink covers
        a small part of a sample (braille, ASCII).
    density : ndarray, shape (D,), int64
        The glyphs (indices) :func:`_by_density` chooses among; empty: all. ASCII's are
        the space and the lecture's ramp :data:`~termshade.output.cells.RAMP_10`, so a
        flat dithered region reads as shading, not as a field of letters (``N``, ``W``).
    angle : ndarray, shape (K,), float32
        The direction (radians in [0, pi), on screen, y down, a cell twice as high
        as wide) of each glyph's edge, NaN for glyphs without one: a glyph is only
        drawn in a cell whose own edge runs within :data:`ANGLE_TOLERANCE` of it
        (:func:`edge_angles`).
    """

    name: str
    across: int
    down: int
    codes: np.ndarray
    ink: np.ndarray
    gram: np.ndarray
    inverse: np.ndarray
    ink_and_one: np.ndarray
    bias: np.ndarray
    dither_step: int = 1
    whole_from: float = 0.5
    dense_flat: bool = False
    angle: np.ndarray = field(default_factory=lambda: np.zeros(0, np.float32))
    density: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))

    @property
    def angled(self) -> bool:
        """Whether any glyph has an edge direction (:attr:`angle` not all NaN)."""
        return bool(np.isfinite(self.angle).any())


def shapes_from_masks(
    name: str,
    codes: np.ndarray,
    masks: np.ndarray,
    across: int,
    down: int,
    dither_step: int = 1,
    whole_from: float = 0.5,
    bias: np.ndarray | None = None,
    angle: np.ndarray | None = None,
    dense_flat: bool = False,
    density: str = "",
) -> Shapes:
    """A shape set from fine coverage masks.

    Parameters
    ----------
    name : str
    codes : ndarray, shape (K,), uint32
        ``codes[0]`` must be the space (an empty mask).
    masks : ndarray, shape (K, H, W), float in [0, 1]
        Coverage of each glyph; ``H`` a multiple of ``down``, ``W`` of ``across``.
    across, down : int
        Samples per cell.
    dither_step, whole_from, dense_flat : int, float, bool
        See :class:`Shapes`.
    bias : ndarray, shape (K,), optional
        Added to :data:`TIE` as what each glyph but the space must win by.
    angle : ndarray, shape (K,), optional
        :attr:`Shapes.angle`; None: all NaN (no glyph has an edge direction).
    density : str
        The characters of :attr:`Shapes.density` (with the space); "": all.

    Raises
    ------
    ValueError
        When the masks do not divide into the samples or do not start with a space.
    """
    m = np.clip(np.asarray(masks, np.float64), 0.0, 1.0)
    k, h, w = m.shape
    if h % down or w % across or int(codes[0]) != SPACE or m[0].any():
        raise ValueError(f"masks {m.shape} do not fit {across}x{down} samples with a space first")
    per = (h // down) * (w // across)  # fine pixels per sample
    ink = m.reshape(k, down, h // down, across, w // across).mean(axis=(2, 4))
    gram = np.stack(
        [(m * m).sum((1, 2)), (m * (1 - m)).sum((1, 2)), ((1 - m) ** 2).sum((1, 2))], axis=1
    ) / float(per)
    full = np.stack([gram[:, [0, 1]], gram[:, [1, 2]]], axis=1)  # (K, 2, 2)
    pinv = np.linalg.pinv(full)
    flat = ink.reshape(k, down * across).astype(np.float32)
    return Shapes(
        name,
        int(across),
        int(down),
        np.asarray(codes, np.uint32),
        flat,
        gram,
        np.stack([pinv[:, 0, 0], pinv[:, 0, 1], pinv[:, 1, 1]], axis=1),
        np.concatenate([flat, np.ones((1, down * across), np.float32)]),
        _bias(k, bias),
        int(dither_step),
        float(whole_from),
        bool(dense_flat),
        np.full(k, np.nan, np.float32) if angle is None else np.asarray(angle, np.float32),
        _indices(codes, density),
    )


def _indices(codes: np.ndarray, chars: str) -> np.ndarray:
    """The indices (D,) int64 into ``codes`` of the space and ``chars``, in code order;
    empty for no ``chars``."""
    if not chars:
        return np.zeros(0, np.int64)
    wanted = {SPACE, *(ord(c) for c in chars)}
    found = np.flatnonzero(np.isin(np.asarray(codes, np.int64), sorted(wanted)))
    if len(found) != len(wanted):
        raise ValueError(f"density glyphs {chars!r} are not all in the set")
    return found.astype(np.int64)


def _bias(count: int, extra: np.ndarray | None) -> np.ndarray:
    """:data:`TIE` for every glyph but the space (0), plus ``extra`` (count,)."""
    out = np.full(count, TIE, np.float32)
    if extra is not None:
        out += np.asarray(extra, np.float32)
    out[0] = 0
    return out


@lru_cache(maxsize=1)
def ascii_shapes() -> Shapes:
    """The printable ASCII characters (U+0020..U+007E) as DejaVu Sans Mono draws them
    in a 1:2 cell (``data/ascii_shapes.npy``, made by ``docs/make_ascii_shapes.py``),
    sampled 4 x 8 per cell."""
    masks = np.load(os.path.join(DATA, "ascii_shapes.npy")).astype(np.float64) / 255.0
    codes = np.arange(0x20, 0x7F, dtype=np.uint32)
    return shapes_from_masks(
        "ascii", codes, masks, 4, 8, dither_step=2, dense_flat=True, density=RAMP_10
    )


def braille_masks(fine: int = 8) -> np.ndarray:
    """Coverage (256, 4 fine, 2 fine) of the 256 braille patterns, pattern ``p`` being
    U+2800 + p: round dots of :data:`BRAILLE_DOT_RADIUS` centred in their share of
    the cell, ``fine`` x ``fine`` pixels per share, anti-aliased 4 x 4."""
    over = 4 * fine
    yy, xx = (np.mgrid[0:over, 0:over] + 0.5) / over - 0.5
    dot = (xx * xx + yy * yy <= BRAILLE_DOT_RADIUS**2).astype(np.float64)
    dot = dot.reshape(fine, 4, fine, 4).mean(axis=(1, 3))  # one share, (fine, fine)
    out = np.zeros((256, 4 * fine, 2 * fine))
    for p in range(256):
        for row in range(4):
            for col in range(2):
                if p & int(BRAILLE_BITS[row, col]):
                    out[p, row * fine : (row + 1) * fine, col * fine : (col + 1) * fine] = dot
    return out


@lru_cache(maxsize=1)
def braille_shapes() -> Shapes:
    """The braille patterns, one sample per dot (2 x 4 per cell); the space stands for
    the empty pattern U+2800."""
    codes = BRAILLE_BASE + np.arange(256, dtype=np.uint32)
    codes[0] = SPACE
    return shapes_from_masks("braille", codes, braille_masks(), 2, 4, dense_flat=True)


def fit_shapes(
    samples: np.ndarray, shapes: Shapes, edges: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The glyph and two colours of least error for each cell (module docstring).

    Parameters
    ----------
    samples : ndarray, shape (N, n, 3), float
        Each cell's samples (row by row); clamped to [0, 1] here, NaN as 0.

    Returns
    -------
    index : ndarray, shape (N,), int64
        Into ``shapes.codes``.
    fg, bg : ndarray, shape (N, 3), float32
        In [0, 1].
    """
    s = np.minimum(np.fmax(np.asarray(samples, np.float32), np.float32(0)), np.float32(1))
    count = s.shape[0]
    index = np.zeros(count, np.int64)
    fg = np.zeros((count, 3), np.float32)
    bg = np.zeros((count, 3), np.float32)
    if edges is None:
        edges = np.full(count, np.nan, np.float32)
    for start in range(0, count, CHUNK):
        part = slice(start, min(start + CHUNK, count))
        index[part], fg[part], bg[part] = _fit_chunk(s[part], shapes, edges[part])
    return index, fg, bg


def _fit_chunk(
    s: np.ndarray, shapes: Shapes, edges: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    cells, n, _ = s.shape
    # RA per glyph, channel and cell: (K, 3, cells), one product
    both = (shapes.ink_and_one @ s.transpose(1, 2, 0).reshape(n, 3 * cells)).reshape(-1, 3, cells)
    ra, total = both[:-1], np.ascontiguousarray(both[-1])  # the sums T, (3, cells)
    index = np.empty(cells, np.int64)
    fg = np.empty((cells, 3), np.float32)
    bg = np.empty((cells, 3), np.float32)
    kernels.pick(_pick_kernel, "shapes:pick_kernel")(
        ra,
        total,
        shapes.inverse.astype(np.float32),
        shapes.gram.astype(np.float32),
        shapes.bias,
        shapes.angle,
        np.ascontiguousarray(edges, np.float32),
        np.float32(ANGLE_TOLERANCE),
        index,
        fg,
        bg,
    )
    return index, fg, bg


def edge_angles(weights: np.ndarray, across: int, down: int, aspect: float = 2.0) -> np.ndarray:
    """The direction of each cell's edge: perpendicular to the least-squares gradient
    of its samples over their positions on screen (a cell ``aspect`` times as high as
    wide), channels joined by their structure tensor.

    Parameters
    ----------
    weights : ndarray, shape (N, n) or (N, n, C), float

    Returns
    -------
    ndarray, shape (N,), float32
        Radians in [0, pi) (y down); NaN where the samples do not vary.
    """
    w = np.asarray(weights, np.float32)
    if w.ndim == 2:
        w = w[..., None]
    x = np.tile((np.arange(across) + 0.5) / across, down)
    y = np.repeat((np.arange(down) + 0.5) / down * aspect, across)
    dx, dy = (x - x.mean()).astype(np.float32), (y - y.mean()).astype(np.float32)
    c = w - w.mean(axis=1, keepdims=True)
    gx = np.einsum("nkc,k->nc", c, dx) / np.float32((dx * dx).sum())
    gy = np.einsum("nkc,k->nc", c, dy) / np.float32((dy * dy).sum())
    jxx, jyy, jxy = (gx * gx).sum(1), (gy * gy).sum(1), (gx * gy).sum(1)
    gradient = 0.5 * np.arctan2(2 * jxy, jxx - jyy)
    edge = np.mod(gradient + np.pi / 2, np.pi).astype(np.float32)
    return np.where(jxx + jyy > 1e-6, edge, np.float32(np.nan)).astype(np.float32)


@njit(cache=True, inline="always")
def _clamped_pair(a, b, m00, m01, m11, g0, g1, g2):
    """The least-squares ``(f, b)`` of one channel clamped to [0, 1]; where only one of
    them had to be clamped, the other solved again for it (the least error along that
    edge of the square), in float32 in the order of the twin."""
    zero, one = np.float32(0), np.float32(1)
    f0 = m00 * a + m01 * b
    q0 = m01 * a + m11 * b
    f = min(max(f0, zero), one)
    q = min(max(q0, zero), one)
    if f != f0 and q == q0 and g2 > zero:
        q = min(max((b - g1 * f) / g2, zero), one)
    elif q != q0 and f == f0 and g0 > zero:
        f = min(max((a - g1 * q) / g0, zero), one)
    return f, q


@njit(cache=True)
def _pick_kernel(ra, total, inverse, gram, bias, angle, edge, tolerance, index, fg, bg):
    """Each cell's glyph and colours from the products ``ra`` (K, 3, N) and the sums
    ``total`` (3, N), all float32: the two glyphs of largest gain less ``bias`` (K,)
    (the first of equals), then the least exact error at clamped colours (the other
    solved again where one was clamped, :func:`_clamped_pair`) plus
    ``bias`` among the space and them; a glyph with an ``angle`` (K,) only where the
    cell's ``edge`` (N,) is within ``tolerance`` of it (NaN: no condition). Writes
    ``index`` (N,) and ``fg``, ``bg`` (N, 3). The arithmetic is float32 in the order
    of its twin."""
    count = ra.shape[0]
    cells = ra.shape[2]
    two = np.float32(2.0)
    best1 = np.full(cells, -np.inf, np.float32)
    best2 = np.full(cells, -np.inf, np.float32)
    first = np.zeros(cells, np.int64)
    second = np.zeros(cells, np.int64)
    tt = np.empty(cells, np.float32)
    for c in range(cells):
        tt[c] = total[0, c] * total[0, c] + total[1, c] * total[1, c] + total[2, c] * total[2, c]
    for k in range(count):  # glyph by glyph, the cells contiguous
        m00, m01, m11 = inverse[k, 0], inverse[k, 1], inverse[k, 2]
        c1 = m00 - two * m01 + m11
        c2 = two * (m01 - m11)
        ak = angle[k]
        for c in range(cells):
            if ak == ak and edge[c] == edge[c]:  # both given (not NaN)
                apart = abs(ak - edge[c])
                if min(apart, np.float32(np.pi) - apart) > tolerance:
                    continue
            a0, a1, a2 = ra[k, 0, c], ra[k, 1, c], ra[k, 2, c]
            ra2 = a0 * a0 + a1 * a1 + a2 * a2
            rat = a0 * total[0, c] + a1 * total[1, c] + a2 * total[2, c]
            gain = c1 * ra2 + c2 * rat + m11 * tt[c] - bias[k]
            if gain > best1[c]:
                best2[c], second[c] = best1[c], first[c]
                best1[c], first[c] = gain, k
            elif gain > best2[c]:
                best2[c], second[c] = gain, k
    if count < 2:
        second[:] = first
    for c in range(cells):
        least = np.float32(np.inf)
        index[c] = 0  # the space, if no error compares (NaN input)
        for ch in range(3):
            fg[c, ch], bg[c, ch] = np.float32(0), np.float32(0)
        for j in range(3):
            k = 0 if j == 0 else first[c] if j == 1 else second[c]
            err = np.float32(0.0)
            f3 = np.empty(3, np.float32)
            b3 = np.empty(3, np.float32)
            for ch in range(3):
                a = ra[k, ch, c]
                b = total[ch, c] - a
                f, q = _clamped_pair(
                    a, b, inverse[k, 0], inverse[k, 1], inverse[k, 2], gram[k, 0], gram[k, 1],
                    gram[k, 2],
                )  # fmt: skip
                term = -two * (f * a + q * b) + gram[k, 0] * f * f
                term = term + two * gram[k, 1] * f * q + gram[k, 2] * q * q
                err = err + term
                f3[ch], b3[ch] = f, q
            err = err + bias[k]
            if err < least:
                least = err
                index[c] = k
                for ch in range(3):
                    fg[c, ch], bg[c, ch] = f3[ch], b3[ch]


def fit_coverage(
    weight: np.ndarray, shapes: Shapes, tone: bool = False, edges: np.ndarray | None = None
) -> np.ndarray:
    """The glyph whose ink best matches ``weight`` (ink 1, elsewhere 0): least
    ``G0 - 2 sum a_i w_i`` (the error over the fine pixels) plus the glyph's
    ``bias`` (the space unless a glyph wins by more than that). ``tone``: least
    ``sum (a_i - w_i)^2`` instead, each sample's mean ink against its weight, so
    that a grey of 0.3 draws ink on about 0.3 of the cell (seen from a distance),
    where the fine error would draw nothing below 0.5.

    Parameters
    ----------
    weight : ndarray, shape (N, n), float in [0, 1]

    Returns
    -------
    ndarray, shape (N,), int64
    """
    w = np.asarray(weight, np.float32)
    index = np.zeros(w.shape[0], np.int64)
    own = (shapes.ink * shapes.ink).sum(axis=1) if tone else shapes.gram[:, 0]
    for start in range(0, w.shape[0], CHUNK):
        part = w[start : start + CHUNK]
        err = own[:, None].astype(np.float32) - 2 * (shapes.ink @ part.T)  # (K, cells)
        err += shapes.bias[:, None]
        if edges is not None:
            err[off_angle(shapes.angle, edges[start : start + CHUNK], ANGLE_TOLERANCE)] = np.inf
        index[start : start + CHUNK] = np.argmin(err, axis=0)
    return index


def _cell_samples(image: np.ndarray, across: int, down: int) -> np.ndarray:
    """(down * rows, across * cols, ...) -> (rows * cols, down * across, ...), row by row
    (:func:`~termshade.output.fit.sub_pixels`, the cells in one run)."""
    blocks = sub_pixels(image, across, down)
    return blocks.reshape(-1, *blocks.shape[2:])


def cells_shapes(
    color: np.ndarray,
    mask: np.ndarray,
    shapes: Shapes,
    use_color: bool = True,
    palette: Palette | None = None,
) -> Cells:
    """Cells of a shape set fitted to a frame (module docstring).

    Parameters
    ----------
    color : ndarray, shape (down * rows, across * cols, 3), float
        Linear, unclamped.
    mask : ndarray, shape (down * rows, across * cols), bool
    shapes : Shapes
    use_color : bool
        False: glyphs alone by luminance, default colours.
    palette : Palette, optional
        Draw in its colours; None: any colour.

    Returns
    -------
    Cells, shape (rows, cols)
    """
    across, down = shapes.across, shapes.down
    color, mask, rows, cols = cell_frame(color, mask, across, down)
    c = np.minimum(np.fmax(np.asarray(color, np.float32), np.float32(0)), np.float32(1))  # NaN: 0
    plain = c
    if use_color and palette is not None:
        c = _dither(c, palette, across, down, shapes.dither_step)
    s = _cell_samples(c, across, down)  # (N, n, 3)
    m = _cell_samples(mask, across, down)  # (N, n)
    covered = np.count_nonzero(m, axis=1)
    n = across * down
    index = np.zeros(rows * cols, np.int64)
    fg = np.zeros((rows * cols, 3), np.float32)
    bg = np.zeros((rows * cols, 3), np.float32)
    if not use_color:
        y = np.where(m, luminance(s), np.float32(0))
        index = fit_coverage(y, shapes, tone=True)
        none = np.zeros(rows * cols, bool)
        return _cells(shapes, index, fg, bg, none, none, rows, cols)
    whole = covered >= np.ceil(shapes.whole_from * n)
    samples = s[whole]
    holes = np.flatnonzero(covered[whole] < n)  # whole cells with uncovered samples
    if holes.size:
        inside = m[whole][holes]
        samples[holes] = np.where(inside[..., None], samples[holes], _mean(samples[holes], inside))
    edges = edge_angles(samples, across, down) if shapes.angled else None
    index[whole], fg[whole], bg[whole] = fit_shapes(samples, shapes, edges)
    part = (covered > 0) & ~whole
    weights = m[part].astype(np.float32)
    edges = edge_angles(weights, across, down) if shapes.angled else None
    index[part] = fit_coverage(weights, shapes, edges=edges)
    fg[part] = _mean(s[part], m[part])[:, 0]
    if palette is not None:
        space = whole & (index == 0)
        means = _covered_means(plain, mask, across, down)
        fg, bg = _in_palette(fg, bg, index, s, m, space, means, palette)
        if shapes.dense_flat:
            flat = whole & (covered == n) & _flat(plain, across, down)
            index[flat], fg[flat], bg[flat] = _by_density(s[flat], shapes)
    has_fg = (index > 0) & (covered > 0)
    return _cells(shapes, index, fg, bg, has_fg, whole, rows, cols)


def _in_palette(
    fg: np.ndarray,
    bg: np.ndarray,
    index: np.ndarray,
    s: np.ndarray,
    m: np.ndarray,
    space: np.ndarray,
    means: np.ndarray,
    palette: Palette,
) -> tuple[np.ndarray, np.ndarray]:
    """The fitted colours (N, 3) of cells fitted to dithered samples ``s`` (N, n, 3;
    covered where ``m``) as palette colours: each the nearest of the cell's covered
    samples (the ink the other colour when both would be one); a ``space`` cell its
    covered mean (``means``, (rows, cols, 3)) dithered at cell resolution."""
    fg, bg = _among(fg, s, m), _among(bg, s, m)
    same = (fg == bg).all(axis=1) & (index > 0)
    fg[same] = _farthest(bg[same], s[same], m[same])  # ink in the cell's other colour
    idx = quantize(to_rgb8(means), palette).reshape(-1)
    bg[space] = palette.rgb[idx[space]] / np.float32(255)
    return fg, bg


FLAT = 3 / 255
"""A cell whose samples lie within this of their mean (root mean square, before the
dither) is flat: in a palette its dither is drawn by glyph density."""


def _flat(image: np.ndarray, across: int, down: int) -> np.ndarray:
    """Whether each cell's pixels of ``image`` (H, W, 3) lie within :data:`FLAT` of
    their mean (root mean square): (rows * cols,) bool."""
    mean = _block_mean(image, across, down)
    square = _block_mean(image * image, across, down)
    spread = (square - mean * mean).sum(axis=2)  # the variance, summed over channels
    return (spread <= np.float32(FLAT * FLAT)).reshape(-1)


def _by_density(samples: np.ndarray, shapes: Shapes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flat cells whose dithered samples (N, n, 3) hold one or two palette colours:
    the glyph (of :attr:`Shapes.density`) whose mean ink is nearest the minority colour's
    share, in it, over the majority colour; so the cell's painted mean is its dither's
    (as near as those glyphs' ink allows; a braille dot covers
    a third of its sample: drawn where the dither put the other colour, it would
    carry a third of the share). Of glyphs of equal ink the first is taken.

    Returns
    -------
    (index (N,) int64, fg (N, 3) float32, bg (N, 3) float32)
    """
    count, n, _ = samples.shape
    first = samples[:, 0]
    same = (samples == first[:, None]).all(axis=2)  # (N, n)
    other = samples[np.arange(count), np.argmin(same, axis=1)]  # first other colour
    share = same.mean(axis=1)
    major = np.where((share >= 0.5)[:, None], first, other)
    minor = np.where((share >= 0.5)[:, None], other, first)
    want = np.minimum(share, 1 - share)  # the minority's share (0: one colour)
    pick = shapes.density if shapes.density.size else np.arange(len(shapes.codes))
    ink = shapes.ink[pick].mean(axis=1)  # (D,)
    index = pick[np.argmin(np.abs(ink[None, :] - want[:, None]), axis=1)]
    return index, minor.astype(np.float32), major.astype(np.float32)


def _covered_means(image: np.ndarray, mask: np.ndarray, across: int, down: int) -> np.ndarray:
    """The mean (rows, cols, 3) of each cell's covered pixels of ``image`` (0 where none)."""
    total = _block_mean(image * mask[..., None], across, down)
    share = _block_mean(mask[..., None].astype(np.float32), across, down)
    return total / np.maximum(share, np.float32(1e-9))


def _mean(samples: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """Mean (N, 1, 3) of each cell's samples (N, n, 3) where ``inside`` (N, n)."""
    total = (samples * inside[..., None]).sum(axis=1, keepdims=True)
    return total / np.maximum(inside.sum(axis=1), 1)[:, None, None]


def _dither(color: np.ndarray, palette: Palette, across: int, down: int, step: int) -> np.ndarray:
    """The frame's palette colours (frame values), dithered with each cell as a whole at
    ``step`` x ``step`` samples per dithered pixel (their mean)."""
    if step > 1:
        color = _block_mean(color, step, step)
    idx = quantize(to_rgb8(color), palette, cell=(across // step, down // step))
    out = palette.rgb[idx].astype(np.float32) / np.float32(255)
    return np.repeat(np.repeat(out, step, 0), step, 1) if step > 1 else out


def _block_mean(image: np.ndarray, across: int, down: int) -> np.ndarray:
    """The mean (H / down, W / across, C) of each ``across`` x ``down`` block of
    ``image`` (H, W, C) (:func:`~termshade.output.fit.block_sum`)."""
    return block_sum(image, down, across) / np.float32(across * down)


def _farthest(rgb: np.ndarray, samples: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """For each cell, the colour among its samples (N, n, 3) where ``inside`` (N, n)
    farthest from ``rgb`` (N, 3)."""
    d = np.where(inside, _distances(samples, rgb), -np.inf)
    return samples[np.arange(len(samples)), np.argmax(d, axis=1)]


def _among(rgb: np.ndarray, samples: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """For each cell, the colour among its samples (N, n, 3) where ``inside`` (N, n)
    nearest ``rgb`` (N, 3) (any sample of a cell with none inside)."""
    d = np.where(inside, _distances(samples, rgb), np.inf)
    return samples[np.arange(len(samples)), np.argmin(d, axis=1)]


def _distances(samples: np.ndarray, rgb: np.ndarray) -> np.ndarray:
    """Squared distances (N, n) of each cell's samples (N, n, 3) to its colour (N, 3),
    channel by channel (a sum over a last axis of 3 is slow in numpy)."""
    d = [samples[..., ch] - rgb[:, None, ch] for ch in range(3)]
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2]


def _cells(
    shapes: Shapes,
    index: np.ndarray,
    fg: np.ndarray,
    bg: np.ndarray,
    has_fg: np.ndarray,
    has_bg: np.ndarray,
    rows: int,
    cols: int,
) -> Cells:
    return Cells(
        shapes.codes[index].reshape(rows, cols),
        to_rgb8(fg).reshape(rows, cols, 3),
        to_rgb8(bg).reshape(rows, cols, 3),
        has_fg.reshape(rows, cols),
        has_bg.reshape(rows, cols),
    )
