"""Palettes and colour quantisation: OKLab matching with a stable ordered dither.

Everything here is data and arithmetic on it; no escape codes are written
(that is :mod:`termshade.output.ansi`'s job).

OKLab
-----
:func:`oklab` is Björn Ottosson's OKLab (2020) of sRGB bytes: the sRGB
transfer function undone (IEC 61966-2-1), linear sRGB to LMS (his matrix
``M1``), a cube root, LMS' to Lab (``M2``). White is L = 1, a = b = 0.

Palettes
--------
A :class:`Palette` is up to 256 colours (sRGB bytes) with their OKLab values.
:data:`XTERM256` is the 6x6x6 colour cube and the 24 greys of xterm, its
entry ``i`` being terminal colour ``16 + i``: colours 0..15 are left out,
since terminals theme them and their real values are not known.
:data:`XTERM16` is xterm's default values of colours 0..15, entry ``i``
being colour ``i``.

Quantisation (:func:`quantize`)
-------------------------------
Each pixel is drawn as one of two palette colours, A or B, chosen per pixel
by an ordered dither: B where the pixel's position in the segment from A to
B is beyond the threshold of a fixed 8x8 Bayer matrix at the pixel's screen
position, so that the mix averages to the pixel's colour and a still region
draws the same indices whatever changes elsewhere.

- **The pair.** For the pixel's colour ``q`` in OKLab, A is tried among the
  :data:`A_CANDIDATES` nearest palette colours and B among the
  :data:`B_CANDIDATES` nearest (all of them in a smaller palette). With ``t``
  the pixel's position on the segment from A to B (below) and ``m`` the mix,
  the pair of least ``|q - m|^2 + weight * t (1 - t) |B - A|^2`` wins against
  each A alone (its OKLab distance): the first term is the error of the mix (the
  mix is made in bytes; its OKLab error is first estimated through the Jacobian of
  OKLab at the colour, and a pair that would win on the estimate is measured again
  with the mix's own OKLab: far from the colour the estimate misleads, and had
  drawn ``#503214`` as the grey 237 with dots of magenta 89, a mean further from it
  than 237 alone), the second the variance of the two-colour pattern around it,
  i.e. how visible the dither is.
- **The weight** follows the colour's OKLab lightness ``L`` (:func:`weight_at`):
  ``Palette.weight`` (:data:`LAMBDA`, 0.1) up to :data:`LIGHT_FROM`,
  ``Palette.light_weight`` (:data:`LIGHT_WEIGHT`, 0.6, for xterm's 256 colours;
  :data:`LIGHT_WEIGHT_16`, 0.3, for its 16) from :data:`LIGHT_TO` on, linear
  between. Where the palette has no dark colour of the hue (xterm's cube: every
  colour but the greys has a channel of 95 or more) only a light dither keeps a dark
  colour off the greys. In the light a pattern is seen as its dots: at 0.1 copper
  ``#73481d`` was olive 58 with one pixel in four of magenta 125 (a mean 0.006 from
  it), at 0.6 it is 94 (``#875f00``) and the grey 239 (0.046; each dot within 0.084
  of it).
- **The dark.** A dark brown such as ``#1f1308``, whose nearest xterm colour
  is the grey 233 (``#121212``, the colour of many terminals' background), would
  vanish into the background. A palette's *floor* (``Palette.floor``,
  :data:`FLOOR_256`) marks its darkest entries (xterm's 16, 232 and 233) as the
  band a colour lighter than its *lift* (:data:`LIFT_256`) is not drawn in: the
  brown is 234 (``#1c1c1c``), one calm colour, the model's shape. (It had been
  233 with one pixel in six of 52, ``#5f0000``: a lattice of red dots over the
  model's whole dark side.)
- **The hue.** A palette's ``hue_turn`` (xterm 256: :data:`HUE_TURN_256`, 30 degrees)
  keeps out of a colour's pairs any entry of some chroma further off its hue: a few dots
  of green had made a brown's mix lighter and greener.
- **The ratio** is the projection of the pixel's own sRGB bytes on the
  segment from A's to B's bytes: the dither mixes in the space the frame's
  values are in (the 8-bit codes the terminal shows, averaged as the fidelity
  benchmark and chafa average them), in exact integer arithmetic.
- **Speed.** The pair depends on the colour only, and nearby colours share
  one: it is computed for the colour's node on a grid of :data:`NODE_LEVELS`
  levels per channel, even in OKLab lightness (64000 nodes, whose OKLab values
  and Jacobians :class:`NodeTables` computes when a frame first meets them)
  the first time a node is met, and cached with the palette; the ratio is
  still each pixel's own. A frame touches a few hundred to a few thousand nodes.

``dither=False`` gives each pixel the nearest in OKLab to its own colour of
three: a palette colour near its node's colour (the nearest, or the second nearest
when the nearest is A or B), A and B (the pixel's OKLab taken from its node's to
first order). So does the dither where a node draws A alone (no pair won). A pixel
whose bytes are one of the three is that colour: a palette colour is itself (but an
entry of the floor's band lighter than the lift, xterm's 233, which is drawn as 234).
"""

from __future__ import annotations

from dataclasses import field
from functools import lru_cache

import numpy as np

from termshade import kernels
from termshade.classcache import dataclass
from termshade.jit import njit

from .color import CUBE_LEVELS, GREY_LEVELS
from .color import XTERM16 as XTERM16_RGB

M1 = np.array(
    [
        [0.4122214708, 0.5363325363, 0.0514459929],
        [0.2119034982, 0.6806995451, 0.1073969566],
        [0.0883024619, 0.2817188376, 0.6299787005],
    ]
)
"""Linear sRGB to LMS (Ottosson)."""

M2 = np.array(
    [
        [0.2104542553, 0.7936177850, -0.0040720468],
        [1.9779984951, -2.4285922050, 0.4505937099],
        [0.0259040371, 0.7827717662, -0.8086757660],
    ]
)
"""Cube-rooted LMS to OKLab (Ottosson)."""


def _times(x: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``x @ m.T`` for x (..., 3) and m (3, 3), written out: each row's sums in a fixed
    order, whatever the number of rows (a matrix product may round a row differently
    in a larger batch, and the node tables are filled in batches of any size)."""
    return x[..., 0:1] * m[:, 0] + x[..., 1:2] * m[:, 1] + x[..., 2:3] * m[:, 2]


def srgb_to_linear(v: np.ndarray) -> np.ndarray:
    """The sRGB transfer function undone: ``v / 12.92`` up to 0.04045, else
    ``((v + 0.055) / 1.055) ** 2.4``, of values in [0, 1].

    Parameters
    ----------
    v : ndarray, any shape, float

    Returns
    -------
    ndarray, same shape, float64
    """
    v = np.asarray(v, np.float64)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


_LINEAR = srgb_to_linear(np.arange(256) / 255.0)  # (256,) float64


def oklab(rgb8: np.ndarray) -> np.ndarray:
    """OKLab of sRGB bytes.

    Parameters
    ----------
    rgb8 : ndarray, shape (..., 3), integer 0..255

    Returns
    -------
    ndarray, shape (..., 3), float32
        L (0 black .. 1 white), a (green - red), b (blue - yellow).
    """
    rgb = np.asarray(rgb8)
    if rgb.shape[-1:] != (3,):
        raise ValueError(f"expected an (..., 3) array of bytes, got shape {rgb.shape}")
    lin = _LINEAR[np.clip(rgb, 0, 255).astype(np.intp)]  # (..., 3)
    lms = np.cbrt(_times(lin, M1))
    return _times(lms, M2).astype(np.float32)


NODE_LEVELS = 40
"""Grid nodes per channel of the pair cache (see the module docstring)."""


def _node_levels() -> tuple[np.ndarray, np.ndarray]:
    """Level of each byte value, ``round(39 L)`` with ``L = cbrt(linear(v))`` the OKLab
    lightness of the grey ``(v, v, v)`` (so levels are even in lightness, dense near
    black, where a step of one code is seen most), and the byte of each level (the
    mean of the bytes in it; of a level no byte falls in, the byte nearest to it).

    Returns
    -------
    (ndarray (256,) int32, ndarray (NODE_LEVELS,) float64)
    """
    light = np.cbrt(_LINEAR)
    level = np.round((NODE_LEVELS - 1) * light).astype(np.int32)
    values = np.empty(NODE_LEVELS)
    for i in range(NODE_LEVELS):
        inside = np.flatnonzero(level == i)
        if inside.size:
            values[i] = np.round(inside.mean())
        else:
            values[i] = np.argmin(np.abs(light - i / (NODE_LEVELS - 1)))
    return level, values


_NODE_OF_BYTE, _NODE_VALUES = _node_levels()


def _node_rgb() -> np.ndarray:
    levels = _NODE_VALUES
    grid = np.stack(np.meshgrid(levels, levels, levels, indexing="ij"), axis=-1)
    return grid.reshape(-1, 3)


def oklab_float(rgb: np.ndarray) -> np.ndarray:
    """:func:`oklab` of fractional sRGB codes (..., 3), 0..255, in float64."""
    lin = srgb_to_linear(np.asarray(rgb, np.float64) / 255.0)
    return _times(np.cbrt(_times(lin, M1)), M2)


def _node_lab_jac(rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """OKLab and its Jacobian at nodes' bytes.

    Parameters
    ----------
    rgb : ndarray, shape (M, 3), float64
        The nodes' bytes.

    Returns
    -------
    lab : ndarray, shape (M, 3), float64
        The float32 values of :func:`oklab`.
    jac : ndarray, shape (M, 3, 3), float64
        ``d lab_i / d rgb_k`` (central differences of 2 codes, one-sided at 0 and 255).
    """
    lab = oklab(rgb.astype(np.int32)).astype(np.float64)
    jac = np.empty((rgb.shape[0], 3, 3))
    for k in range(3):
        step = np.zeros(3)
        step[k] = 2.0
        hi = np.minimum(rgb + step, 255.0)
        lo = np.maximum(rgb - step, 0.0)
        jac[:, :, k] = (oklab_float(hi) - oklab_float(lo)) / (hi[:, k] - lo[:, k])[:, None]
    return lab, jac


class NodeTables:
    """The grid nodes' bytes, OKLab and Jacobians, filled in as frames meet them.

    Node ``(i * 40 + j) * 40 + k`` is the bytes of levels ``(i, j, k)``
    (:data:`NODE_LEVELS` per channel, even in lightness). A frame meets a few
    thousand of the 64000 nodes, so the rows are computed when first needed
    (:meth:`fill`) and not all at start-up (about 80 ms, before the first frame).
    A row is written before it is marked known, so a second thread sees either
    nothing or the whole row.

    Attributes
    ----------
    rgb : ndarray, shape (64000, 3), float64
        The node's bytes.
    lab : ndarray, shape (64000, 3), float64
        Their OKLab (the float32 values of :func:`oklab`); zero until filled.
    jac : ndarray, shape (64000, 3, 3), float64
        ``d lab_i / d rgb_k`` there (central differences of 2 codes, one-sided at
        0 and 255): how an error of the mix in bytes is seen in OKLab.
    known : ndarray, shape (64000,), bool
        The rows filled so far.
    """

    def __init__(self) -> None:
        self.rgb = _node_rgb()
        n = self.rgb.shape[0]
        self.lab = np.zeros((n, 3))
        self.jac = np.zeros((n, 3, 3))
        self.known = np.zeros(n, bool)

    def fill(self, nodes: np.ndarray) -> None:
        """Compute the rows of ``nodes`` (any shape, int) not known yet."""
        nodes = np.asarray(nodes).ravel()
        todo = nodes[~self.known[nodes]]
        if todo.size == 0:
            return
        todo = np.flatnonzero(np.bincount(todo, minlength=self.known.size))  # sorted, unique
        self.lab[todo], self.jac[todo] = _node_lab_jac(self.rgb[todo])
        self.known[todo] = True

    def tables(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rgb, lab, jac), as the kernels take them."""
        return self.rgb, self.lab, self.jac


@lru_cache(maxsize=1)
def _nodes() -> NodeTables:
    return NodeTables()


def node_of(rgb8: np.ndarray) -> np.ndarray:
    """The grid node of each pixel.

    Parameters
    ----------
    rgb8 : ndarray, shape (..., 3), uint8

    Returns
    -------
    ndarray, shape (...), int64
    """
    lv = _NODE_OF_BYTE.astype(np.int64)
    c = np.asarray(rgb8)
    return (lv[c[..., 0]] * NODE_LEVELS + lv[c[..., 1]]) * NODE_LEVELS + lv[c[..., 2]]


def node_tables() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every row of the grid nodes' tables (see :class:`NodeTables`).

    Returns
    -------
    rgb : ndarray, shape (64000, 3), float64
    lab : ndarray, shape (64000, 3), float64
    jac : ndarray, shape (64000, 3, 3), float64
    """
    nodes = _nodes()
    nodes.fill(np.arange(nodes.rgb.shape[0]))
    return nodes.tables()


def bayer(n: int) -> np.ndarray:
    """The ``n`` x ``n`` Bayer index matrix (n a power of two): ``0 .. n*n - 1``,
    ``B_2n = [[4 B_n, 4 B_n + 2], [4 B_n + 3, 4 B_n + 1]]``.

    Returns
    -------
    ndarray, shape (n, n), int32
    """
    m = np.zeros((1, 1), np.int32)
    while m.shape[0] < n:
        m = np.block([[4 * m, 4 * m + 2], [4 * m + 3, 4 * m + 1]])
    return m.astype(np.int32)


BAYER = bayer(8)
"""The dither's threshold ranks k; the threshold is ``(k + 1/2) / 64`` at screen pixel
``(y % 8, x % 8)``."""

WITHIN = {
    (1, 1): (0,),
    (1, 2): (0, 1),
    (2, 2): (0, 2, 3, 1),
    (2, 3): (0, 3, 4, 1, 2, 5),
    (2, 4): (0, 4, 6, 2, 1, 5, 7, 3),
}
"""The order in which a cell's sub-pixels (row by row) turn to B as its ratio grows,
by cell size (across, down): spread out, so that any first few are apart."""


@lru_cache(maxsize=16)
def cell_ranks(across: int, down: int, single: bool = False) -> tuple[np.ndarray, int]:
    """Threshold ranks that dither cells of ``across`` x ``down`` sub-pixels as wholes.

    The cell at (row, col) has ``k = BAYER[row % 8, col % 8]``; its sub-pixel of
    :data:`WITHIN` order ``j`` gets rank ``64 j + k`` of ``64 n``: so a cell whose
    pixels all have the ratio ``t`` draws ``floor(n t + 1 - (k + 1/2) / 64)`` of them
    in B, the nearest counts to ``n t`` in the proportions that average to it, and the
    cell's own mean is as near the colour as ``n`` pixels allow. In a checkerboard of
    2 x 2-cell blocks (``(row // 2 + col // 2)`` odd) the order is reversed, ``j`` being
    ``n - 1 - WITHIN``: low ratios' B pixels then alternate between a cell's first and
    last places instead of lining up on its first row. ``single``: every
    sub-pixel the cell's rank ``k`` (of 64), the whole cell A or B (one colour per cell).

    Returns
    -------
    ranks : ndarray, shape (8 * down, 8 * across), int32
    scale : int
        The number of ranks (64 n, or 64 with ``single``).
    """
    n = across * down
    order = WITHIN.get((across, down), tuple(range(n)))
    y, x = np.mgrid[0 : 8 * down, 0 : 8 * across]
    k = BAYER[y // down, x // across]
    if single:
        return k.astype(np.int32), 64
    # a checkerboard of 2x2-cell blocks (the Bayer matrix's second level) turns its
    # sub-pixels in the reverse order, n - 1 - j: the cells of a low ratio (the
    # first level's, one in four) then put their B pixels at alternating places
    # instead of all on their top rows
    rank = np.asarray(order)[(y % down) * across + x % across]
    flip = ((y // down // 2) + (x // across // 2)) % 2 == 1
    j = np.where(flip, n - 1 - rank, rank)
    return (64 * j + k).astype(np.int32), 64 * n


A_CANDIDATES = 3
"""How many of the colour's nearest palette colours are tried as A."""
B_CANDIDATES = 32
"""How many of the colour's nearest palette colours are tried as B."""
LAMBDA = 0.1
"""Default weight of the dither's variance against the error of the mix (see the
module docstring): 0 takes the pair whose mix is nearest whatever its spread (in
256 colours, black with one pixel in seven of orange for ``#1f1308``), 1 hardly ever
dithers. Measured on the teapot with the painting of ``benchmarks/fidelity.py`` (the
table is in docs/decisions.md): in 16 colours 0.05 to 0.2 give the least OKLab error
of the cells' colours and 0.3 up to twice that; in 256 colours with sextants 0.1 gives
the least, 0.3 and more 3-13 % more. Half blocks measure better at 0.3 (a cell of two
pixels cannot average a wide dither), but from 0.15 on ``#1f1308`` becomes the greys
233 and 234, i.e. the background of many terminals, and the dark side of the model
vanishes: 0.1 for every set, in the dark (see :data:`LIGHT_WEIGHT` for the light)."""
LIGHT_WEIGHT = 0.6
""":data:`XTERM256`'s weight in the light (:func:`weight_at`): measured with
``benchmarks/bench_fidelity.py --palette`` (notes in benchmarks/notes/palette.md), the
ramp from 0.1 to 0.6 lowers RMSE at the lit moments by 0.75-2 (teapot and bunny, 80x24
and 160x48) and half blocks' OKLab error of the cells in every row; sextants' moves from
2.9-3.8 to 3.2-3.6 (x 100; the teapot's up, the bunny's down), still below chafa's.
0.3 and 0.45 measured between 0.1 and 0.6; 0.8 worse than 0.6 in both. Looked at: the
copper has no magenta, olive or blue-grey dots."""
LIGHT_WEIGHT_16 = 0.3
""":data:`XTERM16`'s weight in the light. Its colours lie far apart, so a high weight
draws a lit copper in grey 8 alone (at 0.6 a band across the teapot) and a low one in
green and red stripes (0.1); 0.3 draws red with yellow or grey. Teapot, 80x24, time 0:
RMSE 51.2 at 0.1, 45.7 at 0.3, 44.9 at 0.6 (half blocks; chafa's best 50.4), the
cells' OKLab error 7.2, 8.0, 9.0 (x 100, sextants; chafa's best 19.6)."""
LIGHT_FROM = 0.3
"""OKLab lightness up to which the weight is ``Palette.weight`` (``#1f1308``: 0.20)."""
LIGHT_TO = 0.45
"""OKLab lightness from which the weight is ``Palette.light_weight`` (``#73481d``: 0.44).
Measured (teapot and bunny, 80x24, lit moments): a ramp over 0.25-0.4 gives 0.3-0.6
less RMSE, but draws the browns between (``#503214``, L 0.35) in grey alone, where
0.3-0.45 drew them in grey with dark red 88, 0.049 from them against 0.062, in a warm hue.
(Since :data:`HUE_TURN_256` they are grey 237 alone in 256 colours either way: the ramp
could be measured again.)"""


def weight_at(lightness: np.ndarray | float, weight: float, light_weight: float) -> np.ndarray:
    """The dither's weight at a colour of OKLab ``lightness``: ``weight`` up to
    :data:`LIGHT_FROM`, ``light_weight`` from :data:`LIGHT_TO`, linear between,
    ``weight + (light_weight - weight) * s`` with ``s = (L - 0.3) / 0.15`` clipped to
    [0, 1] (the compiled kernel computes it the same way, operation for operation).

    Parameters
    ----------
    lightness : float or ndarray, any shape
    weight, light_weight : float

    Returns
    -------
    ndarray, same shape, float64
    """
    s = np.clip((np.asarray(lightness, np.float64) - LIGHT_FROM) / (LIGHT_TO - LIGHT_FROM), 0, 1)
    return weight + (light_weight - weight) * s


@dataclass(frozen=True, eq=False)
class Palette:
    """Colours a quantised image may use.

    Attributes
    ----------
    rgb : ndarray, shape (N, 3), uint8
        sRGB bytes, 1 <= N <= 256 (read-only).
    lab : ndarray, shape (N, 3), float32
        :func:`oklab` of ``rgb`` (read-only).
    name : str
    weight : float
        The dither's weight in the dark (:data:`LAMBDA` unless given), in [0, 1].
    light_weight : float
        Its weight in the light (:func:`weight_at`; ``weight`` unless given: one weight
        at every lightness), in [0, 1].
    floor : float
        OKLab lightness in [0, 1]: the entries darker than it (the *band*) draw only
        colours at most ``lift`` light (:data:`FLOOR_256`); 0: every entry draws every
        colour.
    lift : float
        The lightness above which a colour takes no entry of the band, at most ``floor``
        (``floor`` unless given).
    hue_turn : float
        In [-1, 1]: the cosine of the largest angle between the hue of a colour and of
        an entry of a pair drawn for it, both of some chroma (:func:`_off_hue`;
        :data:`HUE_TURN_256`); -1: any.
    """

    rgb: np.ndarray
    lab: np.ndarray
    name: str = ""
    weight: float | None = None
    light_weight: float | None = None
    floor: float = 0.0
    lift: float | None = None
    hue_turn: float = -1.0
    _pairs: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        rgb = np.array(self.rgb, dtype=np.uint8)
        lab = np.array(self.lab, dtype=np.float32)
        if rgb.ndim != 2 or rgb.shape[1] != 3 or not 1 <= rgb.shape[0] <= 256:
            raise ValueError(f"a palette is (N, 3) bytes with 1 <= N <= 256, got {rgb.shape}")
        if lab.shape != rgb.shape:
            raise ValueError(f"Palette.lab has shape {lab.shape}, expected {rgb.shape}")
        weight = LAMBDA if self.weight is None else float(self.weight)
        if not 0.0 <= weight <= 1.0:
            raise ValueError(f"a palette's dither weight is in [0, 1], got {self.weight!r}")
        object.__setattr__(self, "weight", weight)
        light = weight if self.light_weight is None else float(self.light_weight)
        if not 0.0 <= light <= 1.0:
            raise ValueError(f"a palette's light weight is in [0, 1], got {self.light_weight!r}")
        object.__setattr__(self, "light_weight", light)
        if not 0.0 <= float(self.floor) <= 1.0:
            raise ValueError(
                f"a palette's floor is an OKLab lightness in [0, 1], got {self.floor!r}"
            )
        if float(self.floor) > float(lab[:, 0].max()):
            raise ValueError("a palette's floor must not be above its lightest entry")
        object.__setattr__(self, "floor", float(self.floor))
        lift = self.floor if self.lift is None else float(self.lift)
        if not 0.0 <= lift <= self.floor:
            raise ValueError(f"a palette's lift is in [0, floor], got {self.lift!r}")
        object.__setattr__(self, "lift", lift)
        if not -1.0 <= float(self.hue_turn) <= 1.0:
            raise ValueError(f"a palette's hue_turn is a cosine, in [-1, 1], got {self.hue_turn!r}")
        object.__setattr__(self, "hue_turn", float(self.hue_turn))
        rgb.flags.writeable = False
        lab.flags.writeable = False
        object.__setattr__(self, "rgb", rgb)
        object.__setattr__(self, "lab", lab)
        # each grid node's nearest entry and pair, (nearest << 16 | A << 8 | B) + 1;
        # 0: not computed yet
        object.__setattr__(self, "_pairs", np.zeros(NODE_LEVELS**3, np.int32))

    @classmethod
    def from_rgb(
        cls,
        rgb: np.ndarray,
        name: str = "",
        weight: float | None = None,
        light_weight: float | None = None,
        floor: float = 0.0,
        lift: float | None = None,
        hue_turn: float = -1.0,
    ) -> Palette:
        """A palette of sRGB bytes ``rgb`` (N, 3), its OKLab values computed."""
        rgb = np.asarray(rgb)
        if rgb.ndim != 2 or rgb.shape[-1] != 3:
            raise ValueError(f"a palette is (N, 3) bytes, got shape {rgb.shape}")
        if rgb.size and (rgb.min() < 0 or rgb.max() > 255):
            raise ValueError("palette values must be bytes, 0..255")
        return cls(
            rgb.astype(np.uint8), oklab(rgb), name, weight, light_weight, floor, lift, hue_turn
        )

    def __len__(self) -> int:
        return int(self.rgb.shape[0])

    @property
    def pairs_key(self) -> str:
        """A name for this palette's pair cache kept between runs (its name, size,
        weights and a checksum of its colours)."""
        import zlib

        crc = zlib.crc32(self.rgb.tobytes())
        weights = f"{self.weight:.6g}-{self.light_weight:.6g}-{self.floor:.6g}-{self.lift:.6g}"
        weights += f"-{self.hue_turn:.6g}"
        return f"pairs-{self.name or 'palette'}-{len(self)}-{weights}-{crc:08x}"

    def pairs(self) -> np.ndarray:
        """A copy of the pair cache (:data:`NODE_LEVELS` ** 3,) int32, 0 where a node's
        pair is not computed yet."""
        return self._pairs.copy()

    def add_pairs(self, pairs: np.ndarray) -> int:
        """Take the computed entries of ``pairs`` (from :meth:`pairs`, perhaps of another
        process) where this cache has none; returns how many were taken.

        Raises
        ------
        ValueError
            When ``pairs`` is not such a cache for a palette of this size: each
            entry is 0 or ``1 + (n << 16 | a << 8 | b)`` with n, a, b entries of it.
        """
        pairs = np.asarray(pairs)
        if pairs.shape != self._pairs.shape or pairs.dtype != np.int32:
            raise ValueError(f"a pair cache is ({self._pairs.size},) int32")
        code = pairs.astype(np.int64) - 1
        bad = (pairs != 0) & (
            (code < 0)
            | (code >= 1 << 24)
            | ((code >> 16 & 255) >= len(self))
            | ((code >> 8 & 255) >= len(self))
            | ((code & 255) >= len(self))
        )
        if bad.any():
            raise ValueError("a pair cache names colours the palette does not have")
        take = (self._pairs == 0) & (pairs != 0)
        self._pairs[take] = pairs[take]
        return int(np.count_nonzero(take))

    def distances(self) -> np.ndarray:
        """Squared OKLab distance of every pair of entries, computed once.

        Returns
        -------
        ndarray, shape (N, N), float64 (read-only)
        """
        cached = self.__dict__.get("_distances")
        if cached is None:
            lab = self.lab.astype(np.float64)
            d = lab[:, None, :] - lab[None, :, :]
            cached = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] + d[..., 2] * d[..., 2]
            cached.flags.writeable = False
            object.__setattr__(self, "_distances", cached)
        return cached


def _xterm256_rgb() -> np.ndarray:
    """The cube (levels :data:`~.color.CUBE_LEVELS`, red slowest) and the greys of
    :data:`~.color.GREY_LEVELS`, (240, 3) uint8: terminal colours 16..255."""
    r, g, b = np.meshgrid(CUBE_LEVELS, CUBE_LEVELS, CUBE_LEVELS, indexing="ij")
    cube = np.stack([r.ravel(), g.ravel(), b.ravel()], axis=1)
    greys = np.repeat(GREY_LEVELS[:, None], 3, axis=1)
    return np.concatenate([cube, greys]).astype(np.uint8)


FLOOR_256 = 0.185
""":data:`XTERM256`'s floor (``Palette.floor``): an OKLab lightness between its grey 233
(``#121212``, L 0.182) and 234 (``#1c1c1c``, 0.226). Colours 16 (black), 232 and 233,
the *band* below it, are the background of dark terminals: a colour lighter than
:data:`LIFT_256` is not drawn in them, so a model's dark side never merges with the
background. Before, the teapot's ambient ``#1f1308`` (L 0.20, its nearest entry 233)
was 233 with a lattice of dark red 52 dots, which both new-user trials named first; now
it is 234 (0.039 from it in OKLab): the palette has no dark brown, and a calm grey
reads as the model's shape. Measured (bench_fidelity --palette, teapot 80x24, half
blocks, moments 0/2/4/6): RMSE 21.3/15.3/14.5/19.9 -> 21.1/12.7/11.4/19.6, the cells'
OKLab error (x 100) 4.34/4.35/4.34/4.51 -> 4.25/3.92/3.87/4.41; sextants' RMSE falls
as much (19.9/14.3/13.5/18.7 -> 19.7/11.4/10.3/18.3), their OKLab error rises at the
lit moments (2.56 -> 3.63 at 2 s, chafa's best 3.05): six sub-pixels average the dots
to the brown, the grey stays 0.039 from it. A higher weight in the dark (0.3) then
measured a little better still, but drew the browns between (``#503214``) in grey
alone: not taken (since :data:`HUE_TURN_256` they are grey alone anyway: worth
measuring again)."""

LIFT_256 = 0.14
""":data:`XTERM256`'s lift (``Palette.lift``): just above grey 232 (L 0.134). Tux's
feet in the dark (``#1f0800``, L 0.171, nearest 233) are 234 rather than the
background; only near-black colours take 16, 232 or 233."""

HUE_TURN_256 = 0.866
""":data:`XTERM256`'s ``hue_turn``: cos 30 degrees. A pair whose entry (of chroma 0.02 or
more) lies more than 30 degrees off the hue of the colour (as chromatic) is not drawn.
The teapot's brown ``#2a1e0c`` (hue 76 degrees) had been grey 234 with one pixel in 32 of
green 22 (``#005f00``, hue 142): its lightness nearer, its hue away, seen as a green
speck (a new-user trial); the browns at the shadow's edge (``#503214``, hue 63; its grid
node's 60) were grey 237 with dots of dark red 88 (hue 29), the trial's "red speckle":
they are grey now (the rule is judged at the node, so browns whose node lies below
about 59 degrees keep some dots of 88 or 52), and the lit copper stays 94 (hue 80) with
grey 239. bench_fidelity --palette (teapot and
bunny, 80x24 and 160x48, 4 moments), against no rule: RMSE lower in 31 of 32 values of
256 colours (by up to 0.44; one 0.02 higher), half blocks' cell error at or below in
every row, sextants' within 0.06 of before. 16 colours have a wider one,
:data:`HUE_TURN_16`."""

HUE_TURN_16 = 0.5
""":data:`XTERM16`'s ``hue_turn``: cos 60 degrees. Its few colours lie far apart in hue
(a dark brown is black with dots of red 1, 34 degrees off, which the rule keeps), but
without any rule the lit copper took dots of green 2 and cyan 6 (a new-user trial: about
a hundred green cells on the orange teapot). bench_fidelity --palette at 16 colours
(teapot, bunny, Tux; 80x24 and 160x48; 4 moments; half blocks and sextants), against no
rule: no green or cyan cells; RMSE lower in 46 of 48 values (by up to 1.2; two 0.02
higher), the cells' OKLab error lower in 33, higher in 12 (sextants at the lit moments,
by up to 0.27, e.g. teapot 80x24 8.00 -> 8.12; chafa's best there 19.7). At 30 degrees
RMSE fell further but the lit moments' error rose by up to 2.1; at 90 degrees the green
stayed."""

XTERM256 = Palette.from_rgb(
    _xterm256_rgb(),
    "xterm256",
    light_weight=LIGHT_WEIGHT,
    floor=FLOOR_256,
    lift=LIFT_256,
    hue_turn=HUE_TURN_256,
)
"""xterm colours 16..255 (entry i is colour 16 + i): the 6x6x6 cube of levels
0, 95, 135, 175, 215, 255 and the greys 8, 18, .., 238."""

XTERM16 = Palette.from_rgb(
    XTERM16_RGB, "xterm16", light_weight=LIGHT_WEIGHT_16, hue_turn=HUE_TURN_16
)
"""xterm's default colours 0..15 (entry i is colour i)."""

FIRST_CODE = {"xterm256": 16, "xterm16": 0}
"""Terminal colour number of entry 0 of the xterm palettes."""


def for_depth(depth: int) -> Palette | None:
    """The palette terminal cells of colour ``depth`` are drawn in: :data:`XTERM256`
    for 256, :data:`XTERM16` for 16, None (any colour, or none) otherwise."""
    return {256: XTERM256, 16: XTERM16}.get(int(depth))


@njit(cache=True, inline="always")
def _oklab_of(r, g, b):
    """:func:`oklab_float` of one colour of fractional bytes, written out (the plain
    twin computes it operation for operation): ``(L, a, b)``."""
    r = r / 255.0
    g = g / 255.0
    b = b / 255.0
    r = r / 12.92 if r <= 0.04045 else ((r + 0.055) / 1.055) ** 2.4
    g = g / 12.92 if g <= 0.04045 else ((g + 0.055) / 1.055) ** 2.4
    b = b / 12.92 if b <= 0.04045 else ((b + 0.055) / 1.055) ** 2.4
    lms0 = np.cbrt(M1[0, 0] * r + M1[0, 1] * g + M1[0, 2] * b)
    lms1 = np.cbrt(M1[1, 0] * r + M1[1, 1] * g + M1[1, 2] * b)
    lms2 = np.cbrt(M1[2, 0] * r + M1[2, 1] * g + M1[2, 2] * b)
    return (
        M2[0, 0] * lms0 + M2[0, 1] * lms1 + M2[0, 2] * lms2,
        M2[1, 0] * lms0 + M2[1, 1] * lms1 + M2[1, 2] * lms2,
        M2[2, 0] * lms0 + M2[2, 1] * lms1 + M2[2, 2] * lms2,
    )


HUE_FROM = 0.02
"""OKLab chroma (distance from grey in a, b) from which a colour, and an entry of a pair
drawn for it, have a hue that ``Palette.hue_turn`` compares."""


@njit(cache=True, inline="always")
def _off_hue(e1, e2, q1, q2, turn):
    """Whether an entry of OKLab ``(a, b) = (e1, e2)`` is off the hue of a colour ``(q1,
    q2)``: both at least :data:`HUE_FROM` from grey and the angle between their hues more
    than ``arccos(turn)`` (the plain twin computes it alike)."""
    if turn <= -1.0:  # no rule
        return False
    ee = e1 * e1 + e2 * e2
    qq = q1 * q1 + q2 * q2
    if ee < HUE_FROM * HUE_FROM or qq < HUE_FROM * HUE_FROM:
        return False
    return e1 * q1 + e2 * q2 < turn * np.sqrt(ee * qq)


@njit(cache=True)
def _node_pair(
    c0, c1, c2, q0, q1, q2, jac, pal_rgb, lab, n_a, n_b, lam, floor, lift, turn, near, dist
):
    """The code ``(near << 16 | A << 8 | B) + 1`` of the node of bytes ``c``, OKLab ``q`` and
    Jacobian ``jac`` (3, 3) (see the module docstring); ``near`` is the nearest entry, or
    the second nearest when the nearest is A or B (so a pixel can take either). A node
    lighter than ``lift`` takes no entry darker than ``floor`` (``Palette.floor``), and no
    pair with an entry off its hue (:func:`_off_hue` with ``turn``, ``Palette.hue_turn``).

    ``near`` (>= n_b,) int64 and ``dist`` (>= n_b,) float64 are scratch: the
    ``n_b`` nearest entries in OKLab, nearest first (equal distances in index order).
    """
    n = lab.shape[0]
    m = 0
    lifted = q0 > lift
    for j in range(n):
        if lifted and lab[j, 0] < floor:
            continue
        d0 = lab[j, 0] - q0
        d1 = lab[j, 1] - q1
        d2 = lab[j, 2] - q2
        d = d0 * d0 + d1 * d1 + d2 * d2
        if m == n_b and d >= dist[m - 1]:
            continue
        pos = m if m < n_b else n_b - 1
        while pos > 0 and dist[pos - 1] > d:
            near[pos] = near[pos - 1]
            dist[pos] = dist[pos - 1]
            pos -= 1
        near[pos] = j
        dist[pos] = d
        if m < n_b:
            m += 1
    best_a = near[0]
    best_b = near[0]
    best = np.inf
    for ia in range(min(n_a, m)):
        a = near[ia]
        w0 = pal_rgb[a, 0] - c0  # A - c, bytes
        w1 = pal_rgb[a, 1] - c1
        w2 = pal_rgb[a, 2] - c2
        cost = dist[ia]  # A alone: its own OKLab distance
        if cost < best:
            best = cost
            best_a = a
            best_b = a
        if _off_hue(lab[a, 1], lab[a, 2], q1, q2, turn):
            continue  # A alone only
        for ib in range(m):
            b = near[ib]
            if b == a:
                continue
            e0 = pal_rgb[b, 0] - pal_rgb[a, 0]
            e1 = pal_rgb[b, 1] - pal_rgb[a, 1]
            e2 = pal_rgb[b, 2] - pal_rgb[a, 2]
            den = e0 * e0 + e1 * e1 + e2 * e2
            num = -(w0 * e0 + w1 * e1 + w2 * e2)
            if not (den > 0.0 and num > 0.0):
                continue
            if _off_hue(lab[b, 1], lab[b, 2], q1, q2, turn):
                continue
            t = min(num / den, 1.0)
            x0 = w0 + t * e0  # the mix - c, bytes
            x1 = w1 + t * e1
            x2 = w2 + t * e2
            r0 = jac[0, 0] * x0 + jac[0, 1] * x1 + jac[0, 2] * x2
            r1 = jac[1, 0] * x0 + jac[1, 1] * x1 + jac[1, 2] * x2
            r2 = jac[2, 0] * x0 + jac[2, 1] * x1 + jac[2, 2] * x2
            f0 = lab[b, 0] - lab[a, 0]
            f1 = lab[b, 1] - lab[a, 1]
            f2 = lab[b, 2] - lab[a, 2]
            spread = lam * (t * (1.0 - t)) * (f0 * f0 + f1 * f1 + f2 * f2)
            cost = (r0 * r0 + r1 * r1 + r2 * r2) + spread
            if cost < best:  # measured again with the mix's own OKLab
                m0, m1, m2 = _oklab_of(
                    pal_rgb[a, 0] + t * e0, pal_rgb[a, 1] + t * e1, pal_rgb[a, 2] + t * e2
                )
                d0 = m0 - q0
                d1 = m1 - q1
                d2 = m2 - q2
                cost = (d0 * d0 + d1 * d1 + d2 * d2) + spread
                if cost < best:
                    best = cost
                    best_a = a
                    best_b = b
    first = near[0]
    if m > 1 and (best_a == first or best_b == first):
        first = near[1]
    return (first << 16 | best_a << 8 | best_b) + 1


@njit(cache=True, inline="always")
def _nearest_of(code, r, g, b, lab, c, q, jac):
    """Of the node's near entry, A and B (``code`` - 1), the one nearest in OKLab to
    the bytes ``(r, g, b)``, whose OKLab is taken as ``q + jac (rgb - c)`` from the
    node's bytes ``c``, OKLab ``q`` and Jacobian ``jac`` (the first of equals)."""
    w0 = r - c[0]
    w1 = g - c[1]
    w2 = b - c[2]
    p0 = q[0] + (jac[0, 0] * w0 + jac[0, 1] * w1 + jac[0, 2] * w2)
    p1 = q[1] + (jac[1, 0] * w0 + jac[1, 1] * w1 + jac[1, 2] * w2)
    p2 = q[2] + (jac[2, 0] * w0 + jac[2, 1] * w1 + jac[2, 2] * w2)
    best = -1
    best_d = 0.0
    for shift in (16, 8, 0):
        j = (code >> shift) & 255
        d0 = lab[j, 0] - p0
        d1 = lab[j, 1] - p1
        d2 = lab[j, 2] - p2
        d = d0 * d0 + d1 * d1 + d2 * d2
        if best < 0 or d < best_d:
            best = j
            best_d = d
    return best


@njit(cache=True, inline="always")
def _exact_of(code, r, g, b, pal_rgb):
    """Of the node's near entry, A and B (``code`` - 1), the first whose bytes are
    ``(r, g, b)``; -1 if none is."""
    for shift in (16, 8, 0):
        j = (code >> shift) & 255
        if r == pal_rgb[j, 0] and g == pal_rgb[j, 1] and b == pal_rgb[j, 2]:
            return j
    return -1


@njit(cache=True)
def _quantize_kernel(
    rgb,
    pal_rgb,
    lab,
    node_rgb,
    node_lab,
    node_jac,
    node_of_byte,
    levels,
    pairs,
    ranks,
    scale,
    oy,
    ox,
    dither,
    n_a,
    n_b,
    lam,
    out,
    lam_light,
    l_from,
    l_to,
    floor,
    lift,
    turn,
):
    """Fill ``out`` (H, W) with the palette index of each pixel of ``rgb`` (H, W, 3) uint8.

    ``pal_rgb`` (N, 3) float64 bytes, ``lab`` (N, 3) float64, the node tables of
    :func:`node_tables`, ``node_of_byte`` (256,) int32 of ``levels`` levels, ``pairs``
    (levels**3,) int32
    (the palette's cache, filled here), ``ranks`` (RH, RW) int32 threshold ranks
    ``k`` of the screen pixels modulo its shape, ``scale`` their count: B where the
    pixel's ratio exceeds ``(k + 1/2) / scale``. The dither's weight at a node is
    :func:`weight_at` of its lightness (``lam`` up to ``l_from``, ``lam_light`` from
    ``l_to``), ``floor``, ``lift`` and ``turn`` the palette's (``Palette.floor``, ``.hue_turn``).
    """
    h, w = out.shape
    near = np.empty(max(n_b, 1), np.int64)
    dist = np.empty(max(n_b, 1), np.float64)
    for y in range(h):
        for x in range(w):
            r = np.int64(rgb[y, x, 0])
            g = np.int64(rgb[y, x, 1])
            b = np.int64(rgb[y, x, 2])
            node = (node_of_byte[r] * levels + node_of_byte[g]) * levels + node_of_byte[b]
            code = pairs[node]
            if code == 0:
                s = min(max((node_lab[node, 0] - l_from) / (l_to - l_from), 0.0), 1.0)
                code = _node_pair(
                    node_rgb[node, 0],
                    node_rgb[node, 1],
                    node_rgb[node, 2],
                    node_lab[node, 0],
                    node_lab[node, 1],
                    node_lab[node, 2],
                    node_jac[node],
                    pal_rgb,
                    lab,
                    n_a,
                    n_b,
                    lam + (lam_light - lam) * s,
                    floor,
                    lift,
                    turn,
                    near,
                    dist,
                )
                pairs[node] = code
            code -= 1
            j = _exact_of(code, r, g, b, pal_rgb)
            if j >= 0:  # a palette colour is itself
                out[y, x] = j
                continue
            a = (code >> 8) & 255
            bb = code & 255
            if not dither or a == bb:  # A alone: the nearer of it and the other near entry
                out[y, x] = _nearest_of(
                    code, r, g, b, lab, node_rgb[node], node_lab[node], node_jac[node]
                )
                continue
            ar = np.int64(pal_rgb[a, 0])
            ag = np.int64(pal_rgb[a, 1])
            ab = np.int64(pal_rgb[a, 2])
            er = np.int64(pal_rgb[bb, 0]) - ar
            eg = np.int64(pal_rgb[bb, 1]) - ag
            eb = np.int64(pal_rgb[bb, 2]) - ab
            num = (r - ar) * er + (g - ag) * eg + (b - ab) * eb
            den = er * er + eg * eg + eb * eb
            # B where num / den > (k + 1/2) / 64
            k = ranks[(y + oy) % ranks.shape[0], (x + ox) % ranks.shape[1]]
            out[y, x] = bb if 2 * scale * num > (2 * k + 1) * den else a


def quantize(
    rgb8: np.ndarray,
    palette: Palette,
    *,
    dither: bool = True,
    origin: tuple[int, int] = (0, 0),
    cell: tuple[int, int] | None = None,
    single: bool = False,
) -> np.ndarray:
    """Palette indices of an image, matched in OKLab, ordered-dithered in screen space.

    See the module docstring for the rule.

    Parameters
    ----------
    rgb8 : ndarray, shape (H, W, 3), uint8
        sRGB bytes.
    palette : Palette
    dither : bool
        False: each pixel the palette colour nearest in OKLab (among three
        candidates of its grid node, see the module docstring).
    origin : (int, int)
        Screen position (row, column) of pixel (0, 0): the dither's threshold at
        pixel (y, x) is that of screen pixel (y + origin[0], x + origin[1]), so
        an image drawn in parts shows one pattern.
    cell : (across, down), optional
        The pixels are the sub-pixels of terminal cells of this size, cell (0, 0) at
        screen pixel (0, 0): each cell is dithered as a whole (:func:`cell_ranks`),
        so its mean is as near its colour as its pixels allow. None: every pixel on
        its own (the 8x8 Bayer matrix).
    single : bool
        With ``cell``: the whole cell one colour (a cell's ratio against the Bayer
        threshold at cell resolution).

    Returns
    -------
    ndarray, shape (H, W), uint8
        Indices into ``palette``.
    """
    rgb = np.asarray(rgb8)
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"expected an (H, W, 3) image of bytes, got shape {rgb.shape}")
    if rgb.dtype != np.uint8 and rgb.size and (rgb.min() < 0 or rgb.max() > 255):
        raise ValueError("image values must be bytes, 0..255")
    ranks, scale = (BAYER, 64) if cell is None else cell_ranks(int(cell[0]), int(cell[1]), single)
    out = np.empty(rgb.shape[:2], np.uint8)
    rgb = np.ascontiguousarray(rgb, np.uint8)
    nodes = _nodes()
    nodes.fill(node_of(rgb))  # the kernels read the rows of this image's nodes only
    kernels.pick(_quantize_kernel, "palette:quantize_kernel")(
        rgb,
        palette.rgb.astype(np.float64),
        palette.lab.astype(np.float64),
        *nodes.tables(),
        _NODE_OF_BYTE,
        NODE_LEVELS,
        palette._pairs,
        ranks,
        scale,
        int(origin[0]),
        int(origin[1]),
        bool(dither),
        A_CANDIDATES,
        min(B_CANDIDATES, len(palette)),
        float(palette.weight or 0.0),
        out,
        float(palette.light_weight or 0.0),
        LIGHT_FROM,
        LIGHT_TO,
        palette.floor,
        palette.lift,
        palette.hue_turn,
    )
    return out


def mean_delta_e(a_rgb8: np.ndarray, b_rgb8: np.ndarray) -> float:
    """Mean OKLab distance of two colour arrays of the same shape (..., 3) of bytes."""
    d = oklab(a_rgb8).astype(np.float64) - oklab(b_rgb8)
    return float(np.sqrt((d * d).sum(axis=-1)).mean()) if d.size else 0.0
