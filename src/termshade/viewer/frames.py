"""From a viewer state to terminal cells and frame bytes.

:func:`compose` renders the picture for a terminal of ``cols`` x ``rows``
cells (the last row is the status line), :class:`Screen` remembers what the
terminal shows and encodes each new frame as a diff against it, and
:class:`FpsMeter` measures the frame rate from the times frames were written.

Real pixels: when the terminal has a graphics protocol (:class:`Display`'s
``pixels``), the glyph set :data:`PIXELS` is first in the ``g`` cycle.
:func:`compose_screen` then leaves the picture's cells blank and gives the
picture as an RGBA image of the cells' pixel size, which the viewer shows over
them (:class:`~termshade.output.pixels.PixelStream`); the status line, the
labels and the panels stay text.

The colour tolerance of the frames (:func:`settle`) and the diffing
:class:`Screen` live in :mod:`termshade.output.screen`.
"""

from __future__ import annotations

from collections import deque
from dataclasses import replace

import numpy as np

from termshade.classcache import dataclass
from termshade.graphics import Pixels
from termshade.output.cells import RAMP_10, SPACE, Cells
from termshade.output.color import TRUECOLOR
from termshade.output.present import Target, render_for, rgba8, to_cells
from termshade.output.screen import Screen, settle
from termshade.pipeline import Frame
from termshade.scene import Scene

from .state import HELP_LINES, ViewState, light_position, scene_for

MIN_COLS = 16
MIN_ROWS = 4
TOO_SMALL = "terminal too small"
PIXELS = "pixels"
"""The state's glyph set while the picture is drawn in real pixels."""
SCALED = ("kitty", "iterm")
"""Pixel protocols whose terminals scale an image to the cells it covers."""


def overlaid(frame: Frame, shows: tuple[str, ...]) -> Frame:
    """``frame`` with the overlays ``shows`` drawn (:mod:`termshade.overlays`, imported
    when the first is switched on)."""
    if not shows:
        return frame
    from termshade.overlays import apply

    return apply(frame, shows)


@dataclass(frozen=True)
class Display:
    """Fixed output options of a viewer session.

    Attributes
    ----------
    depth : int
        Colour depth: 0, 16, 256 or 16777216.
    cell_aspect : float
        Displayed cell height / width.
    ramp : str
        Character ramp of the ramp glyph set.
    tolerance : int
        Colour tolerance of :func:`settle` (truecolor only), 0 = exact.
    pixels : termshade.graphics.Pixels
        The terminal's graphics protocol (``protocol == ""``: none) and cell size.
    background : tuple of 3 float, optional
        The terminal's background colour (frame values: its 8-bit colour / 255) when
        it told it (:func:`termshade.graphics.told_background`): cells at the model's
        edge are fitted against it. None: edges over the unknown default background.
    """

    depth: int = TRUECOLOR
    cell_aspect: float = 2.0
    ramp: str = RAMP_10
    tolerance: int = 0
    pixels: Pixels = Pixels()
    background: tuple[float, float, float] | None = None

    def in_pixels(self, state: ViewState) -> bool:
        """Whether ``state`` draws the picture in real pixels."""
        return state.glyphs == PIXELS and bool(self.pixels.protocol)

    def target(self, state: ViewState, cols: int, rows: int, coarse: bool = False) -> Target:
        """The picture's output: ``cols`` x ``rows`` cells as ``state`` draws them
        (in pixels: an image of the cells' size in pixels; ``coarse``: half that in
        each direction where the terminal scales images to the cells, kitty and
        iTerm2, while the plain numpy path draws)."""
        shows = (state.show,) if state.show else ()
        if self.in_pixels(state):
            cw, ch = self.pixels.cell
            width, height = self.pixels.fit(max(cols * cw, 1), max(rows * ch, 1))
            if coarse and self.pixels.protocol in SCALED:
                width, height = max(width // 2, 1), max(height // 2, 1)
            return Target(
                kind=self.pixels.protocol,
                width=width,
                height=height,
                cols=cols,
                rows=rows,
                shows=shows,
                registers=self.pixels.registers,
            )
        return Target(
            kind="screen",
            glyphs=state.glyphs,
            depth=self.depth,
            cols=cols,
            rows=rows,
            cell_aspect=self.cell_aspect,
            ramp=self.ramp,
            shows=shows,
            samples=1,
            background=self.background if self.depth > 0 else None,
        )


class FpsMeter:
    """Frames per second measured from the times frames were written.

    Parameters
    ----------
    window : float
        Seconds of history the rate is measured over.
    """

    def __init__(self, window: float = 1.0) -> None:
        self.window = window
        self.times: deque[float] = deque()

    def record(self, t: float) -> None:
        """A frame was written at time ``t`` (seconds, non-decreasing)."""
        self.times.append(t)
        while self.times and self.times[0] < t - self.window:
            self.times.popleft()

    def fps(self) -> float | None:
        """``(n - 1) / (t_last - t_first)`` over the window; None with fewer than 2 frames."""
        if len(self.times) < 2 or self.times[-1] <= self.times[0]:
            return None
        return (len(self.times) - 1) / (self.times[-1] - self.times[0])

    def reset(self) -> None:
        """Forget the history (after a pause, so idle time does not count)."""
        self.times.clear()


def status_text(
    scene: Scene,
    state: ViewState,
    fps: float | None,
    animated: bool,
    width: int | None = None,
    lines: tuple[int, int] | None = None,
    engine: str = "",
    pixels: str = "",
) -> str:
    """The status line: mode (with the shading and specular model where they apply,
    in ``shade``), light, triangles, fps, glyphs, and the terms switched off
    (a/d/e), the overlay shown (o) and the zoom, when there are.

    ``lines`` = (drawn, of): a line mode thins a dense mesh; the mode then reads
    ``wire 1,234/9,560 edges`` in place of the shading. ``engine`` says what
    runs while it is not the compiled kernels (``numpy, compiling 40 %``); it
    follows the rate. ``pixels`` names the graphics protocol the picture is
    drawn with (``pixels kitty`` in place of the glyph set).

    When ``width`` is given and the line is longer, the least useful parts go
    first (glyph set, triangle count, zoom, light position, specular model), so that
    mode, rate and the help hint stay in an 80-column terminal.

    Examples
    --------
    ``shade phong | spec phong | light (3.0, 3.0, 4.0) | 2256 tris | 58.7 fps | glyphs half
    | h: keys``
    """
    pos = light_position(scene, state)
    light = "no light" if pos is None else "light ({:.1f}, {:.1f}, {:.1f})".format(*pos)
    if not state.orbiting:
        light += " stopped"
    tris = 0 if scene.mesh is None else len(scene.mesh.faces)
    if state.paused:
        rate = "paused"
    elif not animated:
        rate = "still"
    else:
        rate = "-- fps" if fps is None else f"{fps:.1f} fps"
    on = [
        name
        for name, flag in (
            ("ambient", state.ambient_on),
            ("diffuse", state.diffuse_on),
            ("specular", state.specular_on),
        )
        if flag
    ]
    terms = "" if len(on) == 3 else "terms " + ("+".join(on) if on else "none")
    show = f"show {state.show}" if state.show else ""
    shaded = state.mode == "shade" or bool(state.compare)
    mode = f"{state.mode} {state.shading}" if state.mode == "shade" else state.mode
    if lines is not None:
        mode = f"{state.mode} {lines[0]:,}/{lines[1]:,} edges"
    if state.compare:
        mode = f"compare {state.compare}"
    # the specular panels show each model: the one chosen says nothing there
    spec = f"spec {state.specular_model}" if shaded and state.compare != "specular" else ""
    zoom = f"zoom {1.0 / state.zoom:.2g}x" if abs(state.zoom - 1.0) > 1e-9 else ""  # magnification
    parts = [
        mode,
        spec,
        light,
        f"{tris} tris",
        rate,
        engine,
        f"pixels {pixels}" if pixels and state.glyphs == PIXELS else f"glyphs {state.glyphs}",
        terms,
        show,
        zoom,
        "h: keys",
    ]
    for drop in (6, 3, 9, 2, 1, 8, 7, 5):  # glyphs, tris, zoom, light, spec, overlay, terms,
        # engine
        if width is None or len(" | ".join(p for p in parts if p)) <= width:
            break
        parts[drop] = ""
    return " | ".join(p for p in parts if p)


def _text_cells(rows: int, cols: int) -> Cells:
    return Cells.blank(rows, cols)


def _put_text(cells: Cells, row: int, col: int, text: str) -> None:
    """Write ``text`` (single-width characters) at (row, col) in default colours, clipped."""
    rows, cols = cells.shape
    if not 0 <= row < rows:
        return
    for i, ch in enumerate(text):
        c = col + i
        if 0 <= c < cols:
            cells.chars[row, c] = ord(ch)
            cells.has_fg[row, c] = False
            cells.has_bg[row, c] = False


def picture(scene: Scene, state: ViewState, cols: int, rows: int, display: Display) -> Cells:
    """Render ``scene`` as ``state`` shows it into ``rows`` x ``cols`` cells."""
    return picture_lines(scene, state, cols, rows, display)[0]


def picture_lines(
    scene: Scene, state: ViewState, cols: int, rows: int, display: Display
) -> tuple[Cells, tuple[int, int] | None]:
    """:func:`picture`, and (lines drawn, mesh edges) when a line mode thins a dense
    mesh (:attr:`termshade.pipeline.Frame.lines`), else None."""
    return picture_frame(scene, state, cols, rows, display)[:2]


def picture_frame(
    scene: Scene, state: ViewState, cols: int, rows: int, display: Display
) -> tuple[Cells, tuple[int, int] | None, Frame | None]:
    """:func:`picture_lines`, and the frame rendered, before overlays (None for the
    side-by-side comparison)."""
    target = display.target(state, cols, rows)
    shown = scene_for(scene, state)
    if state.compare:  # v: panels side by side (termshade.compare)
        from termshade.compare import compare_cells  # the panels: imported when first shown

        return compare_cells(shown, state.compare, target, time=state.light_time), None, None
    rendered = render_for(shown, replace(target, shows=()), state.light_time)
    frame = overlaid(rendered, target.shows)
    return to_cells(frame, target, shown.settings.mode), frame.lines, rendered


def picture_image(
    scene: Scene,
    state: ViewState,
    cols: int,
    rows: int,
    display: Display,
    coarse: bool = False,
) -> tuple[np.ndarray, Cells, tuple[int, int] | None, Frame | None]:
    """The picture in real pixels (``display.in_pixels(state)``): the RGBA image
    over ``cols`` x ``rows`` cells, the cells under it (blank, or the comparison's
    labels), the lines of a thinned line mode and the frame rendered (None for
    the comparison). ``coarse``: see :meth:`Display.target`."""
    target = display.target(state, cols, rows, coarse)
    shown = scene_for(scene, state)
    if state.compare:
        from termshade.compare import compare_image, compare_labels

        image = compare_image(shown, state.compare, target, time=state.light_time)
        return image, compare_labels(shown, state.compare, target), None, None
    rendered = render_for(shown, replace(target, shows=()), state.light_time)
    frame = overlaid(rendered, target.shows)
    return rgba8(frame.color, frame.mask), Cells.blank(rows, cols), frame.lines, rendered


def _stack(top: Cells, bottom: Cells) -> Cells:
    return Cells(
        *(
            np.concatenate([getattr(top, k), getattr(bottom, k)])
            for k in ("chars", "fg", "bg", "has_fg", "has_bg")
        )
    )


def _help_overlay(cells: Cells) -> None:
    """The help text in the middle of the screen."""
    rows, cols = cells.shape
    width = max(len(line) for line in HELP_LINES) + 4
    top = max((rows - len(HELP_LINES) - 2) // 2, 0)
    left = max((cols - width) // 2, 0)
    box = [""] + [f"  {line}" for line in HELP_LINES] + [""]
    for i, line in enumerate(box):
        _put_text(cells, top + i, left, line.ljust(width))


EXPLAIN_WIDTH = 58
"""Columns of the explain panel (key ``p``), at the right of the screen."""


def _explain_width(cols: int) -> int:
    return min(max(EXPLAIN_WIDTH, cols // 2), cols - MIN_COLS // 2)


MARK = (255, 40, 40)
"""Colour of the explained pixel's mark."""


def _explain_panel(
    frame: Frame, pic_cols: int, rows: int, cells: Cells, image: np.ndarray | None = None
) -> None:
    """p: the numbers of termshade.explain for the pixel at the centre of the picture.

    The picture, ``frame`` as rendered, fills the ``pic_cols`` columns left of the
    panel; the explained pixel is marked with a red ``+``: a glyph, or drawn into
    ``image`` (the picture in pixels, modified) when given.
    """
    w, h = frame.width, frame.height
    text, (mr, mc) = explain_text(frame, pic_cols, rows)
    if image is not None:
        arm = max(min(w, h) // 60, 2)
        image[h // 2, max(w // 2 - arm, 0) : w // 2 + arm + 1] = (*MARK, 255)
        image[max(h // 2 - arm, 0) : h // 2 + arm + 1, w // 2] = (*MARK, 255)
    else:
        cells.chars[mr, mc] = ord("+")
        cells.fg[mr, mc] = MARK
        cells.has_fg[mr, mc] = True
    width = cells.shape[1] - pic_cols
    lines = panel_lines(text, width - 2, rows)
    for i in range(rows):
        line = lines[i] if i < len(lines) else ""
        _put_text(cells, i, pic_cols, ("| " + line)[:width].ljust(width))


def explain_text(frame: Frame, pic_cols: int, rows: int) -> tuple[str, tuple[int, int]]:
    """The explain panel's text for the pixel at the centre of ``frame``, drawn in
    ``pic_cols`` x ``rows`` cells, and the cell (row, column) it falls in.

    A cell shows several of the frame's pixels (2 of half blocks, 6 of sextants, a
    cell's worth in real pixels), and the mark covers the whole cell, so the text says
    which of them is explained: ``in cell (column, row) of 2x3 pixels, the pixel (x, y)
    of it``, counted from 0 at the cell's top left.
    """
    from termshade.explain import explain_frame_pixel

    w, h = frame.width, frame.height
    x, y = w // 2, h // 2
    text, _, _ = explain_frame_pixel(frame, x, y)
    mr, mc = y * rows // h, x * pic_cols // w
    across, down = max(w // max(pic_cols, 1), 1), max(h // max(rows, 1), 1)
    if across * down > 1:
        where = (
            f"in cell ({mc}, {mr}) of {across}x{down} pixels, "
            f"the pixel ({x - mc * across}, {y - mr * down}) of it"
        )
        lines = text.splitlines()
        text = "\n".join([*lines[:2], where, *lines[2:]])
    return text, (mr, mc)


def panel_lines(text: str, width: int, rows: int) -> list[str]:
    """``text`` wrapped to ``width`` columns (continuations indented) in at most
    ``rows`` lines: when it is longer, whole lines from the start and from the
    end (the result) are kept and a line says how many were left out."""
    import textwrap

    width = max(width, 8)
    groups: list[list[str]] = []
    for line in text.splitlines():
        if line.strip():
            indent = " " * min(len(line) - len(line.lstrip()) + 2, width // 2)
            groups.append(
                textwrap.wrap(
                    line,
                    width,
                    subsequent_indent=indent,
                    drop_whitespace=False,
                    replace_whitespace=False,
                )
                or [line]
            )
    total = sum(len(g) for g in groups)
    if total <= rows or rows < 3:
        return [x for g in groups for x in g][: max(rows, 0)]
    tail: list[list[str]] = []
    budget = min(rows // 2, 14)
    while groups and len(groups[-1]) + sum(len(g) for g in tail) <= budget:
        tail.insert(0, groups.pop())
    head: list[list[str]] = []
    budget = rows - 1 - sum(len(g) for g in tail)
    while groups and len(groups[0]) + sum(len(g) for g in head) <= budget:
        head.append(groups.pop(0))
    left_out = sum(len(g) for g in groups)
    return (
        [x for g in head for x in g]
        + [f"... ({left_out} lines left out)"[:width]]
        + [x for g in tail for x in g]
    )


def _side_by_side(left: Cells, right_cols: int) -> Cells:
    rows = left.shape[0]
    right = _text_cells(rows, right_cols)
    return Cells(
        *(
            np.concatenate([getattr(left, k), getattr(right, k)], axis=1)
            for k in ("chars", "fg", "bg", "has_fg", "has_bg")
        )
    )


def compose(
    scene: Scene,
    state: ViewState,
    cols: int,
    rows: int,
    display: Display,
    fps: float | None = None,
    animated: bool = True,
    engine: str = "",
) -> Cells:
    """The whole screen: the picture, the status line in the last row, help on top.

    A terminal smaller than :data:`MIN_COLS` x :data:`MIN_ROWS` gets the
    message :data:`TOO_SMALL` (clipped) instead. In pixels, the picture's cells
    are blank (:func:`compose_screen` gives the image).
    """
    return compose_screen(scene, state, cols, rows, display, fps, animated, engine).cells


@dataclass(frozen=True)
class Screenful:
    """One frame of the viewer: cells, and the picture in pixels over some of them.

    Attributes
    ----------
    cells : Cells
        The whole screen.
    image : ndarray, shape (H, W, 4), uint8, or None
        The picture in pixels, shown from the top left cell over ``cols`` x ``rows``
        cells; None: no image (glyphs, or the help).
    cols, rows : int
    """

    cells: Cells
    image: np.ndarray | None = None
    cols: int = 0
    rows: int = 0


def compose_screen(
    scene: Scene,
    state: ViewState,
    cols: int,
    rows: int,
    display: Display,
    fps: float | None = None,
    animated: bool = True,
    engine: str = "",
) -> Screenful:
    """:func:`compose`, with the picture as an image when it is drawn in pixels; while
    the plain numpy path draws (``engine`` says so), at half the resolution where the
    terminal scales it up (:meth:`Display.target`)."""
    if cols < MIN_COLS or rows < MIN_ROWS:
        cells = _text_cells(max(rows, 0), max(cols, 0))
        _put_text(cells, 0, 0, TOO_SMALL)
        return Screenful(cells)
    explain = state.explain and not state.compare
    pic_cols = cols - _explain_width(cols) if explain else cols
    image: np.ndarray | None = None
    if display.in_pixels(state):
        coarse = engine.startswith("numpy")
        image, pic, lines, frame = picture_image(scene, state, pic_cols, rows - 1, display, coarse)
    else:
        pic, lines, frame = picture_frame(scene, state, pic_cols, rows - 1, display)
    if explain:  # the picture left of the panel, so the explained pixel stays in view
        pic = _side_by_side(pic, cols - pic_cols)
    status = _text_cells(1, cols)
    line = status_text(scene, state, fps, animated, cols, lines, engine, display.pixels.label())
    _put_text(status, 0, 0, line)
    cells = _stack(pic, status)
    if explain and frame is not None:
        _explain_panel(frame, pic_cols, rows - 1, cells, image)
    if state.help:
        _help_overlay(cells)
        image = None  # the help on its own: an image would cover it
    return Screenful(cells, image, pic_cols, rows - 1)


__all__ = [
    "Display",
    "FpsMeter",
    "MIN_COLS",
    "MIN_ROWS",
    "Screen",
    "SPACE",
    "PIXELS",
    "TOO_SMALL",
    "Screenful",
    "compose",
    "compose_screen",
    "picture",
    "picture_frame",
    "picture_lines",
    "settle",
    "status_text",
]
