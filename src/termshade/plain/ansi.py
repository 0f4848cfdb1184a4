"""Twins of the kernels of :mod:`termshade.output.ansi`.

``_pack_kernel`` -> :func:`pack_kernel`, ``_encode_kernel`` -> :func:`encode_kernel`,
and the kernel's byte writers ``_put_u8``, ``_put_int``, ``_put_utf8``,
``_put_color`` -> :func:`put_u8`, :func:`put_int`, :func:`put_utf8`,
:func:`put_color` (scalar, the same signatures; :func:`encode_kernel` does
not call them but writes the same bytes for all cells at once).

How :func:`encode_kernel` builds its bytes: every drawn cell is a sequence of
*fields*, each a fixed-width byte matrix (cells, width) with a length per
cell (0 leaves the field out for that cell). Cutting every field to its
length and joining them cell after cell, in row-major order, gives the
kernel's output between the leading and trailing ``ESC[0m``.
"""

from __future__ import annotations

import numpy as np

_ESC_BRACKET = b"\x1b["
_RESET = b"\x1b[0m"

Field = tuple[np.ndarray, np.ndarray]
"""A field: bytes (N, w) uint8 and a length (N,) int64 in 0..w per cell."""


# ------------------------------------------------------------------ per value

def pack_kernel(rgb: np.ndarray, present: np.ndarray, out: np.ndarray) -> None:
    """0xRRGGBB of each row where ``present``, else -1.

    Parameters
    ----------
    rgb : numpy.ndarray, shape (N, 3), uint8
    present : numpy.ndarray, shape (N,), bool
    out : numpy.ndarray, shape (N,), int32, out
    """
    c = rgb.astype(np.int32)
    out[:] = np.where(present, (c[:, 0] << 16) | (c[:, 1] << 8) | c[:, 2], -1)


def put_u8(buf: np.ndarray, n: int, v: int, digits: np.ndarray, ndigits: np.ndarray) -> int:
    """Decimal of ``v`` in 0..255 at ``buf[n]``: 3 bytes written, ``ndigits[v]`` kept."""
    buf[n:n + 3] = digits[v]
    return n + int(ndigits[v])


def put_int(buf: np.ndarray, n: int, v: int) -> int:
    """Decimal of a non-negative int at ``buf[n]``; returns the offset after it."""
    text = str(int(v)).encode()
    buf[n:n + len(text)] = np.frombuffer(text, np.uint8)
    return n + len(text)


def put_utf8(buf: np.ndarray, n: int, cp: int) -> int:
    """UTF-8 of the code point ``cp`` (< 0x200000) at ``buf[n]``."""
    mat, length = utf8_field(np.array([cp], np.int64))
    buf[n:n + length[0]] = mat[0, :length[0]]
    return n + int(length[0])


def sgr_part(code: int, is_bg: bool, kind: int) -> bytes:
    """One SGR colour part, e.g. ``38;2;1;2;3``, ``48;5;17``, ``91`` or ``39``.

    ``code`` is a style code (-1: default; else 0xRRGGBB for kind 3 or a
    palette index); ``kind`` 3 truecolor, 2 256 colours, 1 16 colours.
    """
    base = 4 if is_bg else 3
    if code < 0:
        return b"%d9" % base
    if kind == 3:
        return b"%d8;2;%d;%d;%d" % (base, (code >> 16) & 0xFF, (code >> 8) & 0xFF, code & 0xFF)
    if kind == 2:
        return b"%d8;5;%d" % (base, code)
    return b"%d" % ((base * 10 + code) if code < 8 else (base * 10 + 60 + code - 8))


def put_color(buf: np.ndarray, n: int, code: int, is_bg: bool, kind: int,
              digits: np.ndarray, ndigits: np.ndarray) -> int:
    """:func:`sgr_part` at ``buf[n]``; returns the offset after it."""
    part = sgr_part(int(code), bool(is_bg), int(kind))
    buf[n:n + len(part)] = np.frombuffer(part, np.uint8)
    return n + len(part)


# ------------------------------------------------------------------ fields

def const_field(text: bytes, on: np.ndarray) -> Field:
    """``text`` where ``on`` (N,) bool, else nothing."""
    row = np.frombuffer(text, np.uint8)
    return np.broadcast_to(row, (on.size, row.size)), np.where(on, row.size, 0)


def int_field(v: np.ndarray, on: np.ndarray) -> Field:
    """Decimal digits of non-negative ints ``v`` (N,) where ``on``."""
    v = np.asarray(v, np.int64)
    top = int(v[on].max()) if on.any() else 0
    width = len(str(top))
    nd = np.ones(v.size, np.int64)
    for k in range(1, width):                       # digits of each value
        nd += v >= 10 ** k
    # digit j (from the left) of a value with nd digits is v // 10**(nd-1-j) % 10
    shift = np.maximum(nd[:, None] - 1 - np.arange(width)[None, :], 0)
    mat = (48 + (v[:, None] // 10 ** shift) % 10).astype(np.uint8)
    return mat, np.where(on, nd, 0)


def u8_field(v: np.ndarray, on: np.ndarray, digits: np.ndarray, ndigits: np.ndarray) -> Field:
    """Decimal of ``v`` (N,) in 0..255 from the kernel's digit tables, where ``on``."""
    v = np.where(on, v, 0)
    return digits[v], np.where(on, ndigits[v], 0)


def utf8_field(cp: np.ndarray) -> Field:
    """UTF-8 of code points ``cp`` (N,): 1 to 4 bytes each (the kernel's cases)."""
    cp = np.asarray(cp, np.int64)
    n1, n2, n3 = cp < 0x80, cp < 0x800, cp < 0x10000
    length = np.where(n1, 1, np.where(n2, 2, np.where(n3, 3, 4)))
    mat = np.zeros((cp.size, 4), np.int64)
    # lead byte, then 6 bits per continuation byte (0x80 | bits), most significant first
    lead = np.where(n1, cp, np.where(n2, 0xC0 | (cp >> 6),
                                     np.where(n3, 0xE0 | (cp >> 12), 0xF0 | (cp >> 18))))
    mat[:, 0] = lead
    for j in (1, 2, 3):
        shift = 6 * (length - 1 - j)
        mat[:, j] = 0x80 | ((cp >> np.maximum(shift, 0)) & 0x3F)
    return mat.astype(np.uint8), length


def join_fields(fields: list[Field]) -> np.ndarray:
    """Each cell's fields cut to length and joined, cells in order: (B,) uint8."""
    mats = np.concatenate([np.asarray(m, np.uint8) for m, _ in fields], axis=1)
    keep = np.concatenate([np.arange(m.shape[1])[None, :] < ln[:, None] for m, ln in fields],
                          axis=1)
    return mats[keep]


def color_fields(code: np.ndarray, on: np.ndarray, is_bg: bool, kind: int,
                 digits: np.ndarray, ndigits: np.ndarray) -> list[Field]:
    """:func:`sgr_part` of style codes ``code`` (N,) int where ``on``, as fields."""
    base = b"4" if is_bg else b"3"
    default = code < 0
    colour = on & ~default
    head_default = const_field(base + b"9", on & default)
    if kind == 3:   # 38;2;R;G;B
        sep = const_field(b";", colour)
        return [head_default, const_field(base + b"8;2;", colour),
                u8_field((code >> 16) & 0xFF, colour, digits, ndigits), sep,
                u8_field((code >> 8) & 0xFF, colour, digits, ndigits), sep,
                u8_field(code & 0xFF, colour, digits, ndigits)]
    if kind == 2:   # 38;5;N
        return [head_default, const_field(base + b"8;5;", colour),
                u8_field(code, colour, digits, ndigits)]
    # 16 colours: 30-37 / 90-97 fg, 40-47 / 100-107 bg
    first = 40 if is_bg else 30
    bright = 100 if is_bg else 90
    number = np.where(code < 8, first + code, bright + code - 8)
    return [head_default, u8_field(number, colour, digits, ndigits)]


# ------------------------------------------------------------------ encoder

def encode_kernel(chars: np.ndarray, fgc: np.ndarray, bgc: np.ndarray, changed: np.ndarray,
                  kind: int, digits: np.ndarray, ndigits: np.ndarray, buf: np.ndarray) -> int:
    """Write the changed cells to ``buf``; return the number of bytes used.

    The rules (see :mod:`termshade.output.ansi`): ``ESC[0m`` first and last
    when anything is drawn; a cell is positioned with CUP ``ESC[r;cH`` when it
    is its row's first drawn cell, with CUF ``ESC[nC`` (``ESC[C`` for 1) past
    a gap after a drawn cell, and not at all right after one; SGR is written
    when the (fg, bg) codes differ from the previous drawn cell's (the first
    compares with the defaults), with only the changed part(s).

    Parameters
    ----------
    chars : numpy.ndarray, shape (rows, cols), uint32
    fgc, bgc : numpy.ndarray, shape (rows, cols), int32
        Style codes (-1 = default), see ``ansi.style_codes``.
    changed : numpy.ndarray, shape (rows, cols), bool
        Cells to draw.
    kind : int
        0 none, 1 16, 2 256, 3 truecolor.
    digits : numpy.ndarray, shape (256, 3), uint8;  ndigits : shape (256,), int64
        Decimal digits of 0..255 (left-aligned) and their numbers.
    buf : numpy.ndarray, shape (>= bytes needed,), uint8, out

    Returns
    -------
    int
    """
    cols = chars.shape[1]
    cells = np.flatnonzero(changed)
    if cells.size == 0:
        return 0
    r, c = cells // cols, cells % cols
    # the drawn cell before each, and whether it is in the same row
    same_row = np.zeros(cells.size, bool)
    same_row[1:] = r[1:] == r[:-1]
    gap = np.zeros(cells.size, np.int64)
    gap[1:] = c[1:] - c[:-1] - 1
    cup = ~same_row
    cuf = same_row & (gap > 0)
    fields = [const_field(_ESC_BRACKET, cup | cuf),
              int_field(np.where(cup, r + 1, gap), cup | (cuf & (gap > 1))),
              const_field(b";", cup), int_field(c + 1, cup),
              const_field(b"H", cup), const_field(b"C", cuf)]
    if kind != 0:
        f = fgc.reshape(-1)[cells].astype(np.int64)
        b = bgc.reshape(-1)[cells].astype(np.int64)
        f_new = f != np.concatenate(([-1], f[:-1]))
        b_new = b != np.concatenate(([-1], b[:-1]))
        sgr = f_new | b_new
        fields += [const_field(_ESC_BRACKET, sgr),
                   *color_fields(f, f_new, False, kind, digits, ndigits),
                   const_field(b";", f_new & b_new),
                   *color_fields(b, b_new, True, kind, digits, ndigits),
                   const_field(b"m", sgr)]
    fields.append(utf8_field(chars.reshape(-1)[cells]))
    body = join_fields(fields)
    n = len(_RESET)
    buf[:n] = np.frombuffer(_RESET, np.uint8)
    buf[n:n + body.size] = body
    n += body.size
    buf[n:n + len(_RESET)] = np.frombuffer(_RESET, np.uint8)
    return n + len(_RESET)
