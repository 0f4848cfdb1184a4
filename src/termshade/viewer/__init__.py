"""The interactive viewer: ``termshade view [MODEL]`` and ``termshade`` alone.

Modules: :mod:`.keys` (input bytes to keys), :mod:`.state` (the pure state
machine), :mod:`.frames` (state to cells and bytes; fps meter), :mod:`.loop`
(the main loop). :func:`run_viewer` puts them together on a real terminal.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Mapping
from typing import TYPE_CHECKING

from termshade.api import keep_prepared, rehearsal
from termshade.errors import UsageError
from termshade.io.tables import kept_pairs
from termshade.output.cells import RAMP_10
from termshade.output.color import decide_color
from termshade.output.glyphs import default_glyphs, showable, utf8_locale
from termshade.output.palette import for_depth
from termshade.scene import Scene

from .frames import (
    MIN_COLS,
    MIN_ROWS,
    PIXELS,
    Display,
    FpsMeter,
    Screen,
    compose,
    settle,
    status_text,
)
from .keys import InputDecoder, Mouse, decode
from .loop import Viewer, run
from .state import GLYPH_ORDER, ViewState, advance, handle_key, initial_state, scene_for

if TYPE_CHECKING:
    from termshade.graphics import Pixels

DEFAULT_TOLERANCE = 1
"""Colour tolerance of the viewer at truecolor (see :mod:`.frames`)."""


def glyph_choice(requested: str | None, depth: int, utf8: bool) -> tuple[str, tuple[str, ...]]:
    """The start glyph set and the sets ``g`` cycles through.

    Without UTF-8 only ``ascii`` and ``ramp`` are possible (an explicit other set is
    an error); otherwise the default is :func:`~termshade.output.glyphs.default_glyphs`
    and ``g`` cycles the sets the terminal can show
    (:func:`~termshade.output.glyphs.showable`).
    """
    if not utf8:
        if requested not in (None, "ascii", "ramp"):
            raise UsageError(f"--glyphs {requested} needs a UTF-8 locale (LANG, LC_ALL)")
        start = requested or default_glyphs(depth, utf8=False)
        if start not in ("ascii", "ramp"):  # TERMSHADE_GLYPHS asked for one
            raise UsageError(f"TERMSHADE_GLYPHS={start} needs a UTF-8 locale (LANG, LC_ALL)")
        return start, ("ascii", "ramp") if depth > 0 else (start,)
    start = requested or default_glyphs(depth)
    return start, showable(GLYPH_ORDER, start)


def with_pixels(
    start: str, sets: tuple[str, ...], protocol: str, requested: str | None, explicit: bool
) -> tuple[str, tuple[str, ...]]:
    """The glyph choice when the terminal shows real pixels through ``protocol``:
    :data:`~.frames.PIXELS` first in the ``g`` cycle, and the start unless glyphs
    were asked for (``requested``) and pixels were not (``explicit``)."""
    if not protocol:
        return start, sets
    return (start if requested and not explicit else PIXELS), (PIXELS, *sets)


def run_viewer(
    scene: Scene,
    *,
    glyphs: str | None = None,
    color: str = "auto",
    depth: str | int | None = None,
    ramp: str = RAMP_10,
    cell_aspect: float = 2.0,
    fps: float = 60.0,
    tolerance: int = DEFAULT_TOLERANCE,
    time: float = 0.0,
    compare: str = "",
    pixels: str | None = None,
    env: Mapping[str, str] | None = None,
    in_fd: int = 0,
    out_fd: int = 1,
    found: Pixels | None = None,
) -> int:
    """Run the full-screen viewer on ``scene`` until the user quits.

    Parameters
    ----------
    scene : Scene
        With its mesh loaded.
    glyphs : one of termshade.output.glyphs.CHOICES, optional
    color : {"auto", "always", "never"}
    depth : 16, 256, "truecolor" or None (detect)
    ramp : str
        Characters of the ramp glyph set, dark to light.
    cell_aspect : float
    fps : float
        Frame rate limit.
    tolerance : int
        Colour tolerance at truecolor (0: exact frames).
    time : float
        Animation time of the orbiting lights at the start, seconds.
    compare : str
        Start with the panels of :mod:`termshade.compare` side by side
        (``"shading"``, ``"specular"`` or ``"terms"``; ``termshade compare``),
        or "" for one picture.
    pixels : {"auto", "kitty", "sixel", "iterm", "off"}, optional
        Real pixels through a terminal graphics protocol (None: ``TERMSHADE_PIXELS``,
        else ``auto``: ask the terminal, :func:`termshade.graphics.detect`).
    env : Mapping, optional
        The environment (default ``os.environ``).
    in_fd, out_fd : int
        The terminal.
    found : Pixels, optional
        What :func:`termshade.graphics.detect` found, when the caller asked the terminal
        already (with ``colour=graphics.asks_colour(depth, color, env)``); None: asked here.

    Returns
    -------
    int
        Exit status (see :func:`.loop.run`).
    """
    from termshade.graphics import asks_colour, detect, requested, told_background
    from termshade.terminal import Terminal, require_tty

    env = os.environ if env is None else env
    require_tty(in_fd, out_fd)
    ask_colour = asks_colour(depth, color, env)
    if found is None:
        found = detect(pixels, env, in_fd, out_fd, colour=ask_colour)
    if ask_colour and found.rgb:  # the terminal says so, though COLORTERM does not
        depth = "truecolor"
    choice = decide_color(color, depth, env, isatty=True)
    if not choice.escapes:
        raise UsageError("the viewer needs a terminal that understands escape codes (TERM=dumb)")
    start_glyphs, sets = glyph_choice(glyphs, choice.depth, utf8_locale(env))
    explicit = requested(pixels, env) not in ("auto", "off")
    start_glyphs, sets = with_pixels(start_glyphs, sets, found.protocol, glyphs, explicit)
    state = initial_state(scene, start_glyphs, sets, light_time=time, compare=compare)
    display = Display(
        depth=choice.depth,
        cell_aspect=cell_aspect,
        ramp=ramp,
        tolerance=tolerance,
        pixels=found,
        background=told_background(found, env),
    )
    viewer = Viewer(scene, state, display, fps=fps)
    rehearsal(
        lambda small: Viewer(
            small, initial_state(small, start_glyphs, sets, compare=compare), display, fps=fps
        ).frame((MIN_COLS, MIN_ROWS), 0.0),
        scene,
    )
    try:
        with kept_pairs(for_depth(choice.depth)), Terminal(in_fd, out_fd) as term:
            viewer.feed(found.typed, 0.0)  # keys typed while the terminal was asked
            try:
                return run(viewer, term)
            finally:
                with contextlib.suppress(OSError):  # a terminal that has gone away
                    term.write(viewer.close())
    finally:  # the terminal restored: the next start on this file skips the preparation
        keep_prepared(scene)


__all__ = [
    "DEFAULT_TOLERANCE",
    "Display",
    "FpsMeter",
    "InputDecoder",
    "Mouse",
    "Screen",
    "ViewState",
    "Viewer",
    "advance",
    "compose",
    "decode",
    "glyph_choice",
    "handle_key",
    "initial_state",
    "run",
    "run_viewer",
    "scene_for",
    "settle",
    "status_text",
    "utf8_locale",
]
