"""One path from a rendered frame to any output.

A :class:`Target` is data: the destination (a file kind or a terminal), the
glyph set, the colour depth, the size and the overlays. Every front end
(``render``, ``compare``, ``record``, the viewer) goes the same way::

    frame = render_for(scene, target, time)      # pixels sized for the target
    cells = to_cells(frame, target)              # glyphs and colours (cells targets)
    data = present(frame, target)                # bytes of one frame

and streams of frames (a terminal screen, an asciinema cast) encode cells
with :class:`~termshade.output.screen.Screen`. The defaults (glyph set,
colour depth), the 8-bit conversion, the SGR encoding and the check of a
file's format each exist once, here or in the module named.
"""

from __future__ import annotations

import os
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from termshade.classcache import dataclass
from termshade.errors import UsageError
from termshade.lines import terminal_spacing
from termshade.pipeline import LINE_MODES, MAX_PIXELS, MAX_SIDE, Frame, render, renderable
from termshade.scene import Scene

from .cells import RAMP_10, RAMP_70, Cells, snapped, to_rgb8
from .color import TRUECOLOR
from .files import atomic_write, npy_bytes, png_bytes, trimmed
from .kinds import GLYPH_NAMES, PROTOCOLS, REGISTERS

if TYPE_CHECKING:  # the encoders are imported where a target needs them (a PNG: none)
    from .glyphs import GlyphSet

RAMPS = {"short": RAMP_10, "long": RAMP_70}
"""The character ramps of ``--ramp``, dark to light."""

CELL_KINDS = ("lines", "ans", "txt", "screen", "cast")
"""Destinations drawn in terminal cells."""
PIXEL_KINDS = ("png", "npy", "gif")
"""Destinations drawn in pixels."""
PROTOCOL_KINDS = PROTOCOLS
"""Destinations drawn in pixels by a terminal's graphics protocol
(:mod:`termshade.output.pixels`): ``width`` x ``height`` pixels shown over
``cols`` x ``rows`` cells (0 x 0: at the image's own size)."""

SAMPLES = 1
"""Samples per glyph sub-pixel, along each axis, of a frame in cells unless asked
(``--samples``). 3 x 3 gives most of the gain of 4 x 4 at about half its render time
but lowers the error by only 2-4 % (``benchmarks/bench_fidelity.py``) for about 9x
the pixels, so the default keeps the frame as fast as one sample."""


SAMPLE_BUDGET = 120_000
"""Rendered pixels up to which a still frame over a known background is
supersampled (:func:`still_samples`). 3 x 3 samples cost 50 ms more on the numpy
path for 80x24 sextants (104k pixels) and bring the error there from 9.13 to 8.22
(teapot, ``benchmarks/bench_fidelity.py``): edges blend into the background."""


def still_samples(target: Target, mode: str = "shade", budget: int = SAMPLE_BUDGET) -> int:
    """The most samples per sub-pixel along each axis, at most 3, whose frame of render
    ``mode`` stays within ``budget`` pixels (1 when even 2 do not)."""
    w, h, _ = target.pixels(mode)
    for k in (3, 2):
        if w * h * k * k <= budget:
            return k
    return 1


@dataclass(frozen=True)
class Target:
    """Where and how a frame is shown.

    Attributes
    ----------
    kind : str
        ``lines`` (text with colour for a scrolling terminal, standard output),
        ``ans`` (the same in a file), ``txt`` (plain text, one character per
        pixel), ``screen`` (a full-screen terminal, drawn as diffs), ``cast``
        (an asciinema recording), ``png``, ``npy`` or ``gif``, or a terminal
        graphics protocol, ``kitty``, ``sixel`` or ``iterm``
        (:data:`PROTOCOL_KINDS`).
    glyphs : str
        Glyph set of cell kinds (:data:`termshade.output.glyphs.GLYPH_SETS`);
        ``txt`` always uses ``ramp``.
    depth : int
        Colour depth: 0 (none), 16, 256 or 16777216 (truecolor).
    cols, rows : int
        Size in cells of cell kinds; the cells a protocol kind's image covers
        (0 x 0: its own size).
    width, height : int
        Size in pixels of pixel and protocol kinds.
    cell_aspect : float
        Displayed cell height / width.
    ramp : str
        Characters of the ``ramp`` glyph set, dark to light.
    shows : tuple of str
        Overlays drawn into the frame (:mod:`termshade.overlays`).
    samples : int
        Cell kinds: each sub-pixel of a glyph is rendered as ``samples`` x
        ``samples`` samples and area-averaged (:func:`~termshade.output.fit.downsample`:
        covered when more than half its samples are, in the mean colour of
        those); 1 renders one sample per sub-pixel. Line modes always use 1
        (their lines are one sample wide).
    background : (r, g, b) or None
        The terminal's background colour (frame values, 8-bit / 255) when it is
        known: the block sets then fit edge cells with it as a colour
        (:func:`~termshade.output.fit.on_background`) and supersampled edges
        blend toward it. None (the default): uncovered sub-pixels are the
        terminal's default background, whatever it is.
    registers : int
        Colour registers of a ``sixel`` image, 2..256.
    """

    kind: str = "png"
    glyphs: str = "half"
    depth: int = TRUECOLOR
    cols: int = 80
    rows: int = 24
    width: int = 640
    height: int = 480
    cell_aspect: float = 2.0
    ramp: str = RAMP_10
    shows: tuple[str, ...] = ()
    samples: int = SAMPLES
    background: tuple[float, float, float] | None = None
    registers: int = REGISTERS

    def __post_init__(self) -> None:
        if self.kind not in CELL_KINDS + PIXEL_KINDS + PROTOCOL_KINDS:
            raise ValueError(f"unknown target kind {self.kind!r}")
        if self.glyphs not in GLYPH_NAMES:  # as glyph_set says it
            raise ValueError(f"unknown glyph set {self.glyphs!r}; expected one of {GLYPH_NAMES}")
        object.__setattr__(self, "shows", tuple(self.shows))
        object.__setattr__(self, "ramp", RAMPS.get(self.ramp, self.ramp))
        if int(self.samples) != self.samples or self.samples < 1:
            raise ValueError(f"samples must be a positive integer, got {self.samples!r}")
        if not 2 <= self.registers <= 256:
            raise ValueError(f"registers must be 2..256, got {self.registers!r}")

    @property
    def in_cells(self) -> bool:
        """Whether the target is drawn in terminal cells."""
        return self.kind in CELL_KINDS

    def glyph_set(self, mode: str = "shade") -> GlyphSet:
        """The glyph set frames of render ``mode`` are drawn with."""
        from .glyphs import glyph_set

        return glyph_set("ramp" if self.kind == "txt" else self.glyphs, mode)

    def pixels(self, mode: str = "shade") -> tuple[int, int, float]:
        """(width, height, pixel_aspect) a frame of render ``mode`` is rendered at."""
        if not self.in_cells:
            return self.width, self.height, 1.0
        return self.glyph_set(mode).grid(self.cols, self.rows, self.cell_aspect)

    def supersampling(self, mode: str = "shade") -> int:
        """Samples per pixel along each axis a frame of render ``mode`` is rendered with."""
        return int(self.samples) if self.in_cells and mode not in LINE_MODES else 1


def cell_target(
    kind: str,
    depth: int,
    *,
    glyphs: str | None = None,
    utf8: bool = True,
    cols: int = 80,
    rows: int = 24,
    cell_aspect: float = 2.0,
    ramp: str = RAMP_10,
    shows: tuple[str, ...] = (),
    samples: int = SAMPLES,
) -> Target:
    """A cells target with the default glyph set for ``depth`` unless ``glyphs`` is given."""
    from .glyphs import default_glyphs

    return Target(
        kind=kind,
        depth=depth,
        glyphs=glyphs
        or default_glyphs(depth, utf8, terminal=kind in ("lines", "screen"), still=kind == "lines"),
        cols=cols,
        rows=rows,
        cell_aspect=cell_aspect,
        ramp=ramp,
        shows=shows,
        samples=samples,
    )


def render_for(scene: Scene, target: Target, time: float = 0.0) -> Frame:
    """Render ``scene`` at ``time`` for ``target``: at its pixel size and aspect
    (supersampled by :meth:`Target.supersampling` and area-averaged back), with
    the line spacing of its cells and its overlays drawn in."""
    w, h, aspect = target.pixels(scene.settings.mode)
    k = target.supersampling(scene.settings.mode)
    if target.in_cells:
        _check_cells(target, scene.settings.mode, w * k, h * k)
    spacing = terminal_spacing(w, target.cols) if target.in_cells else None
    extra: dict[str, Any] = {"line_spacing": spacing} if spacing is not None else {}
    frame = render(scene, w * k, h * k, time=time, pixel_aspect=aspect, **extra)
    if k > 1:
        from .fit import downsample

        color, mask, depth, face = downsample(
            frame.color, frame.mask, frame.depth, frame.face, k, target.background
        )
        frame = replace(frame, color=color, mask=mask, depth=depth, face=face)
    if target.shows:
        from termshade.overlays import apply

        frame = apply(frame, target.shows)
    return frame


def fitted_rows(scene: Scene, target: Target) -> Target:
    """``target`` (in cells) with only the rows a framed picture needs (the model's
    projected height plus the margin), at most the rows it has."""
    from termshade.framing import fitted_height

    w, h, aspect = target.pixels(scene.settings.mode)
    step = h // target.rows
    rows = fitted_height(scene, w, h, aspect, step=step) // step
    return replace(target, rows=max(rows, 1))


def _check_cells(target: Target, mode: str, width: int, height: int) -> None:
    """Refuse cells whose frame would be too large to render, saying so in cells."""
    if renderable(width, height):
        return
    glyphs = target.glyph_set(mode)
    raise UsageError(
        f"{target.cols}x{target.rows} cells of {glyphs.name} glyphs are a "
        f"{width}x{height} frame ({glyphs.across}x{glyphs.down} pixels a cell, "
        f"{target.supersampling(mode)}x{target.supersampling(mode)} samples each): too "
        f"large (at most {MAX_SIDE} pixels a side and {MAX_PIXELS} pixels); use fewer "
        "cells or --samples 1"
    )


def to_cells(frame: Frame, target: Target, mode: str = "shade") -> Cells:
    """``frame`` (rendered by :func:`render_for` for ``target``) as terminal cells."""
    from .palette import for_depth

    use_color = target.depth > 0 and target.kind != "txt"
    glyphs = target.glyph_set(mode)
    color, mask = frame.color, frame.mask
    if target.background is not None and use_color:
        from .fit import TWO_COLOUR_SETS, on_background

        if glyphs.name in TWO_COLOUR_SETS:
            color, mask = on_background(color, mask, glyphs.across, glyphs.down, target.background)
    palette = for_depth(target.depth) if use_color else None  # 256 and 16: dithered
    if palette is not None and mode in UNLIT_MODES:
        color = snapped(color, palette, dither=False)
    cells = glyphs.cells(color, mask, use_color, target.ramp, palette)
    if use_color and mode in LINE_MODES:
        cells = readable_lines(cells)
    return cells


UNLIT_MODES = ("wire", "cull", "fill")
"""The render modes that draw each face in its material's colour, unlit (spec section
7): one colour per material, so in a palette a dither shows no shading, only a
pattern (a line, one sample wide, drew as dashes of two colours, the teapot's copper
172 and 173 by turns; ``fill`` as a checkerboard of them). Their frames are taken to
the palette's nearest colours undithered first (:func:`~.cells.snapped`); the cells
then find each colour in the palette as it is."""


DARK_LINE = 0.3
"""OKLab lightness below which a line's colour is left to the terminal: such a cell's
foreground is the default one (Tux's black material, ``Kd`` 0.02, drew its wireframe in
``#050505``, unseen on a dark terminal; the default foreground is made to be seen on
the terminal's own background, whatever that is), and such a background (where a dark
line shares a cell with a light one) the default background, not a black block."""


def readable_lines(cells: Cells, dark: float = DARK_LINE) -> Cells:
    """``cells`` of a line mode with every foreground darker than OKLab lightness ``dark``
    taken back to the terminal's default (``has_fg`` False there), and every such
    background too (``has_bg`` False)."""
    fg = cells.has_fg & _darker(cells.fg, cells.has_fg, dark)
    bg = cells.has_bg & _darker(cells.bg, cells.has_bg, dark)
    if not (fg.any() or bg.any()):
        return cells
    return replace(cells, has_fg=cells.has_fg & ~fg, has_bg=cells.has_bg & ~bg)


def _darker(rgb: np.ndarray, has: np.ndarray, dark: float) -> np.ndarray:
    """Where ``rgb`` (..., 3) uint8 is set (``has``) and darker than OKLab ``dark``."""
    from .palette import oklab

    out = np.zeros(has.shape, bool)
    if has.any():
        out[has] = oklab(rgb[has])[:, 0] < dark
    return out


def rgba8(color: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """8-bit RGBA of a frame: :func:`~termshade.output.cells.to_rgb8` of its colour,
    alpha 255 where a face covers the pixel.

    Parameters
    ----------
    color : ndarray, shape (H, W, 3), float
    mask : ndarray, shape (H, W), bool

    Returns
    -------
    ndarray, shape (H, W, 4), uint8
    """
    out = np.empty((*mask.shape, 4), np.uint8)
    out[..., :3] = to_rgb8(color)
    np.multiply(mask, 255, out=out[..., 3], casting="unsafe")
    return out


def present_cells(cells: Cells, target: Target) -> bytes:
    """Cells as lines for a scrolling terminal or a file (``lines``, ``ans``, ``txt``),
    ending with a newline: with colour escapes at the target's depth, plain UTF-8
    text at depth 0 and for ``txt``."""
    if target.kind not in ("lines", "ans", "txt"):
        raise ValueError(f"a {target.kind} target is not drawn as lines of text")
    from .ansi import encode_lines, encode_text

    if target.depth > 0 and target.kind != "txt":
        return encode_lines(cells, target.depth) + b"\n"
    return (encode_text(cells) + "\n").encode("utf-8")


def present(frame: Frame, target: Target, mode: str = "shade") -> bytes:
    """The bytes of one frame at ``target`` (a single-frame kind).

    Parameters
    ----------
    frame : Frame
        Rendered by :func:`render_for` for ``target``.
    target : Target
        Of kind ``lines``, ``ans``, ``txt``, ``png``, ``npy`` or a protocol
        (the escape sequence that shows the frame at the cursor).
    mode : str
        The render mode of the frame (line modes use the glyph set's line variant).
    """
    if target.kind in ("lines", "ans", "txt"):
        return present_cells(to_cells(frame, target, mode), target)
    if target.kind == "png":
        if frame.width == 0 or frame.height == 0:
            raise UsageError(f"cannot write a {frame.width}x{frame.height} PNG")
        return png_bytes(rgba8(frame.color, frame.mask))
    if target.kind == "npy":
        return npy_bytes(np.ascontiguousarray(frame.color, dtype=np.float32))
    if target.kind in PROTOCOL_KINDS:
        if frame.width == 0 or frame.height == 0:
            raise UsageError(f"cannot show a {frame.width}x{frame.height} image")
        rgba = rgba8(frame.color, frame.mask)
        from .pixels import encode

        return encode(rgba, target.kind, target.cols, target.rows, colors=target.registers)
    raise ValueError(f"a {target.kind} target takes a stream of frames, not one")


def suffix_of(path: str | os.PathLike[str]) -> str:
    """``pathlib.PurePath(path).suffix`` of Python 3.11-3.13 without pathlib (6-8 ms of
    imports): the last name's final ``.xxx``; "" for none, for a name that ends in a dot
    or starts with its only dot; trailing slashes and ``/.`` do not count."""
    name = trimmed(os.fspath(path)).rpartition("/")[2]
    at = name.rfind(".")
    return name[at:] if 0 < at < len(name) - 1 else ""


def file_kind(path: str | os.PathLike[str], known: tuple[str, ...]) -> str:
    """The kind of output a file name asks for, by its suffix (``.png`` -> ``png``).

    Raises
    ------
    UsageError
        ``unknown output format '.x' (known: ...)`` when the suffix is not in ``known``.
    """
    suffix = suffix_of(path).lower()
    if suffix not in known:
        shown = f"'{suffix}'" if suffix else "(none)"
        raise UsageError(f"unknown output format {shown} (known: {', '.join(known)})", path)
    return suffix[1:]


IMAGE_SUFFIXES = (".png", ".npy", ".txt")
"""The files :func:`save` writes a frame to."""


def save(frame: Frame, path: str | os.PathLike[str], *, ramp: str | None = None) -> None:
    """Write a frame to ``.png`` (RGBA, alpha = mask), ``.npy`` (float colour) or
    ``.txt`` (one character per pixel, the ``ramp``), by the file's suffix."""
    kind = file_kind(path, IMAGE_SUFFIXES)
    if kind == "png" and (frame.width == 0 or frame.height == 0):
        raise UsageError(f"cannot write a {frame.width}x{frame.height} PNG", path)
    target = Target(kind=kind, glyphs="ramp", depth=0, ramp=ramp or "short")
    atomic_write(path, present(frame, target))
