"""User-facing errors: one line, ``FILE:LINE: what is wrong``, exit status 2."""

from __future__ import annotations

import os


def bound_text(x: float) -> str:
    """A bound as the messages, the help and the docs write it: ``16384``, ``0.5``,
    ``1e6``, ``-1e300`` (``%g`` with the exponent's sign and zeros dropped)."""
    text = f"{x:g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


class TermshadeError(Exception):
    """An error caused by the user's input (file, option, scene), not by a bug.

    Parameters
    ----------
    message : str
        What is wrong, in lower case, without a trailing full stop.
    path : str or os.PathLike, optional
        The file the error is in.
    line : int, optional
        1-based line number in ``path`` where the error applies.
    """

    def __init__(
        self, message: str, path: str | os.PathLike[str] | None = None, line: int | None = None
    ) -> None:
        self.message = message
        self.path = None if path is None else os.fspath(path)
        self.line = line
        super().__init__(self.location_message())

    def location_message(self) -> str:
        """The message with its location prefix, e.g. ``a.obj:12: bad face``."""
        if self.path is None:
            return self.message
        if self.line is None:
            return f"{self.path}: {self.message}"
        return f"{self.path}:{self.line}: {self.message}"


class MeshError(TermshadeError):
    """A mesh file that cannot be read: missing, malformed, or empty."""


class SceneError(TermshadeError):
    """A scene file or scene value that is invalid."""

    key: str | None = None
    """The dotted key the error is about (``camera.fov``, ``lights[1].color``), if any."""


class UsageError(TermshadeError):
    """A bad command-line option or argument."""
