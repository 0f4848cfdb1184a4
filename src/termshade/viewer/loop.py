"""The viewer's main loop: input, signals, frame pacing.

:class:`Viewer` holds the session (scene, state, screen, fps meter) and
does one thing at a time given the time as a parameter, so a test can drive
it with a fake clock; :func:`run` connects it to a
:class:`~termshade.terminal.Terminal` and the real clock.

Pacing: while something moves, a frame is due every ``1 / fps`` seconds
(deadlines advance by the interval, so the rate does not drift); the loop
sleeps in ``select`` until the next deadline, input or a signal. When nothing
moves the loop draws only after input or a resize and otherwise sleeps
(waking every :data:`IDLE_POLL` seconds to notice a resize on systems without
SIGWINCH).
"""

from __future__ import annotations

import signal
import time
from collections.abc import Callable

from termshade.output.pixels import PixelStream
from termshade.scene import Scene
from termshade.terminal import Terminal

from .engine import Engine
from .frames import Display, FpsMeter, Screen, compose_screen
from .keys import ESC_TIMEOUT, InputDecoder, Key
from .state import ViewState, advance, animating, handle_key

IDLE_POLL = 0.5
"""Seconds between size checks while nothing moves."""
MAX_STEP = 0.25
"""Largest animation step between two frames, seconds (after a stall)."""


class Viewer:
    """One viewer session, independent of the terminal and the clock.

    Parameters
    ----------
    scene : Scene
        With its mesh loaded.
    state : ViewState
        The start state (also what ``r`` resets to).
    display : Display
    fps : float
        Frame rate limit.
    """

    def __init__(self, scene: Scene, state: ViewState, display: Display, fps: float = 60.0) -> None:
        self.scene = scene
        self.start = state
        self.state = state
        self.display = display
        self.interval = 1.0 / fps
        self.screen = Screen(display.depth, display.tolerance)
        pixels = display.pixels
        self.stream = PixelStream(
            pixels.protocol or "kitty",
            colors=pixels.registers,
            background=pixels.background or (0, 0, 0),
            tmux=pixels.tmux,
            writer=pixels.writer(),
        )
        self.meter = FpsMeter()
        self.decoder = InputDecoder()
        self.pending_since: float | None = None
        self.drawn: tuple[ViewState, tuple[int, int]] | None = None
        self.last_step: float | None = None
        self.next_due = float("-inf")
        self.engine = Engine()

    def keys(self, keys: list[Key]) -> None:
        """Apply keys to the state."""
        for key in keys:
            self.state = handle_key(self.state, key, self.start)

    def feed(self, data: bytes, now: float) -> None:
        """Input bytes read at ``now`` (``b""``: none); a lone Esc counts after a pause."""
        if data:
            self.keys(self.decoder.feed(data))
            self.pending_since = now if self.decoder.pending else None
        elif self.pending_since is not None and now - self.pending_since >= ESC_TIMEOUT:
            self.keys(self.decoder.flush())
            self.pending_since = None

    def animated(self) -> bool:
        """Whether the picture moves by itself."""
        return animating(self.state, self.scene)

    def needs_frame(self, size: tuple[int, int]) -> bool:
        """Whether a frame should be drawn (when due) for a terminal of ``size``."""
        return self.animated() or self.drawn != (self.state, size)

    def frame(self, size: tuple[int, int], now: float) -> bytes:
        """Advance the animation to ``now`` and return the bytes of the next frame."""
        if self.last_step is not None:
            self.state = advance(self.state, min(now - self.last_step, MAX_STEP), self.scene)
        self.last_step = now
        late = now - self.next_due  # on time: keep the schedule; late: start anew,
        self.next_due = (
            self.next_due + self.interval if late < self.interval / 2 else (now + self.interval)
        )  # no burst of frames to catch up
        cols, rows = size
        shown = compose_screen(
            self.scene,
            self.state,
            cols,
            rows,
            self.display,
            fps=self.meter.fps(),
            animated=self.animated(),
            engine=self.engine.note(now),
        )
        self.drawn = (self.state, size)
        if shown.image is not None:  # after the cells' synchronized update: kitty ends
            # one that holds more than a few hundred kB, and shows each image whole anyway
            image = self.stream.frame(shown.image, 0, 0, shown.cols, shown.rows)
            return self.screen.frame(shown.cells) + image
        if self.stream.serial:  # glyphs or the help now: no image may stay
            if self.stream.protocol != "kitty":
                self.screen.invalidate()  # sixel, iTerm2: every cell drawn anew covers it
            return self.screen.frame(shown.cells, before=self.stream.clear())
        return self.screen.frame(shown.cells)

    def close(self) -> bytes:
        """Bytes that remove the images the viewer showed (on exit)."""
        return self.stream.clear()

    def idle(self) -> None:
        """Nothing moves: forget the last step time and the frame rate history."""
        self.last_step = None
        self.meter.reset()

    def timeout(self, size: tuple[int, int], now: float) -> float:
        """How long the loop may sleep at ``now``."""
        wait = max(self.next_due - now, 0.0) if self.needs_frame(size) else IDLE_POLL
        if self.pending_since is not None:
            wait = min(wait, max(self.pending_since + ESC_TIMEOUT - now, 0.0))
        return wait

    def invalidate(self) -> None:
        """The terminal's content is unknown: redraw everything next."""
        self.screen.invalidate()
        self.drawn = None


def _signal_status(viewer: Viewer, term: Terminal, signals: list[int]) -> int | None:
    """Handle signals; an exit status when the viewer must end."""
    for sig in signals:
        if sig == signal.SIGINT:
            return 128 + signal.SIGINT
        if sig in (signal.SIGTERM, signal.SIGHUP):
            return 128 + sig
        if sig == signal.SIGTSTP:
            term.suspend()
            viewer.invalidate()
            viewer.idle()
        elif sig in (signal.SIGCONT, signal.SIGWINCH):
            viewer.invalidate()
    return None


def run(viewer: Viewer, term: Terminal, clock: Callable[[], float] = time.monotonic) -> int:
    """Run the viewer on an open terminal until it quits.

    Returns
    -------
    int
        Exit status: 0 for ``q``/Esc, 128 + the signal for SIGINT (Ctrl-C),
        SIGTERM and SIGHUP, 129 when the terminal's input ends.
    """
    while True:
        status = _signal_status(viewer, term, term.signals())
        if status is not None:
            return status
        if term.eof:
            return 128 + signal.SIGHUP
        size = term.size()
        now = clock()
        if viewer.needs_frame(size):
            if now >= viewer.next_due:
                term.write(viewer.frame(size, now))
                viewer.meter.record(clock())
        else:
            viewer.idle()
        if viewer.state.quit:
            return 0
        data = term.read(viewer.timeout(size, clock()))
        viewer.feed(data, clock())
        if viewer.state.quit:
            return 0
