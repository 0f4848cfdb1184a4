"""The terminal asked as soon as the command line is read.

The viewer and ``render`` to a terminal ask the terminal what it can show
(:func:`termshade.graphics.detect`: its answers, through tmux a few milliseconds, and
inside tmux a ``tmux display`` for direct colour). The asking waits on the terminal
and on tmux, not on the CPU, so :func:`started` begins it on a thread before the
command imports numpy and its own modules (some 0.1 s of work that holds the GIL most
of the time but lets a waiting thread in), and the command takes the answer with
:func:`answer` when it needs it. The thread only asks; what a command makes of the
answer (warnings, the colour depth) stays in the command.

Only this module's table (:data:`QUESTIONS`) says which commands ask; a command that
is run without :func:`started` (a test calling ``run(args)``) asks in :func:`answer`.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import threading
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from termshade.graphics import Pixels


def view_question(args: argparse.Namespace) -> Callable[[], Pixels] | None:
    """The viewer asks for the pixel protocol and, unless a depth is given, direct colour;
    a model that is not there is the error to tell first, before anything is asked
    (``termshade MODEL`` has imported the readers already to tell a model from a
    mistyped command)."""
    if args.command == "view" and args.model and args.model != "-":
        from termshade.io import check_source

        check_source(args.model)
    from termshade.graphics import asks_colour, detect

    ask = asks_colour(args.color_depth, args.color, os.environ)
    return lambda: detect(args.pixels, os.environ, 0, 1, colour=ask)


def to_terminal(args: argparse.Namespace) -> bool:
    """Whether ``render`` draws its frame on the terminal (no ``-o`` file, no ``--format``)."""
    return args.output in (None, "-") and not args.format


def render_question(args: argparse.Namespace) -> Callable[[], Pixels] | None:
    """``render`` asks only for a frame to the terminal (:func:`to_terminal`)."""
    return view_question(args) if to_terminal(args) else None


QUESTIONS: dict[str, Callable[[argparse.Namespace], Callable[[], Pixels] | None]] = {
    "view": view_question,
    "render": render_question,
}
"""The commands that ask the terminal, and what they ask."""


class Asking:
    """A question to the terminal, asked on a thread of its own.

    Parameters
    ----------
    job : callable
        Asks, and returns the answer (it restores the terminal's mode itself).
    """

    def __init__(self, job: Callable[[], Pixels]) -> None:
        self._result: list[Pixels] = []
        self._error: list[BaseException] = []
        self._thread = threading.Thread(target=self._run, args=(job,), daemon=True)
        self._thread.start()

    def _run(self, job: Callable[[], Pixels]) -> None:
        try:
            self._result.append(job())
        except BaseException as exc:  # raised on the thread that takes the answer
            self._error.append(exc)

    def wait(self) -> None:
        """Until the asking has ended (the terminal's mode restored)."""
        self._thread.join()

    def answer(self) -> Pixels:
        """The answer, once it has come; the asking's error is raised here."""
        self.wait()
        if self._error:
            raise self._error[0]
        return self._result[0]


_asked: dict[int, Asking] = {}  # by id() of the command's arguments


@contextlib.contextmanager
def started(args: argparse.Namespace) -> Iterator[None]:
    """Within the block, the terminal is being asked what ``args.command`` asks (when it
    asks anything); at its end the asking has ended, whatever happened meanwhile, so the
    terminal's mode is always restored."""
    question = QUESTIONS.get(getattr(args, "command", ""), lambda _: None)(args)
    if question is None:
        yield
        return
    asking = Asking(question)
    _asked[id(args)] = asking
    try:
        yield
    finally:
        _asked.pop(id(args), None)
        asking.wait()


def answer(args: argparse.Namespace) -> Pixels:
    """What the terminal answered the question of ``args.command``: from the thread
    :func:`started` began, or asked now."""
    asking = _asked.pop(id(args), None)
    if asking is not None:
        return asking.answer()
    question = QUESTIONS[args.command](args)
    if question is None:
        raise ValueError(f"the command {args.command!r} asks the terminal nothing here")
    return question()


__all__ = [
    "QUESTIONS",
    "Asking",
    "answer",
    "render_question",
    "started",
    "to_terminal",
    "view_question",
]
