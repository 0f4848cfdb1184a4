"""Which kernels draw the viewer's frames, and the switch to numba once it is ready.

On a cold cache the viewer starts on the plain numpy path while
:mod:`termshade.warmup` compiles in a background process; the status line
says ``numpy, compiling 40%, 12 s`` (the seconds since the viewer saw the compile
start: its first step, numba's import and the largest kernels, shows 0 % for a
quarter of a minute). When the compile is done, a thread imports
numba and loads the kernels from the cache, and the next frames run on them;
the note disappears.
"""

from __future__ import annotations

import threading

from termshade import kernels, warmup
from termshade.threads import in_background

#: Seconds between looks at the compile's progress file.
POLL = 0.25

#: Seconds after the first frame before numba is loaded (its import would hold
#: up the first frames).
SETTLE = 0.5


class Engine:
    """Tracks the kernels in use; :meth:`note` is the status line's text for them."""

    def __init__(self) -> None:
        self._loader: threading.Thread | None = None
        self._checked = float("-inf")
        self._first: float | None = None
        self._compile_seen: float | None = None
        self._note = ""

    def note(self, now: float) -> str:
        """``""`` when numba runs, else ``"numpy"`` with what is under way."""
        if self._first is None:
            self._first = now
        if now - self._checked >= POLL:
            self._checked = now
            self._note = self._look(now, now - self._first >= SETTLE)
        return self._note

    def _look(self, now: float, settled: bool) -> str:
        if kernels.compiled():
            return ""
        if kernels.setting() == "plain":
            return "numpy"
        if kernels.ready():
            if self._loader is None and settled:
                self._loader = in_background(_load_numba)
            elif self._loader is None or not self._loader.is_alive():  # unsettled, or failed
                return "numpy"
            return "numpy, loading numba"
        done = warmup.progress()
        if done is None and warmup.wanted():  # not started yet, or the compiler died
            warmup.start()
            done = 0.0
        if done is None:
            return "numpy"
        if self._compile_seen is None:
            self._compile_seen = now
        seconds = now - self._compile_seen
        return f"numpy, compiling {done:.0%}" + (f", {seconds:.0f} s" if seconds >= 1 else "")


def _load_numba() -> None:
    """Import numba and load every kernel the viewer may call from the cache, then
    switch this process's frames to them."""
    with kernels.forced("numba"):
        for _, job in warmup.render_steps():
            job()
    kernels.prefer_numba()
