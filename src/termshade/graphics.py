"""Which pixel protocol the terminal speaks, and its cells' size in pixels.

:func:`probe` asks the terminal once, only when standard input and output are
both the terminal: the kitty graphics query (``a=q``), the window and cell
size in pixels (``CSI 14 t``, ``CSI 16 t``), the sixel colour registers and
geometry (XTSMGRAPHICS, ``CSI ? 1 ; 1 ; 0 S`` and ``CSI ? 2 ; 1 ; 0 S``),
truecolor (XTGETTCAP ``RGB``), the background colour (``OSC 11 ; ?``) and, on a
local terminal, whether kitty can read frames from shared memory (a second
kitty query with ``t=s``), then
Primary Device Attributes (``CSI c``, DA1) as the sentinel: terminals answer in
order, so once DA1's answer is in, every answer that is coming is in. DA1
itself says sixel (attribute 4). The wait ends at the sentinel or after
:data:`TIMEOUT`; every byte read in between is parsed (:func:`parse`) and
bytes that are not an answer are given back as the user's typing, so nothing
leaks into the shell.

:func:`choose` turns the answers and the environment into a protocol
(``TERMSHADE_PIXELS`` and ``--pixels`` override ``auto``). Inside tmux,
images need ``allow-passthrough on`` and go to the outer terminal, which tmux
does not let us ask: kitty is assumed there when tmux runs inside kitty
(``KITTY_WINDOW_ID``), sixel when tmux itself says it has it (DA1 attribute 4,
tmux 3.4 built with sixel), else glyphs.
"""

from __future__ import annotations

import contextlib
import fcntl
import itertools
import os
import re
import select
import struct
import termios
import time
from collections.abc import Callable, Mapping

from termshade.classcache import dataclass
from termshade.errors import UsageError
from termshade.output import kitty
from termshade.output.kinds import PROTOCOLS

CHOICES = ("auto", *PROTOCOLS, "off")
"""Values of ``--pixels`` and ``TERMSHADE_PIXELS``."""

TIMEOUT = 0.3
"""Seconds to wait for the answers (a terminal that answers DA1 does so in a
few milliseconds, locally or over SSH on a near network)."""

CELL_DEFAULT = (10, 20)
"""Cell size in pixels when the terminal does not tell."""

DA1 = b"\x1b[c"
QUERIES = (
    kitty.QUERY
    + b"\x1b[14t"
    + b"\x1b[16t"
    + b"\x1b[?1;1;0S"
    + b"\x1b[?2;1;0S"
    + b"\x1bP+q524742\x1b\\"  # XTGETTCAP "RGB"
    + b"\x1b]11;?\x1b\\"
)
"""Everything :func:`probe` asks, before the :data:`DA1` sentinel."""


@dataclass(frozen=True)
class Answers:
    """What a terminal said about itself (None: it did not say).

    Attributes
    ----------
    answered : bool
        The DA1 sentinel came back.
    kitty : bool
        It answered the kitty graphics query with OK.
    shm : bool
        It read a frame from shared memory (the second kitty query).
    sixel : bool
        DA1 lists attribute 4.
    window, cell : (width, height) pixels or None
    registers : int or None
        Sixel colour registers (XTSMGRAPHICS).
    geometry : (width, height) or None
        Largest sixel image (XTSMGRAPHICS).
    rgb : bool
        XTGETTCAP reports ``RGB`` (direct colour).
    background : (r, g, b) 8-bit or None
        The default background colour (OSC 11).
    """

    answered: bool = False
    kitty: bool = False
    shm: bool = False
    sixel: bool = False
    window: tuple[int, int] | None = None
    cell: tuple[int, int] | None = None
    registers: int | None = None
    geometry: tuple[int, int] | None = None
    rgb: bool = False
    background: tuple[int, int, int] | None = None


_ANSWERS = re.compile(
    rb"\x1b_G([^\x1b]*)\x1b\\"  # kitty
    rb"|\x1b\[\?([0-9;]*)c"  # DA1
    rb"|\x1b\[(4|6);(\d+);(\d+)t"  # window / cell pixels
    rb"|\x1b\[\?([12]);(\d+);(\d+)(?:;(\d+))?S"  # XTSMGRAPHICS
    rb"|\x1bP([01])\+r([0-9A-Fa-f]*)(?:=[0-9A-Fa-f]*)?\x1b\\"  # XTGETTCAP
    rb"|\x1b\]11;rgb:([0-9A-Fa-f]+)/([0-9A-Fa-f]+)/([0-9A-Fa-f]+)(?:\x1b\\|\x07)"  # OSC 11
)


def _channel(hex_digits: bytes) -> int:
    """An X11 colour channel of 1-4 hex digits as 8 bits."""
    value = int(hex_digits, 16)
    return round(value * 255 / ((1 << (4 * len(hex_digits))) - 1))


def parse(data: bytes) -> tuple[Answers, bytes]:
    """The answers in ``data``, and the bytes that are none (the user's typing).

    Examples
    --------
    >>> parse(b"\\x1b_Gi=31;OK\\x1b\\\\\\x1b[?62;4;22c")[0].sixel
    True
    """
    found: dict[str, object] = {}
    rest = []
    pos = 0
    for m in _ANSWERS.finditer(data):
        rest.append(data[pos : m.start()])
        pos = m.end()
        g = m.groups()
        if g[0] is not None:
            ok = g[0].endswith(b";OK")
            if g[0].startswith(b"i=31;"):
                found["kitty"] = ok
            elif g[0].startswith(b"i=32;"):
                found["shm"] = ok
        elif g[1] is not None:
            found["answered"] = True
            found["sixel"] = b"4" in g[1].split(b";")[1:]
        elif g[2] is not None:
            size = (int(g[4]), int(g[3]))  # the answers give height first
            found["window" if g[2] == b"4" else "cell"] = size if min(size) > 0 else None
        elif g[5] is not None and g[6] == b"0":  # status 0: success
            if g[5] == b"1":
                found["registers"] = int(g[7])
            elif g[8] is not None:
                found["geometry"] = (int(g[7]), int(g[8]))
        elif g[9] is not None:
            found["rgb"] = g[9] == b"1" and bytes.fromhex(g[10].decode()) == b"RGB"
        elif g[11] is not None:
            found["background"] = tuple(_channel(x) for x in g[11:14])
    rest.append(data[pos:])
    return Answers(**found), b"".join(rest)  # type: ignore[arg-type]


def probe(
    in_fd: int = 0, out_fd: int = 1, timeout: float = TIMEOUT, extra: bytes = b""
) -> tuple[Answers, bytes]:
    """Ask the terminal (see the module docstring); (answers, the user's typing).

    Both descriptors must be the terminal. Input is read without echo or line
    editing while asking; the terminal's mode is restored after. ``extra`` is
    asked too, before the sentinel.
    """
    saved = termios.tcgetattr(in_fd)
    quiet = list(saved)
    quiet[3] &= ~(termios.ECHO | termios.ICANON)
    quiet[6] = list(saved[6])
    quiet[6][termios.VMIN] = 0
    quiet[6][termios.VTIME] = 0
    data = b""
    try:
        termios.tcsetattr(in_fd, termios.TCSANOW, quiet)
        os.write(out_fd, QUERIES + extra + DA1)
        end = time.monotonic() + timeout
        while (left := end - time.monotonic()) > 0:
            ready, _, _ = select.select([in_fd], [], [], left)
            if not ready:
                break
            chunk = os.read(in_fd, 4096)
            if not chunk:
                break
            data += chunk
            if re.search(rb"\x1b\[\?[0-9;]*c", data):
                break
    finally:
        termios.tcsetattr(in_fd, termios.TCSANOW, saved)
    return parse(data)


SHM_DIR = "/dev/shm"
"""Where Linux keeps POSIX shared-memory objects (``shm_open`` names)."""

_SERIAL = itertools.count()


def shm_name() -> str:
    """A new shared-memory object name of this process (``/termshade-PID-N``)."""
    return f"/termshade-{os.getpid()}-{next(_SERIAL)}"


def write_shm(data: bytes, name: str | None = None) -> str:
    """Put ``data`` into a new POSIX shared-memory object and return its name; the
    terminal reads it and removes it (kitty ``t=s``)."""
    name = name or shm_name()
    fd = os.open(SHM_DIR + name, os.O_CREAT | os.O_EXCL | os.O_RDWR, 0o600)
    try:
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view) :]
    finally:
        os.close(fd)
    return name


def local(env: Mapping[str, str]) -> bool:
    """Whether the terminal runs on this machine (no SSH session in between) and
    shared memory is there to hand it frames."""
    remote = any(env.get(k) for k in ("SSH_CONNECTION", "SSH_CLIENT", "SSH_TTY"))
    return not remote and os.path.isdir(SHM_DIR)


SHM_QUERY_ID = 32
"""Image id of the shared-memory query (kitty answers ``i=32;OK`` when it could read it)."""


def shm_query() -> tuple[bytes, str] | None:
    """The kitty query that checks shared-memory transmission, and the object's name
    (to remove when the terminal did not); None when no object can be made."""
    try:
        name = write_shm(b"\0\0\0")
    except OSError:
        return None
    keys = {"i": SHM_QUERY_ID, "s": 1, "v": 1, "a": "q", "t": "s", "f": 24, "S": 3}
    return kitty.command(keys, name.encode()), name


def window_pixels(fd: int) -> tuple[int, int, int, int] | None:
    """(cols, rows, width, height) from ``TIOCGWINSZ``; None when it has no pixels."""
    try:
        rows, cols, width, height = struct.unpack(
            "HHHH", fcntl.ioctl(fd, termios.TIOCGWINSZ, b"\0" * 8)
        )
    except OSError:
        return None
    return (cols, rows, width, height) if cols and rows and width and height else None


def cell_pixels(fd: int, answers: Answers | None = None) -> tuple[int, int]:
    """(width, height) of a cell in pixels: from ``TIOCGWINSZ``, else the answers
    (cell size, or window size / cells), else :data:`CELL_DEFAULT`."""
    win = window_pixels(fd)
    if win is not None:
        cols, rows, width, height = win
        return max(width // cols, 1), max(height // rows, 1)
    if answers is not None and answers.cell is not None:
        return answers.cell
    if answers is not None and answers.window is not None:
        with contextlib.suppress(OSError):
            size = os.get_terminal_size(fd)
            return (
                max(answers.window[0] // size.columns, 1),
                max(answers.window[1] // size.lines, 1),
            )
    return CELL_DEFAULT


def requested(value: str | None, env: Mapping[str, str]) -> str:
    """The protocol asked for: ``--pixels``, else ``TERMSHADE_PIXELS``, else ``auto``.

    Raises
    ------
    UsageError
        ``TERMSHADE_PIXELS`` holds something else than :data:`CHOICES`.
    """
    if value:
        return value
    named = env.get("TERMSHADE_PIXELS", "").strip().lower()
    if named and named not in CHOICES:
        raise UsageError(f"TERMSHADE_PIXELS={named}: expected one of {', '.join(CHOICES)}")
    return named or "auto"


def iterm_like(env: Mapping[str, str]) -> bool:
    """The environment names a terminal that shows iTerm2 images and no kitty or
    sixel we could ask about (iTerm2, mintty)."""
    program = env.get("TERM_PROGRAM", "") or env.get("LC_TERMINAL", "")
    return program in ("iTerm.app", "iTerm2", "mintty") or env.get("TERM", "") == "mintty"


def in_tmux(env: Mapping[str, str]) -> bool:
    """Running inside tmux."""
    return bool(env.get("TMUX"))


def told_background(pixels: Pixels, env: Mapping[str, str]) -> tuple[float, float, float] | None:
    """The background colour the terminal told (OSC 11), as three values in [0, 1], or
    None: no answer, or inside tmux (which answers for itself, not for the terminal
    it runs in)."""
    if pixels.background is None or in_tmux(env):
        return None
    r, g, b = (v / 255 for v in pixels.background)
    return (r, g, b)


def _tmux(*args: str, timeout: float = 1.0) -> str:
    """What a tmux command prints on standard output ("" when tmux cannot be asked; what
    came within ``timeout`` seconds, the command then killed). Started by
    ``os.posix_spawnp``: :mod:`subprocess` would be imported for it (with selectors and
    signal, 2-3 ms on the thread that asks the terminal while the scene loads)."""
    try:
        r, w = os.pipe()  # both close on exec; the child's standard output is a dup of w
    except OSError:
        return ""
    try:
        try:
            pid = os.posix_spawnp(
                "tmux",
                ["tmux", *args],
                os.environ,
                file_actions=[
                    (os.POSIX_SPAWN_OPEN, 0, os.devnull, os.O_RDONLY, 0),
                    (os.POSIX_SPAWN_DUP2, w, 1),
                    (os.POSIX_SPAWN_OPEN, 2, os.devnull, os.O_WRONLY, 0),
                ],
            )
        except OSError:
            return ""
        os.close(w)
        w = -1
        data, done = b"", False
        end = time.monotonic() + timeout
        while not done and (left := end - time.monotonic()) > 0:
            if not select.select([r], [], [], left)[0]:
                break
            chunk = os.read(r, 65536)
            data, done = data + chunk, not chunk
        if not done:
            with contextlib.suppress(OSError):
                os.kill(pid, 9)  # SIGKILL
        with contextlib.suppress(OSError):
            os.waitpid(pid, 0)
        return data.decode("utf-8", "replace") if done else ""
    finally:
        os.close(r)
        if w >= 0:
            os.close(w)


def tmux_passthrough() -> bool:
    """Whether this tmux pane lets escape sequences through (``allow-passthrough``)."""
    out = _tmux("show", "-Apv", "allow-passthrough")
    return any(v.strip() in ("on", "all") for v in out.splitlines())


def tmux_rgb() -> bool:
    """Whether tmux says its client (the outer terminal) has direct colour: ``RGB``
    among ``#{client_termfeatures}`` (tmux 3.2+, from the terminal's Tc/RGB
    capability or ``terminal-features``)."""
    return "RGB" in _tmux("display", "-p", "#{client_termfeatures}").strip().split(",")


def asks_colour(depth: str | int | None, color: str, env: Mapping[str, str]) -> bool:
    """Whether a front end asks the terminal if it has direct colour (``detect``'s
    ``colour``): no depth given, colour not off, and ``COLORTERM`` does not say truecolor."""
    return depth is None and color != "never" and not truecolor_named(env)


def truecolor_named(env: Mapping[str, str]) -> bool:
    """``COLORTERM`` says truecolor (the way most terminals tell)."""
    return env.get("COLORTERM", "").strip().lower() in ("truecolor", "24bit")


def choose(
    answers: Answers, env: Mapping[str, str], passthrough: bool | Callable[[], bool] = False
) -> tuple[str, bool]:
    """The protocol ``auto`` picks, and whether it goes through tmux's passthrough.

    ``passthrough``: whether tmux lets escape sequences through, or a function that asks
    it (called only where the answer matters: inside tmux, with kitty outside).
    Returns ("", False) for glyphs.
    """
    if in_tmux(env):
        if answers.sixel:
            return "sixel", False  # tmux draws sixel itself
        if env.get("KITTY_WINDOW_ID") and (passthrough() if callable(passthrough) else passthrough):
            return "kitty", True
        return "", False
    if answers.kitty:
        return "kitty", False
    if iterm_like(env):
        return "iterm", False
    if answers.sixel:
        return "sixel", False
    return "", False


@dataclass(frozen=True)
class Pixels:
    """What a session learnt of its terminal: the pixel protocol ("" for glyphs) and
    its terms, direct colour (``rgb``) and the keys typed while it asked (``typed``)."""

    protocol: str = ""
    tmux: bool = False
    cell: tuple[int, int] = CELL_DEFAULT
    registers: int = 256
    background: tuple[int, int, int] | None = None
    rgb: bool = False
    typed: bytes = b""
    geometry: tuple[int, int] | None = None
    shm: bool = False
    dropped: str = ""
    """A protocol asked for by name that this terminal would not show (kitty in a tmux
    pane that does not pass it through): glyphs instead, and a front end says so
    (:func:`dropped_note`)."""

    def label(self) -> str:
        """What the status line says: ``kitty``, ``kitty shm``, ``kitty via tmux``,
        ``sixel``, ``iterm`` ("" for glyphs)."""
        if not self.protocol:
            return ""
        how = " shm" if self.writer() is not None else " via tmux" if self.tmux else ""
        return self.protocol + how

    def writer(self) -> Callable[[bytes], str] | None:
        """How frames reach the terminal other than in the escape stream: kitty
        frames through shared memory when the terminal read the test object."""
        return write_shm if self.protocol == "kitty" and self.shm and not self.tmux else None

    def fit(self, width: int, height: int) -> tuple[int, int]:
        """(width, height) within the largest sixel image the terminal takes (sixel
        only; xterm reports its window's size and cuts off what lies beyond)."""
        if self.protocol != "sixel" or self.geometry is None:
            return width, height
        return min(width, self.geometry[0]), min(height, self.geometry[1])


def detect(
    value: str | None,
    env: Mapping[str, str],
    in_fd: int = 0,
    out_fd: int = 1,
    colour: bool = False,
) -> Pixels:
    """The pixel output for ``--pixels value`` on the terminal ``in_fd``/``out_fd``,
    and (``colour``) whether it has direct colour though ``COLORTERM`` does not say.

    ``off`` asks the terminal only for ``colour``. A protocol named explicitly is
    used as it is (the terminal is still asked for its cell size and registers).
    Nothing is asked unless both descriptors are terminals: then only an explicit
    protocol gives pixels. Direct colour (:attr:`Pixels.rgb`): inside tmux what
    tmux says of its client (:func:`tmux_rgb`), else the terminal's XTGETTCAP
    answer for ``RGB``.
    """
    want = requested(value, env)
    tty = os.isatty(in_fd) and os.isatty(out_fd) and env.get("TERM", "") != "dumb"
    if want == "off" and not (colour and tty):
        return Pixels()
    if not tty:
        return Pixels(protocol="" if want in ("auto", "off") else want)
    if want == "off" and in_tmux(env):
        return Pixels(rgb=tmux_rgb())
    query = shm_query() if local(env) and not in_tmux(env) else None
    answers, typed = probe(in_fd, out_fd, extra=query[0] if query else b"")
    if query is not None:
        with contextlib.suppress(OSError):  # a terminal that read it removed it
            os.unlink(SHM_DIR + query[1])
    if want == "off":
        protocol, tmux = "", False
    elif want == "auto":
        protocol, tmux = choose(answers, env, tmux_passthrough)
    else:
        protocol, tmux = want, in_tmux(env) and want == "kitty" and tmux_passthrough()
    dropped = ""
    if protocol == "kitty" and in_tmux(env) and not tmux:  # tmux would swallow every frame
        protocol, dropped = "", "kitty"
    registers = answers.registers or 256
    return Pixels(
        protocol=protocol,
        tmux=tmux,
        cell=cell_pixels(out_fd, answers),
        registers=min(max(registers, 2), 256),
        background=answers.background,
        rgb=tmux_rgb() if colour and in_tmux(env) else answers.rgb,
        typed=typed,
        geometry=answers.geometry,
        shm=answers.shm,
        dropped=dropped,
    )


def dropped_note(pixels: Pixels) -> str:
    """The warning for a protocol that was asked for and dropped ("" when none was)."""
    if not pixels.dropped:
        return ""
    return (
        f"termshade: warning: --pixels {pixels.dropped}: this tmux pane does not let its "
        "images through (tmux set -g allow-passthrough on); drawing glyphs"
    )
