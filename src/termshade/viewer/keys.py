"""Decoding terminal input bytes into keys and mouse events.

Keys are strings: a printable character stands for itself (``"w"``, ``"+"``,
``" "``); special keys have upper-case names: ``"UP"``, ``"DOWN"``,
``"LEFT"``, ``"RIGHT"``, ``"ESC"``, ``"CTRL_C"``, ``"ENTER"``. Mouse reports
(SGR form, ``ESC[<b;x;yM``/``m``, see :data:`termshade.output.ansi.MOUSE_DRAG_ON`)
become :class:`Mouse` events. Unknown escape sequences are dropped.

A lone ``ESC`` is ambiguous (the Esc key, or the start of a sequence whose
rest has not arrived yet), so :class:`InputDecoder` holds it back until
:meth:`InputDecoder.flush` is called after a short quiet time.
"""

from __future__ import annotations

import re

from termshade.classcache import dataclass

ESC_TIMEOUT = 0.05
"""Seconds of quiet after which a held-back ``ESC`` is the Esc key."""


@dataclass(frozen=True)
class Mouse:
    """A mouse report.

    Attributes
    ----------
    kind : {"press", "drag", "release"}
    button : int
        0 left, 1 middle, 2 right (64/65: wheel up/down, as ``press``).
    x, y : int
        0-based cell column and row.
    """

    kind: str
    button: int
    x: int
    y: int


Key = str | Mouse

_CSI_KEYS = {b"A": "UP", b"B": "DOWN", b"C": "RIGHT", b"D": "LEFT"}
_SGR_MOUSE = re.compile(rb"\x1b\[<(\d+);(\d+);(\d+)([Mm])")
_CSI = re.compile(rb"\x1b\[[0-9;?<>]*[\x40-\x7e]")
_SS3 = re.compile(rb"\x1bO[\x40-\x7e]")


def _mouse(match: re.Match[bytes]) -> Mouse:
    code, x, y, final = int(match[1]), int(match[2]) - 1, int(match[3]) - 1, match[4]
    button = code & 0b11000011  # keep button bits and the wheel flag (64)
    if final == b"m":
        return Mouse("release", button, x, y)
    return Mouse("drag" if code & 32 else "press", button, x, y)


def _escape(data: bytes, i: int) -> tuple[Key | None, int] | None:
    """Decode the escape sequence at ``data[i]``; None when it is incomplete."""
    rest = data[i:]
    if len(rest) == 1:
        return None
    m = _SGR_MOUSE.match(rest)
    if m:
        return _mouse(m), i + m.end()
    m = _CSI.match(rest) or _SS3.match(rest)
    if m:
        return _CSI_KEYS.get(m[0][-1:]), i + m.end()
    if rest[1:2] in (b"[", b"O") and len(rest) < 16 and not re.search(rb"[\x40-\x7e]", rest[2:]):
        return None  # a sequence still arriving
    return "ESC", i + 1  # Esc, then whatever follows


def decode(data: bytes) -> tuple[list[Key], bytes]:
    """Split ``data`` into keys.

    Returns
    -------
    keys : list of Key
    rest : bytes
        An incomplete escape sequence at the end, to be prefixed to the next
        input (or flushed as Esc).
    """
    keys: list[Key] = []
    i = 0
    while i < len(data):
        byte = data[i]
        if byte == 0x1B:
            got = _escape(data, i)
            if got is None:
                return keys, data[i:]
            key, i = got
            if key is not None:
                keys.append(key)
            continue
        if byte == 0x03:
            keys.append("CTRL_C")
        elif byte in (0x0D, 0x0A):
            keys.append("ENTER")
        elif 0x20 <= byte < 0x7F:
            keys.append(chr(byte))
        i += 1
    return keys, b""


class InputDecoder:
    """Stateful :func:`decode` over chunks of input."""

    def __init__(self) -> None:
        self.pending = b""

    def feed(self, data: bytes) -> list[Key]:
        """Keys completed by ``data``."""
        keys, self.pending = decode(self.pending + data)
        return keys

    def flush(self) -> list[Key]:
        """After a quiet time: a held-back ``ESC`` is the Esc key."""
        if not self.pending:
            return []
        data, self.pending = self.pending, b""
        keys, _ = decode(data[1:])  # pending always starts with ESC
        return ["ESC"] + keys
