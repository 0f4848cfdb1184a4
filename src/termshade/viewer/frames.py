"""From a viewer state to terminal cells and frame bytes.

:func:`compose` renders the picture for a terminal of ``cols`` x ``rows``
cells (the last row is the status line), :class:`Screen` remembers what the
terminal shows and encodes each new frame as a diff against it, and
:class:`FpsMeter` measures the frame rate from the times frames were written.

Colour tolerance
----------------
With ``tolerance = t > 0`` (truecolor only) :func:`settle` changes a new
frame before it is encoded, so that fewer bytes are sent while every cell
on screen stays within ``t`` levels (of 255, per channel) of the frame's
exact colour:

* a cell whose glyph is unchanged and whose colours are within ``t`` of what
  the screen shows is not re-sent (the screen keeps its colour);
* a cell that is re-sent takes the colour of the pen (the SGR colour the
  encoder wrote last) when that is within ``t``, so no new SGR is written.

The comparison is always against what the screen shows, never against the
previous frame, so the error cannot accumulate beyond ``t``. With ``t = 0``
the frames are exact.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

import termshade
from termshade import kernels
from termshade.jit import njit
from termshade.plain import settle as plain_settle
from termshade.output.ansi import encode_diff, wrap_frame
from termshade.lines import terminal_spacing
from termshade.output.cells import RAMP_10, SPACE, Cells, cells_for, line_glyphs, pixel_grid
from termshade.output.color import TRUECOLOR
from termshade.scene import Scene

from .state import HELP_LINES, ViewState, light_position, scene_for

MIN_COLS = 16
MIN_ROWS = 4
TOO_SMALL = "terminal too small"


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
        Character ramp of the ascii glyph set.
    tolerance : int
        Colour tolerance of :func:`settle` (truecolor only), 0 = exact.
    """

    depth: int = TRUECOLOR
    cell_aspect: float = 2.0
    ramp: str = RAMP_10
    tolerance: int = 0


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


def status_text(scene: Scene, state: ViewState, fps: float | None, animated: bool,
                width: int | None = None, lines: tuple[int, int] | None = None,
                engine: str = "") -> str:
    """The status line: mode, shading, specular model, light, triangles, fps, and
    the terms switched off (a/d/e) and the overlay shown (o), when there are.

    ``lines`` = (drawn, of): a line mode thins a dense mesh; the mode then reads
    ``wire 1,234/9,560 edges`` in place of the shading. ``engine`` says what
    runs while it is not the compiled kernels (``numpy, compiling 40 %``); it
    follows the rate.

    When ``width`` is given and the line is longer, the least useful parts go
    first (glyph set, triangle count, light position, specular model), so that
    mode, rate and the help hint stay in an 80-column terminal.

    Examples
    --------
    ``shade phong | spec phong | light (3.0, 3.0, 4.0) | 2256 tris | 58.7 fps | h: keys``
    """
    pos = light_position(scene, state)
    light = "no light" if pos is None else "light ({:.1f}, {:.1f}, {:.1f})".format(*pos)
    if not state.orbiting:
        light += " stopped"
    tris = 0 if scene.mesh is None else len(scene.mesh.faces)
    if state.paused:
        rate = "paused"
    elif not animated:
        rate = "idle"
    else:
        rate = "-- fps" if fps is None else f"{fps:.1f} fps"
    on = [name for name, flag in (("ambient", state.ambient_on), ("diffuse", state.diffuse_on),
                                  ("specular", state.specular_on)) if flag]
    terms = "" if len(on) == 3 else "terms " + ("+".join(on) if on else "none")
    show = f"show {state.show}" if state.show else ""
    mode = f"{state.mode} {state.shading}" if lines is None else \
        f"{state.mode} {lines[0]:,}/{lines[1]:,} edges"
    parts = [mode, f"spec {state.specular_model}", light,
             f"{tris} tris", rate, engine, state.glyphs, terms, show, "h: keys"]
    for drop in (6, 3, 2, 1, 8, 7, 5):  # glyphs, tris, light, spec, overlay, terms, engine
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


def picture_lines(scene: Scene, state: ViewState, cols: int, rows: int, display: Display
                  ) -> tuple[Cells, tuple[int, int] | None]:
    """:func:`picture`, and (lines drawn, mesh edges) when a line mode thins a dense
    mesh (:attr:`termshade.pipeline.Frame.lines`), else None."""
    use_color = display.depth > 0
    if state.compare:  # v: flat | Gouraud | Phong side by side (termshade.compare)
        from termshade.compare import compare_cells

        return compare_cells(scene_for(scene, state), "shading", cols, rows,
                             glyphs=state.glyphs, use_color=use_color, ramp=display.ramp,
                             cell_aspect=display.cell_aspect, time=state.light_time), None
    glyphs = line_glyphs(state.glyphs, state.mode)
    w, h, aspect = pixel_grid(glyphs, cols, rows, display.cell_aspect)
    frame = termshade.render(scene_for(scene, state), w, h, time=state.light_time,
                             pixel_aspect=aspect, line_spacing=terminal_spacing(w, cols))
    lines = frame.lines
    if state.show:  # o: see inside the pipeline (termshade.overlays)
        from termshade.overlays import apply

        frame = apply(frame, scene_for(scene, state), [state.show], time=state.light_time)
    return cells_for(glyphs, frame.color, frame.mask, use_color, display.ramp), lines


def _stack(top: Cells, bottom: Cells) -> Cells:
    return Cells(*(np.concatenate([getattr(top, k), getattr(bottom, k)])
                   for k in ("chars", "fg", "bg", "has_fg", "has_bg")))


def _help_overlay(cells: Cells) -> None:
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


def _explain_panel(scene: Scene, state: ViewState, pic_cols: int, rows: int, display: Display,
                   cells: Cells) -> None:
    """p: the numbers of termshade.explain for the pixel at the centre of the picture.

    The picture fills the ``pic_cols`` columns left of the panel; the explained
    pixel is marked with a red ``+``.
    """
    from termshade.explain import explain_pixel

    w, h, aspect = pixel_grid(state.glyphs, pic_cols, rows, display.cell_aspect)
    text, _, _ = explain_pixel(scene_for(scene, state), w // 2, h // 2, w, h,
                               time=state.light_time, pixel_aspect=aspect)
    mr, mc = (h // 2) * rows // h, (w // 2) * pic_cols // w
    cells.chars[mr, mc] = ord("+")
    cells.fg[mr, mc] = (255, 40, 40)
    cells.has_fg[mr, mc] = True
    width = cells.shape[1] - pic_cols
    lines = panel_lines(text, width - 2, rows)
    for i in range(rows):
        line = lines[i] if i < len(lines) else ""
        _put_text(cells, i, pic_cols, ("| " + line)[:width].ljust(width))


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
            groups.append(textwrap.wrap(line, width, subsequent_indent=indent,
                                        drop_whitespace=False, replace_whitespace=False)
                          or [line])
    total = sum(len(g) for g in groups)
    if total <= rows or rows < 3:
        return [x for g in groups for x in g][:max(rows, 0)]
    tail: list[list[str]] = []
    budget = min(rows // 2, 14)
    while groups and len(groups[-1]) + sum(len(g) for g in tail) <= budget:
        tail.insert(0, groups.pop())
    head: list[list[str]] = []
    budget = rows - 1 - sum(len(g) for g in tail)
    while groups and len(groups[0]) + sum(len(g) for g in head) <= budget:
        head.append(groups.pop(0))
    left_out = sum(len(g) for g in groups)
    return ([x for g in head for x in g] + [f"... ({left_out} lines left out)"[:width]]
            + [x for g in tail for x in g])


def _side_by_side(left: Cells, right_cols: int) -> Cells:
    rows = left.shape[0]
    right = _text_cells(rows, right_cols)
    return Cells(*(np.concatenate([getattr(left, k), getattr(right, k)], axis=1)
                   for k in ("chars", "fg", "bg", "has_fg", "has_bg")))


def compose(scene: Scene, state: ViewState, cols: int, rows: int, display: Display,
            fps: float | None = None, animated: bool = True, engine: str = "") -> Cells:
    """The whole screen: the picture, the status line in the last row, help on top.

    A terminal smaller than :data:`MIN_COLS` x :data:`MIN_ROWS` gets the
    message :data:`TOO_SMALL` (clipped) instead.
    """
    if cols < MIN_COLS or rows < MIN_ROWS:
        cells = _text_cells(max(rows, 0), max(cols, 0))
        _put_text(cells, 0, 0, TOO_SMALL)
        return cells
    explain = state.explain and not state.compare
    pic_cols = cols - _explain_width(cols) if explain else cols
    pic, lines = picture_lines(scene, state, pic_cols, rows - 1, display)
    if explain:  # the picture left of the panel, so the explained pixel stays in view
        pic = _side_by_side(pic, cols - pic_cols)
    status = _text_cells(1, cols)
    _put_text(status, 0, 0, status_text(scene, state, fps, animated, cols, lines, engine))
    cells = _stack(pic, status)
    if explain:
        _explain_panel(scene, state, pic_cols, rows - 1, display, cells)
    if state.help:
        _help_overlay(cells)
    return cells


@njit(cache=True, inline="always")
def _close(a, b, r, c, tol):
    for k in range(3):
        d = np.int32(a[r, c, k]) - np.int32(b[r, c, k])
        if d > tol or d < -tol:
            return False
    return True


@njit(cache=True, inline="always")
def _close_pen(a, r, c, pen, tol):
    for k in range(3):
        d = np.int32(a[r, c, k]) - pen[k]
        if d > tol or d < -tol:
            return False
    return True


@njit(cache=True)
def _settle_kernel(s_chars, s_fg, s_bg, s_hf, s_hb, chars, fg, bg, hf, hb, tol):
    """Modify ``fg``/``bg`` in place (see :func:`settle`); return the cells re-sent."""
    rows, cols = chars.shape
    pen_f = np.zeros(3, np.int32)
    pen_b = np.zeros(3, np.int32)
    pen_hf = False                    # the encoder starts from ESC[0m: default colours
    pen_hb = False
    sent = 0
    for r in range(rows):
        for c in range(cols):
            same = chars[r, c] == s_chars[r, c] and hf[r, c] == s_hf[r, c] and \
                hb[r, c] == s_hb[r, c]
            if same and (not hf[r, c] or _close(fg, s_fg, r, c, tol)) and \
                    (not hb[r, c] or _close(bg, s_bg, r, c, tol)):
                for k in range(3):
                    fg[r, c, k] = s_fg[r, c, k]
                    bg[r, c, k] = s_bg[r, c, k]
                continue
            sent += 1
            if hf[r, c] and pen_hf and _close_pen(fg, r, c, pen_f, tol):
                for k in range(3):
                    fg[r, c, k] = pen_f[k]
            if hb[r, c] and pen_hb and _close_pen(bg, r, c, pen_b, tol):
                for k in range(3):
                    bg[r, c, k] = pen_b[k]
            pen_hf = hf[r, c]
            pen_hb = hb[r, c]
            for k in range(3):
                pen_f[k] = fg[r, c, k]
                pen_b[k] = bg[r, c, k]
    return sent


def settle(shown: Cells | None, cells: Cells, tolerance: int) -> Cells:
    """``cells`` with colours moved, by at most ``tolerance`` levels, to save bytes.

    Parameters
    ----------
    shown : Cells or None
        What the screen shows (None or another shape: nothing is kept).
    cells : Cells
        The exact new frame.
    tolerance : int
        Largest allowed difference per channel (0..255) between the result
        and ``cells``; 0 returns ``cells`` unchanged.

    Returns
    -------
    Cells
        Same glyphs and colour flags as ``cells``; for truecolor encoding
        only (the pen rule assumes colours are compared exactly).
    """
    if tolerance <= 0:
        return cells
    fg, bg = cells.fg.copy(), cells.bg.copy()
    if shown is None or shown.shape != cells.shape:
        shown = Cells.blank(*cells.shape)
        shown.chars[:] = 0               # matches no glyph: every cell is re-sent
    kernel = _settle_kernel if kernels.compiled() else plain_settle.settle_kernel
    kernel(shown.chars, shown.fg, shown.bg, shown.has_fg, shown.has_bg,
           cells.chars, fg, bg, cells.has_fg, cells.has_bg, int(tolerance))
    return Cells(cells.chars, fg, bg, cells.has_fg, cells.has_bg)


class Screen:
    """What the terminal shows, and the bytes that bring it to a new frame.

    Parameters
    ----------
    depth : int
        Colour depth of the encoding.
    tolerance : int
        See :func:`settle`; used only at truecolor.
    """

    def __init__(self, depth: int, tolerance: int = 0) -> None:
        self.depth = depth
        self.tolerance = tolerance if depth == TRUECOLOR else 0
        self.shown: Cells | None = None

    def invalidate(self) -> None:
        """The screen content is unknown (resize, resume): the next frame is full."""
        self.shown = None

    def frame(self, cells: Cells) -> bytes:
        """Bytes that turn the screen into ``cells``, wrapped in synchronized output.

        ``b""`` when nothing changed.
        """
        new = settle(self.shown, cells, self.tolerance)
        payload = encode_diff(self.shown, new, self.depth)
        self.shown = new
        return wrap_frame(payload)


__all__ = ["Display", "FpsMeter", "MIN_COLS", "MIN_ROWS", "Screen", "SPACE", "TOO_SMALL",
           "compose", "picture", "picture_lines", "settle", "status_text"]
