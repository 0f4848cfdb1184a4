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

from functools import lru_cache

import numpy as np

_ESC_BRACKET = b"\x1b["
_RESET = b"\x1b[0m"

_POW10 = 10 ** np.arange(19, dtype=np.int64)

Field = tuple[np.ndarray, np.ndarray]
"""A field: bytes (w, N) uint8 (byte j of cell i at [j, i]) and a length (N,)
int8 in 0..w per cell."""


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
    buf[n : n + 3] = digits[v]
    return n + int(ndigits[v])


def put_int(buf: np.ndarray, n: int, v: int) -> int:
    """Decimal of a non-negative int at ``buf[n]``; returns the offset after it."""
    text = str(int(v)).encode()
    buf[n : n + len(text)] = np.frombuffer(text, np.uint8)
    return n + len(text)


def put_utf8(buf: np.ndarray, n: int, cp: int) -> int:
    """UTF-8 of the code point ``cp`` (< 0x200000) at ``buf[n]``."""
    mat, length = utf8(np.array([cp], np.int64))
    buf[n : n + length[0]] = mat[: length[0], 0]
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


def put_color(
    buf: np.ndarray,
    n: int,
    code: int,
    is_bg: bool,
    kind: int,
    digits: np.ndarray,
    ndigits: np.ndarray,
) -> int:
    """:func:`sgr_part` at ``buf[n]``; returns the offset after it."""
    part = sgr_part(int(code), bool(is_bg), int(kind))
    buf[n : n + len(part)] = np.frombuffer(part, np.uint8)
    return n + len(part)


# ------------------------------------------------------------------ fields


def _table(entries: list[bytes]) -> tuple[np.ndarray, np.ndarray]:
    """Byte strings as a table (w, K) uint8, column k the k-th padded with NULs,
    and their lengths (K,) int8."""
    width = max(1, max(len(e) for e in entries))
    flat = b"".join(e.ljust(width, b"\0") for e in entries)
    return (
        np.frombuffer(flat, np.uint8).reshape(len(entries), width).T.copy(),
        np.array([len(e) for e in entries], np.int8),
    )


def table_field(table: tuple[np.ndarray, np.ndarray], index: np.ndarray, on: np.ndarray) -> Field:
    """Entry ``index`` (N,) int of a :func:`_table`, where ``on``."""
    mat, lengths = table
    return np.take(mat, index, axis=1), np.where(on, np.take(lengths, index), 0).astype(np.int8)


def const_field(text: bytes, on: np.ndarray) -> Field:
    """``text`` where ``on`` (N,) bool, else nothing."""
    row = np.frombuffer(text, np.uint8)[:, None]
    return np.broadcast_to(row, (row.shape[0], on.size)), (on * row.shape[0]).astype(np.int8)


def _decimal(v: int, digits: np.ndarray, ndigits: np.ndarray) -> bytes:
    """Decimal of 0..255 as the kernel writes it, from its digit tables."""
    return digits[v, : ndigits[v]].tobytes()


@lru_cache(maxsize=8)
def _tables(kind: int, digit_bytes: bytes, ndigit_bytes: bytes) -> dict[str, tuple]:
    """The byte tables (:func:`_table`) of one depth kind.

    ``dec``: decimals of 0..999 (CUP/CUF numbers). Truecolor: ``fg_head``
    ("39", "38;2;"), ``bg_head`` (the same for bg, then both after a ";"),
    ``chan;`` and ``chan`` (a channel's digits with and without a ";"
    after). 16 and 256: ``fg`` indexed by code + 1 (0: the default), ``bg``
    the same, then again after a ";".
    """
    digits = np.frombuffer(digit_bytes, np.uint8).reshape(256, 3)
    ndigits = np.frombuffer(ndigit_bytes, np.int64)
    dec = [_decimal(v, digits, ndigits) for v in range(256)]
    t = {"dec": _table([str(v).encode() for v in range(1000)])}
    if kind == 3:
        t["fg_head"] = _table([b"39", b"38;2;"])
        t["bg_head"] = _table([b"49", b"48;2;", b";49", b";48;2;"])
        t["chan;"] = _table([d + b";" for d in dec])
        t["chan"] = _table(dec)
        return t
    for key, base, first, bright in (("fg", b"3", 30, 90), ("bg", b"4", 40, 100)):
        if kind == 2:
            parts = [base + b"8;5;" + d for d in dec]
        else:
            parts = [dec[first + c] if c < 8 else dec[bright + c - 8] for c in range(16)]
        entries = [base + b"9"] + parts
        t[key] = _table(entries if key == "fg" else entries + [b";" + e for e in entries])
    return t


def int_field(v: np.ndarray, on: np.ndarray, small: tuple) -> Field:
    """Decimal digits of non-negative ints ``v`` (N,) where ``on``; ``small`` is
    the table of 0..999."""
    v = np.asarray(v, np.int64)
    top = int(v[on].max()) if on.any() else 0
    if top < 1000:
        return table_field(small, np.where(on, v, 0), on)
    width = len(str(top))
    nd = np.ones(v.size, np.int64)
    for k in range(1, width):  # digits of each value
        nd += v >= _POW10[k]
    # digit j (from the left) of a value with nd digits is v // 10**(nd-1-j) % 10
    shift = np.maximum(nd[None, :] - 1 - np.arange(width)[:, None], 0)
    mat = (48 + (v[None, :] // _POW10[shift]) % 10).astype(np.uint8)
    return mat, np.where(on, nd, 0).astype(np.int8)


def utf8(cp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """UTF-8 of code points ``cp`` (K,) < 0x200000, as (4, K) uint8 and lengths (K,) int8."""
    cp = np.asarray(cp, np.int64)
    n1, n2, n3 = cp < 0x80, cp < 0x800, cp < 0x10000
    length = np.where(n1, 1, np.where(n2, 2, np.where(n3, 3, 4)))
    mat = np.zeros((4, cp.size), np.int64)
    # lead byte, then 6 bits per continuation byte (0x80 | bits), most significant first
    mat[0] = np.where(
        n1, cp, np.where(n2, 0xC0 | (cp >> 6), np.where(n3, 0xE0 | (cp >> 12), 0xF0 | (cp >> 18)))
    )
    for j in (1, 2, 3):
        mat[j] = 0x80 | ((cp >> np.maximum(6 * (length - 1 - j), 0)) & 0x3F)
    return mat.astype(np.uint8), length.astype(np.int8)


def utf8_field(cp: np.ndarray) -> Field:
    """UTF-8 of code points ``cp`` (N,): of each distinct one (a frame has a few glyphs)."""
    distinct, index = np.unique(cp, return_inverse=True)
    mat, length = utf8(distinct)
    return mat[:, index.reshape(-1)], length[index.reshape(-1)]


def join_fields(fields: list[Field]) -> np.ndarray:
    """Each cell's fields cut to length and joined, cells in order: (B,) uint8."""
    mats = np.concatenate([m for m, _ in fields], axis=0)  # (W, N)
    widths = [m.shape[0] for m, _ in fields]
    field_of = np.repeat(np.arange(len(fields)), widths)  # (W,)
    column = np.arange(mats.shape[0]) - np.repeat(np.cumsum(widths) - widths, widths)
    lengths = np.stack([ln for _, ln in fields], axis=0)  # (F, N)
    keep = lengths[field_of] > column.astype(np.int8)[:, None]  # (W, N)
    return np.ascontiguousarray(mats.T).reshape(-1)[np.ascontiguousarray(keep.T).reshape(-1)]


def color_fields(
    f: np.ndarray,
    b: np.ndarray,
    f_new: np.ndarray,
    b_new: np.ndarray,
    kind: int,
    digits: np.ndarray,
    ndigits: np.ndarray,
) -> list[Field]:
    """The SGR body between ``ESC[`` and ``m``: :func:`sgr_part` of the fg codes
    ``f`` (N,) where ``f_new``, then, after a ``;`` when both, of the bg codes."""
    t = _tables(kind, digits.tobytes(), ndigits.tobytes())
    if kind != 3:
        after_fg = t["bg"][1].size // 2  # the entries after a ";"
        return [
            table_field(t["fg"], np.where(f_new, f + 1, 0), f_new),
            table_field(t["bg"], np.where(b_new, b + 1, 0) + after_fg * f_new, b_new),
        ]
    out = []
    for code, new, head in ((f, f_new, t["fg_head"]), (b, b_new, t["bg_head"])):
        colour = new & (code >= 0)
        which = colour.astype(np.int64)
        if head is t["bg_head"]:
            which += 2 * f_new
        out += [
            table_field(head, which, new),
            table_field(t["chan;"], (code >> 16) & 0xFF, colour),
            table_field(t["chan;"], (code >> 8) & 0xFF, colour),
            table_field(t["chan"], code & 0xFF, colour),
        ]
    return out


# ------------------------------------------------------------------ encoder


def encode_kernel(
    chars: np.ndarray,
    fgc: np.ndarray,
    bgc: np.ndarray,
    changed: np.ndarray,
    kind: int,
    digits: np.ndarray,
    ndigits: np.ndarray,
    buf: np.ndarray,
) -> int:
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
    small = _tables(kind, digits.tobytes(), ndigits.tobytes())["dec"]
    fields = [
        const_field(_ESC_BRACKET, cup | cuf),
        int_field(np.where(cup, r + 1, gap), cup | (cuf & (gap > 1)), small),
        const_field(b";", cup),
        int_field(c + 1, cup, small),
        (
            np.where(cup, 72, 67).astype(np.uint8)[None, :],  # 'H' / 'C'
            (cup | cuf).astype(np.int8),
        ),
    ]
    if kind != 0:
        f = fgc.reshape(-1)[cells].astype(np.int64)
        b = bgc.reshape(-1)[cells].astype(np.int64)
        f_new = f != np.concatenate(([-1], f[:-1]))
        b_new = b != np.concatenate(([-1], b[:-1]))
        sgr = f_new | b_new
        fields += [
            const_field(_ESC_BRACKET, sgr),
            *color_fields(f, b, f_new, b_new, kind, digits, ndigits),
            const_field(b"m", sgr),
        ]
    fields.append(utf8_field(chars.reshape(-1)[cells]))
    body = join_fields(fields)
    n = len(_RESET)
    buf[:n] = np.frombuffer(_RESET, np.uint8)
    buf[n : n + body.size] = body
    n += body.size
    buf[n : n + len(_RESET)] = np.frombuffer(_RESET, np.uint8)
    return n + len(_RESET)
