"""The one place that writes escape sequences.

Frames (:class:`~termshade.output.cells.Cells`) are encoded to bytes for a
terminal: :func:`encode_full` draws every cell, :func:`encode_diff` only the
cells that differ from the previous frame. :func:`encode_text` is the plain
text form for pipes and files.

Encoding rules
--------------
* Every encoding that draws anything starts with ``ESC[0m`` (a known,
  default style) and ends with ``ESC[0m``; an empty diff is ``b""``.
* Positioning: CUP ``ESC[row;colH`` (1-based). A full frame starts every row
  with ``ESC[row;1H``. A diff moves to each run of changed cells; within a
  row, after a drawn cell, a gap of unchanged cells is skipped with CUF
  ``ESC[nC``. After the last column the cursor is taken as unknown (pending
  wrap), so the next cell is positioned with CUP.
* SGR is written only when the style differs from the current one, and only
  the part that changed (fg, bg or both in one sequence): truecolor
  ``38;2;r;g;b`` / ``48;2;r;g;b``, 256 ``38;5;n`` / ``48;5;n``, 16
  ``30-37``/``90-97`` and ``40-47``/``100-107``; default ``39`` / ``49``. At
  depth 0 no colour SGR is written (every cell is drawn in the default
  colours).
* A diff compares cells as they are displayed at the given depth: two
  colours that reduce to the same 256-colour index are the same.

The per-cell loop is a numba kernel writing into a preallocated buffer.
"""

from __future__ import annotations

import numpy as np

from termshade import kernels
from termshade.jit import njit
from termshade.plain.ansi import sgr_part

from .cells import Cells
from .color import TRUECOLOR, normalize_depth, rgb_to_16, rgb_to_256

ESC = b"\x1b"
CSI = b"\x1b["
RESET = b"\x1b[0m"
SYNC_BEGIN = b"\x1b[?2026h"
SYNC_END = b"\x1b[?2026l"
ALT_SCREEN_ON = b"\x1b[?1049h"
ALT_SCREEN_OFF = b"\x1b[?1049l"
CURSOR_HIDE = b"\x1b[?25l"
CURSOR_SHOW = b"\x1b[?25h"
CLEAR_SCREEN = b"\x1b[2J"
HOME = b"\x1b[H"
MOUSE_DRAG_ON = b"\x1b[?1002h\x1b[?1006h"
"""Report button presses, releases and drags (1002) in SGR form (1006):
``ESC[<b;x;yM`` on press and motion, ``ESC[<b;x;ym`` on release."""
MOUSE_DRAG_OFF = b"\x1b[?1006l\x1b[?1002l"
ERASE_LINE = b"\x1b[2K"

# Lower-case aliases, as named in the design notes.
sync_begin = SYNC_BEGIN
sync_end = SYNC_END

_DEFAULT = -1  # style code: the terminal's default colour

_KIND_NONE, _KIND_16, _KIND_256, _KIND_TRUE = 0, 1, 2, 3

# Decimal digits of 0..255 (left-aligned in 3 bytes, padded) and their lengths.
_DIGITS = np.array([[ord(ch) for ch in f"{i:<3}"] for i in range(256)], dtype=np.uint8)
_NDIGITS = np.array([len(str(i)) for i in range(256)], dtype=np.int64)

_BYTES_PER_CELL = 64  # CUP (<= 14) + SGR (<= 38) + UTF-8 (<= 4), rounded up
_SLACK = 64


def wrap_frame(payload: bytes) -> bytes:
    """Bracket an encoded frame with synchronized-update begin and end."""
    return SYNC_BEGIN + payload + SYNC_END if payload else b""


def cursor_to(row: int, col: int) -> bytes:
    """CUP to a 0-based ``(row, col)``."""
    return b"\x1b[%d;%dH" % (row + 1, col + 1)


def _depth_kind(depth: int | str) -> int:
    d = normalize_depth(depth)
    return {0: _KIND_NONE, 16: _KIND_16, 256: _KIND_256, TRUECOLOR: _KIND_TRUE}[d]


@njit(cache=True)
def _pack_kernel(rgb, present, out):
    """0xRRGGBB of each (N, 3) row where present, else -1."""
    for i in range(out.size):
        if present[i]:
            out[i] = (np.int32(rgb[i, 0]) << 16) | (np.int32(rgb[i, 1]) << 8) | rgb[i, 2]
        else:
            out[i] = -1


def style_codes(rgb: np.ndarray, present: np.ndarray, kind: int) -> np.ndarray:
    """Per-cell colour code at a depth: what the kernel writes.

    Parameters
    ----------
    rgb : numpy.ndarray, shape (rows, cols, 3), uint8
    present : numpy.ndarray, shape (rows, cols), bool
        False gives the default colour.
    kind : int
        Depth kind (none, 16, 256, truecolor).

    Returns
    -------
    numpy.ndarray, shape (rows, cols), int32
        -1 for default; otherwise 0xRRGGBB (truecolor) or the palette index.
    """
    if kind == _KIND_NONE:
        return np.full(present.shape, _DEFAULT, np.int32)
    if kind == _KIND_TRUE:
        out = np.empty(present.shape, np.int32)
        kernels.pick(_pack_kernel, "ansi:pack_kernel")(
            np.ascontiguousarray(rgb, np.uint8).reshape(-1, 3),
            np.ascontiguousarray(present, bool).reshape(-1),
            out.reshape(-1),
        )
        return out
    code = rgb_to_256(rgb) if kind == _KIND_256 else rgb_to_16(rgb)
    return np.where(present, code.astype(np.int32), np.int32(_DEFAULT))


@njit(cache=True, inline="always")
def _put_u8(buf, n, v, digits, ndigits):
    """Decimal of 0..255: write 3 bytes, keep as many as there are digits."""
    buf[n] = digits[v, 0]
    buf[n + 1] = digits[v, 1]
    buf[n + 2] = digits[v, 2]
    return n + ndigits[v]


@njit(cache=True)
def _put_int(buf, n, v):
    """Decimal of a non-negative int of any size."""
    if v == 0:
        buf[n] = 48
        return n + 1
    start = n
    while v > 0:
        buf[n] = 48 + v % 10
        v //= 10
        n += 1
    i, j = start, n - 1
    while i < j:
        t = buf[i]
        buf[i] = buf[j]
        buf[j] = t
        i += 1
        j -= 1
    return n


@njit(cache=True, inline="always")
def _put_utf8(buf, n, cp):
    if cp < 0x80:
        buf[n] = cp
        return n + 1
    if cp < 0x800:
        buf[n] = 0xC0 | (cp >> 6)
        buf[n + 1] = 0x80 | (cp & 0x3F)
        return n + 2
    if cp < 0x10000:
        buf[n] = 0xE0 | (cp >> 12)
        buf[n + 1] = 0x80 | ((cp >> 6) & 0x3F)
        buf[n + 2] = 0x80 | (cp & 0x3F)
        return n + 3
    buf[n] = 0xF0 | (cp >> 18)
    buf[n + 1] = 0x80 | ((cp >> 12) & 0x3F)
    buf[n + 2] = 0x80 | ((cp >> 6) & 0x3F)
    buf[n + 3] = 0x80 | (cp & 0x3F)
    return n + 4


@njit(cache=True, inline="always")
def _put_color(buf, n, code, is_bg, kind, digits, ndigits):
    """One SGR colour part (without separators), e.g. ``38;2;1;2;3`` or ``49``."""
    if code < 0:
        buf[n] = 52 if is_bg else 51  # '4' / '3'
        buf[n + 1] = 57  # '9'
        return n + 2
    if kind == 3:  # truecolor
        buf[n] = 52 if is_bg else 51
        buf[n + 1] = 56  # '8'
        buf[n + 2] = 59  # ';'
        buf[n + 3] = 50  # '2'
        buf[n + 4] = 59
        n = _put_u8(buf, n + 5, (code >> 16) & 0xFF, digits, ndigits)
        buf[n] = 59
        n = _put_u8(buf, n + 1, (code >> 8) & 0xFF, digits, ndigits)
        buf[n] = 59
        return _put_u8(buf, n + 1, code & 0xFF, digits, ndigits)
    if kind == 2:  # 256
        buf[n] = 52 if is_bg else 51
        buf[n + 1] = 56
        buf[n + 2] = 59
        buf[n + 3] = 53  # '5'
        buf[n + 4] = 59
        return _put_u8(buf, n + 5, code, digits, ndigits)
    # 16 colours: 30-37 / 90-97 fg, 40-47 / 100-107 bg
    if code < 8:
        return _put_u8(buf, n, (40 if is_bg else 30) + code, digits, ndigits)
    return _put_u8(buf, n, (100 if is_bg else 90) + code - 8, digits, ndigits)


@njit(cache=True)
def _encode_kernel(chars, fgc, bgc, changed, kind, digits, ndigits, buf):
    """Write the changed cells to ``buf``; return the number of bytes used.

    Parameters
    ----------
    chars : uint32 (rows, cols)
    fgc, bgc : int32 (rows, cols)
        Style codes (-1 = default), see :func:`style_codes`.
    changed : bool (rows, cols)
        Cells to draw.
    kind : int
        0 none, 1 16, 2 256, 3 truecolor.
    digits : uint8 (256, 3), ndigits : int64 (256,)
    buf : uint8 (>= 64 * rows * cols + 64,)
    """
    rows, cols = chars.shape
    n = 0
    cur_fg = -1
    cur_bg = -1
    any_drawn = False
    for r in range(rows):
        cur_col = -2  # unknown at the start of every row
        for c in range(cols):
            if not changed[r, c]:
                continue
            if not any_drawn:
                any_drawn = True  # ESC[0m: known default style
                buf[n] = 27
                buf[n + 1] = 91
                buf[n + 2] = 48
                buf[n + 3] = 109
                n += 4
            if cur_col != c:
                buf[n] = 27
                buf[n + 1] = 91
                n += 2
                if cur_col >= 0:  # CUF within the row
                    gap = c - cur_col
                    if gap > 1:
                        n = _put_int(buf, n, gap)
                    buf[n] = 67  # 'C'
                    n += 1
                else:  # CUP
                    n = _put_int(buf, n, r + 1)
                    buf[n] = 59
                    n = _put_int(buf, n + 1, c + 1)
                    buf[n] = 72  # 'H'
                    n += 1
            f = fgc[r, c]
            b = bgc[r, c]
            if kind != 0 and (f != cur_fg or b != cur_bg):
                buf[n] = 27
                buf[n + 1] = 91
                n += 2
                if f != cur_fg:
                    n = _put_color(buf, n, f, False, kind, digits, ndigits)
                    if b != cur_bg:
                        buf[n] = 59
                        n += 1
                if b != cur_bg:
                    n = _put_color(buf, n, b, True, kind, digits, ndigits)
                buf[n] = 109  # 'm'
                n += 1
                cur_fg = f
                cur_bg = b
            n = _put_utf8(buf, n, chars[r, c])
            cur_col = c + 1 if c + 1 < cols else -2
    if any_drawn:
        buf[n] = 27
        buf[n + 1] = 91
        buf[n + 2] = 48
        buf[n + 3] = 109
        n += 4
    return n


def _codes(cells: Cells, kind: int) -> tuple[np.ndarray, np.ndarray]:
    return (style_codes(cells.fg, cells.has_fg, kind), style_codes(cells.bg, cells.has_bg, kind))


def _run_kernel(
    cells: Cells, fgc: np.ndarray, bgc: np.ndarray, changed: np.ndarray, kind: int
) -> bytes:
    rows, cols = cells.shape
    buf = np.empty(_BYTES_PER_CELL * rows * cols + _SLACK, dtype=np.uint8)
    encode = kernels.pick(_encode_kernel, "ansi:encode_kernel")
    n = encode(cells.chars, fgc, bgc, changed, kind, _DIGITS, _NDIGITS, buf)
    return buf[:n].tobytes()


def encode_full(cells: Cells, depth: int | str) -> bytes:
    """Encode every cell of a frame.

    Parameters
    ----------
    cells : Cells
    depth : {0, 16, 256, 16777216, "truecolor"}
        Colour depth (see :class:`~termshade.output.color.ColorChoice`).

    Returns
    -------
    bytes
        ``ESC[0m``, each row as ``ESC[row;1H`` + SGR changes + UTF-8 text,
        then ``ESC[0m``. Empty for a grid without cells.
    """
    kind = _depth_kind(depth)
    fgc, bgc = _codes(cells, kind)
    return _run_kernel(cells, fgc, bgc, np.ones(cells.shape, dtype=bool), kind)


def encode_diff(prev: Cells | None, cells: Cells, depth: int | str) -> bytes:
    """Encode only the cells that changed since ``prev``.

    Parameters
    ----------
    prev : Cells or None
        The frame on screen, as drawn at the same ``depth``. None, or a
        different shape, gives a full frame (:func:`encode_full`).
    cells : Cells
        The new frame.
    depth : {0, 16, 256, 16777216, "truecolor"}

    Returns
    -------
    bytes
        ``b""`` when nothing changed.
    """
    if prev is None or prev.shape != cells.shape:
        return encode_full(cells, depth)
    kind = _depth_kind(depth)
    fgc, bgc = _codes(cells, kind)
    pfg, pbg = _codes(prev, kind)
    changed = (cells.chars != prev.chars) | (fgc != pfg) | (bgc != pbg)
    return _run_kernel(cells, fgc, bgc, changed, kind)


def encode_text(cells: Cells) -> str:
    """Plain text of a frame, no escape codes (for pipes and files).

    Rows are joined by ``"\\n"``; trailing spaces of each row are stripped
    (they are background) and there is no final newline. Rows are never
    dropped, so the picture keeps its height.

    Parameters
    ----------
    cells : Cells

    Returns
    -------
    str
    """
    return "\n".join(row.rstrip(" ") for row in cells.text())


def _line_end(chars: np.ndarray, fgc: np.ndarray, bgc: np.ndarray) -> int:
    """Columns up to the last one that is not a default-coloured space."""
    visible = (chars != 0x20) | (bgc >= 0)
    idx = np.flatnonzero(visible)
    return int(idx[-1]) + 1 if idx.size else 0


def encode_lines(cells: Cells, depth: int | str) -> bytes:
    """Encode a frame as lines of text with colour, for a scrolling terminal or a file.

    Unlike :func:`encode_full` no cursor positioning is used, so the frame
    prints at the cursor like text (``termshade render``, ``.ans`` files).

    Parameters
    ----------
    cells : Cells
    depth : {0, 16, 256, 16777216, "truecolor"}

    Returns
    -------
    bytes
        ``ESC[0m``, then the rows joined by ``"\\n"`` (no final newline). Within
        a row SGR is written only where the style changes (as in
        :func:`encode_full`); a row that ends in a non-default style ends
        with ``ESC[0m``, so every row starts in the default style. Trailing
        default-coloured spaces are left out. At depth 0 this is
        :func:`encode_text` with ``ESC[0m`` in front.
    """
    kind = _depth_kind(depth)
    fgc, bgc = _codes(cells, kind)
    parts_of: dict[tuple[int, bool], bytes] = {}  # each colour's SGR part, made once

    def part(code: int, is_bg: bool) -> bytes:
        found = parts_of.get((code, is_bg))
        if found is None:
            found = parts_of[(code, is_bg)] = sgr_part(code, is_bg, kind)
        return found

    rows = []
    for r in range(cells.shape[0]):
        end = _line_end(cells.chars[r], fgc[r], bgc[r])
        text = cells.chars[r, :end].astype("<u4").tobytes().decode("utf-32-le")
        if kind == _KIND_NONE:
            rows.append(text.encode("utf-8"))
            continue
        f_row, b_row = fgc[r, :end].tolist(), bgc[r, :end].tolist()
        # a run of cells in one style starts where the style differs from the cell before
        # (the row starts in the default style)
        f, b = fgc[r, :end], bgc[r, :end]
        change = np.ones(end, bool)
        if end:
            change[0] = f_row[0] != _DEFAULT or b_row[0] != _DEFAULT
            change[1:] = (f[1:] != f[:-1]) | (b[1:] != b[:-1])
        starts = np.flatnonzero(change).tolist()
        parts: list[bytes] = []
        cur_f, cur_b = _DEFAULT, _DEFAULT
        if not starts or starts[0] > 0:
            parts.append(text[: starts[0] if starts else end].encode("utf-8"))
        for i, at in enumerate(starts):
            fc, bc = f_row[at], b_row[at]
            sgr = [part(fc, False)] if fc != cur_f else []
            if bc != cur_b:
                sgr.append(part(bc, True))
            parts.append(CSI + b";".join(sgr) + b"m")
            cur_f, cur_b = fc, bc
            stop = starts[i + 1] if i + 1 < len(starts) else end
            parts.append(text[at:stop].encode("utf-8"))
        if (cur_f, cur_b) != (_DEFAULT, _DEFAULT):
            parts.append(RESET)
        rows.append(b"".join(parts))
    return RESET + b"\n".join(rows)
