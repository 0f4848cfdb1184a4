"""Twins of the OBJ parse kernels (:mod:`termshade.io._objparse`), with numpy.

``byte_range``, ``scan_counts``, ``fill`` and ``parse_float`` have the
kernels' signatures and results, so :mod:`termshade.io.obj` can use this
module in place of ``_objparse`` (``K``) as it is; the constants are the
kernels' own.

How :func:`fill` reads a part of a file:

1. Tokens: bytes that are not white space, line feed or comment (from the
   first ``#`` of a line to its end) form tokens; a line's first token is
   its statement keyword, the others its arguments.
2. ``v``/``vn``/``vt`` arguments are checked and read column-wise on a
   token byte matrix (:class:`TokenMatrix`): the positions of '.' and 'e'
   split a token into digit runs, read as integers, which give the kernel's
   mantissa and exponent, so values are the kernel's bit for bit
   (:func:`parse_numbers`); ``f`` arguments are split at '/' the same way
   and resolved as the kernel resolves indices (:func:`parse_corners`).
3. Every statement that reading refuses (malformed, out of range, rare
   forms such as a 41-byte token), and every ``usemtl``/``mtllib``, is read
   by the line-for-line transliteration :func:`.objscalar.fill`, in file
   order, so that the first error and its offsets are the kernel's.
"""

from __future__ import annotations

import weakref

import numpy as np

from termshade.io._objparse import (  # noqa: F401
    E_BAD_NUMBER,
    E_BAD_REF,
    E_FEW_CORNERS,
    E_FEW_NUMBERS,
    E_NONE,
    E_NOT_FINITE,
    E_V_RANGE,
    E_VN_RANGE,
    E_VT_RANGE,
    E_ZERO_INDEX,
    ERR_FIELDS,
    K_F,
    K_V,
    K_VN,
    K_VT,
    POW10,
)
from termshade.plain import objscalar
from termshade.plain.objscalar import TWO53, parse_float

K_USEMTL, K_MTLLIB = 5, 6
MAX_TOKEN = 40
"""Longer argument tokens are left to the line-for-line reader."""

_BREAK = np.zeros(256, bool)
_BREAK[list(b" \t\r\n\x0b\x0c#")] = True  # bytes that are not part of a token


def byte_range(buf: np.ndarray) -> tuple[int, int]:
    """Smallest and largest byte of ``buf`` (uint8, 1-D); (255, 0) when empty."""
    if buf.size == 0:
        return 255, 0
    return int(buf.min()), int(buf.max())


# ------------------------------------------------------------------ tokens


class Tokens:
    """The tokens and statements of ``buf[lo:hi]`` (offsets absolute).

    Attributes
    ----------
    start, end : ndarray, shape (T,), int64
        Token byte spans.
    stmt : ndarray, shape (T,), int64
        The statement (0..S-1) of each token; ``is_arg`` (T,) bool is False
        for keywords.
    kind : ndarray, shape (S,), int64
        K_V, K_VN, K_VT, K_F, 5 usemtl, 6 mtllib or 0 per statement.
    nargs : ndarray, shape (S,), int64
    """

    def __init__(self, buf: np.ndarray, lo: int, hi: int) -> None:
        seg = buf[lo:hi]
        self.buf, self.lo, self.hi = buf, lo, hi
        word = ~_BREAK[seg]
        is_lf = seg == 10
        hashes = np.flatnonzero(seg == 35)
        if hashes.size:  # comments: '#' to the line's end
            lf = np.flatnonzero(is_lf)
            line = np.searchsorted(lf, hashes)
            first = np.ones(hashes.size, bool)
            first[1:] = line[1:] != line[:-1]
            mark = np.zeros(seg.size + 1, np.int8)
            mark[hashes[first]] = 1
            mark[np.append(lf, seg.size)[line[first]]] = -1
            word &= np.cumsum(mark[:-1], dtype=np.int8) == 0
        edge = np.diff(word.view(np.int8), prepend=np.int8(0), append=np.int8(0))
        # token starts and line feeds in file order: a token right after a line
        # feed (or first) is a keyword
        events = np.flatnonzero((edge[:-1] == 1) | is_lf)
        is_start = ~is_lf[events]
        after_lf = np.ones(events.size, bool)
        after_lf[1:] = ~is_start[:-1]
        is_kw = after_lf[is_start]
        start = events[is_start]
        end = np.flatnonzero(edge == -1)
        self.stmt = np.cumsum(is_kw) - 1
        self.is_arg = ~is_kw
        kw = np.flatnonzero(is_kw)
        self.kind = _keywords(seg, start[kw], end[kw])
        self.nargs = np.diff(np.append(kw, start.size)) - 1
        self.kw_start = start[kw] + lo
        self.start, self.end = start + lo, end + lo
        self.adds: np.ndarray | None = None  # _stmt_counts, once
        self._lf: np.ndarray | None = None  # line feeds, when line_span needs them

    def line_span(self, s: int) -> tuple[int, int]:
        """Statement ``s``'s line: its first byte, and the offset after its line feed."""
        if self._lf is None:
            self._lf = np.flatnonzero(self.buf[self.lo : self.hi] == 10) + self.lo
        k = int(np.searchsorted(self._lf, self.kw_start[s]))
        first = int(self._lf[k - 1]) + 1 if k > 0 else self.lo
        return first, int(self._lf[k]) + 1 if k < self._lf.size else self.hi


def _keywords(seg: np.ndarray, s: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Statement kind of each keyword token seg[s:e] (see ``_objparse._keyword``)."""
    m = e - s
    c0 = seg[s]
    c1 = seg[np.minimum(s + 1, seg.size - 1)]
    kind = np.zeros(s.size, np.int64)
    kind[(m == 1) & (c0 == ord("v"))] = K_V
    kind[(m == 2) & (c0 == ord("v")) & (c1 == ord("n"))] = K_VN
    kind[(m == 2) & (c0 == ord("v")) & (c1 == ord("t"))] = K_VT
    kind[(m == 1) & (c0 == ord("f"))] = K_F
    six = np.flatnonzero(m == 6)
    if six.size:
        words = seg[s[six, None] + np.arange(6)]
        kind[six[(words == np.frombuffer(b"usemtl", np.uint8)).all(axis=1)]] = K_USEMTL
        kind[six[(words == np.frombuffer(b"mtllib", np.uint8)).all(axis=1)]] = K_MTLLIB
    return kind


def _matrix(buf: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Tokens as columns (L, T) uint8, padded with spaces below; L the longest
    (at most MAX_TOKEN: longer tokens are cut, and refused by the parsers' callers)."""
    length = np.minimum(end - start, MAX_TOKEN)
    width = int(length.max()) if length.size else 0
    row = np.arange(width, dtype=np.int64)[:, None]
    idx = np.minimum(start[None, :] + row, buf.size - 1)
    return np.where(row < length[None, :], np.take(buf, idx), np.uint8(32))


def scan_counts(buf: np.ndarray, lo: int = 0, hi: int = -1) -> np.ndarray:
    """First pass: numbers of v, vn, vt, f statements, face corners, usemtl
    and mtllib statements in ``buf[lo:hi]`` (``hi = -1``: to the end), (7,) int64."""
    hi = buf.size if hi < 0 else hi
    t = Tokens(buf, lo, hi)
    _remember(buf, lo, hi, t)
    return _stmt_counts(t).sum(axis=0)


# scan_counts and fill of the same part of the same bytes share one tokenisation:
# (id(buf), lo, hi) -> (weak reference to buf, Tokens); only for arrays over bytes
# objects (immutable), and dropped when fill takes it or buf goes away.
_TOKENS: dict[tuple[int, int, int], tuple[weakref.ref, Tokens]] = {}


def _remember(buf: np.ndarray, lo: int, hi: int, t: Tokens) -> None:
    if buf.flags.writeable or not isinstance(buf.base, bytes):
        return
    key = (id(buf), lo, hi)

    def forget(ref: weakref.ref, table: dict = _TOKENS) -> None:
        if table.get(key, (None,))[0] is ref:
            table.pop(key, None)

    _TOKENS[key] = (weakref.ref(buf, forget), t)


def _tokens(buf: np.ndarray, lo: int, hi: int) -> Tokens:
    """The :class:`Tokens` of ``buf[lo:hi]``, from :func:`scan_counts` when it made them."""
    ref, t = _TOKENS.pop((id(buf), lo, hi), (None, None))
    if ref is not None and ref() is buf and t is not None:
        return t
    return Tokens(buf, lo, hi)


def _stmt_counts(t: Tokens) -> np.ndarray:
    """What each statement adds to the :func:`scan_counts` numbers, (S, 7) int64."""
    if t.adds is not None:
        return t.adds
    out = np.zeros((t.kind.size, 7), np.int64)
    for col, kind in enumerate((K_V, K_VN, K_VT, K_F)):
        out[:, col] = t.kind == kind
    out[:, 4] = np.where(t.kind == K_F, t.nargs, 0)
    out[:, 5] = t.kind == K_USEMTL
    out[:, 6] = t.kind == K_MTLLIB
    t.adds = out
    return out


# ------------------------------------------------------------------ numbers

# byte classes
_C_DIGIT, _C_DOT, _C_SIGN, _C_EXP, _C_END, _C_SLASH, _C_OTHER = range(7)
_CLASS = np.full(256, _C_OTHER, np.int8)
_CLASS[48:58] = _C_DIGIT
_CLASS[ord(".")] = _C_DOT
_CLASS[[ord("+"), ord("-")]] = _C_SIGN
_CLASS[[ord("e"), ord("E")]] = _C_EXP
_CLASS[ord(" ")] = _C_END  # the padding: the token has ended
_CLASS[ord("/")] = _C_SLASH
_IPOW10 = 10 ** np.arange(19, dtype=np.int64)
FAST_DIGITS = 17
"""Mantissas of at most 17 digits: every digit counts (the kernel stops at 1e17)."""


class TokenMatrix:
    """Tokens ``buf[start:end]`` as columns of a byte matrix, for column-wise checks.

    Attributes
    ----------
    mat : (L, T) uint8
        Token t's bytes down column t, padded with spaces.
    cls : (L, T) int8
        Byte classes (_C_*).
    length : (T,) int64
    row : (L, 1) int64
    """

    def __init__(self, buf: np.ndarray, start: np.ndarray, end: np.ndarray) -> None:
        self.mat = _matrix(buf, start, end)
        self.cls = _CLASS[self.mat]
        self.is_digit = self.cls == _C_DIGIT
        self.value = self.mat.astype(np.int64) - 48  # digit values where digits
        self.length = np.minimum(end - start, MAX_TOKEN)
        self.row = np.arange(self.mat.shape[0])[:, None]

    def first(self, where: np.ndarray, after: np.ndarray | None = None) -> np.ndarray:
        """Row of the first True of each column (below row ``after``), else the length."""
        if after is not None:
            if not (after < self.length).any():
                return self.length
            where = where & (self.row > after[None, :])
        found = where.any(axis=0)
        if not found.any():
            return self.length
        return np.where(found, where.argmax(axis=0), self.length)

    def _flat(self, pos: np.ndarray) -> np.ndarray:
        """Flat index of row ``pos`` (clipped) of every column."""
        rows, cols = self.mat.shape
        return np.minimum(pos, rows - 1) * cols + np.arange(cols)

    def is_at(self, pos: np.ndarray, cls: int) -> np.ndarray:
        """Whether the byte at row ``pos`` (T,) of each column is of class ``cls``."""
        return (pos < self.length) & (np.take(self.cls, self._flat(pos)) == cls)

    def byte_at(self, pos: np.ndarray) -> np.ndarray:
        """The byte at row ``pos`` (T,) of each column (a space past its end)."""
        return np.where(pos < self.length, np.take(self.mat, self._flat(pos)), 32)

    def digits(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The rows a..b-1 of each column read as a decimal integer.

        Returns (value (T,) int64, ok (T,) bool: all digits, at most 18).
        """
        if not (b > a).any():
            return np.zeros(a.size, np.int64), np.ones(a.size, bool)
        inside = (self.row >= a[None, :]) & (self.row < b[None, :])
        ok = (self.is_digit | ~inside).all(axis=0) & (b - a <= 18)
        place = np.take(_IPOW10, b[None, :] - 1 - self.row, mode="clip")
        return (self.value * place * inside).sum(axis=0), ok


def parse_numbers(
    buf: np.ndarray, start: np.ndarray, end: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`parse_float` of the tokens ``buf[start:end]``, where they are numbers.

    A token is ``[sign] I [. F] [e [sign] X]`` with digit runs I, F, X (I and F
    not both empty; X not empty after an ``e``/``E``): each part is found by
    the position of its '.' and 'e' and read as an integer. The mantissa
    ``I F`` and exponent ``X - len(F)`` are the kernel's; tokens with more than
    :data:`FAST_DIGITS` mantissa digits or 7 exponent digits, and values that
    are not exact products of doubles, go through :func:`parse_float` one by one.

    Returns
    -------
    value : (T,) float64
    ok : (T,) bool
        False where the token is not a finite number (left to the
        line-for-line reader, which reports it).
    """
    if start.size == 0:
        return np.zeros(0), np.zeros(0, bool)
    m = TokenMatrix(buf, start, end)
    n = m.length
    lead = m.is_at(np.zeros_like(n), _C_SIGN).astype(np.int64)
    neg = m.mat[0] == 45
    dot = m.first(m.cls == _C_DOT)
    e = m.first(m.cls == _C_EXP)
    has_e = e < n
    int_end = np.minimum(dot, e)
    frac_start = np.where(dot < e, dot + 1, int_end)
    exp_sign = has_e & m.is_at(e + 1, _C_SIGN)
    exp_start = np.where(has_e, e + 1 + exp_sign, n)
    iv, ok_i = m.digits(lead, int_end)
    fv, ok_f = m.digits(frac_start, e)
    xv, ok_x = m.digits(exp_start, n)
    n_int, n_frac, n_exp = int_end - lead, e - frac_start, n - exp_start
    # a second '.' or 'e', a '.' after the 'e' or a misplaced sign lands in a digit run
    ok = ok_i & ok_f & ok_x & (n_int + n_frac > 0) & (~has_e | (n_exp > 0))
    fast = ok & (n_int + n_frac <= FAST_DIGITS) & (n_exp <= 6)
    mant = np.where(fast, iv * _IPOW10[np.clip(n_frac, 0, 18)] + fv, 0)
    eneg = exp_sign & (m.byte_at(e + 1) == 45)
    exp10 = np.where(eneg, -xv, xv) - n_frac
    value = _scale(mant, exp10, fast)
    slow = np.flatnonzero((n <= MAX_TOKEN) & ~fast)  # rare forms, or not a number
    for k in slow:
        value[k], stop, status = parse_float(buf, int(start[k]), int(end[k]), POW10)
        ok[k] = status == 0 and stop == end[k]  # a PLY token may go on after a '#'
        neg[k] = False
    ok &= np.isfinite(value)
    return np.where(neg, -value, value), ok


def _scale(mant: np.ndarray, exp10: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """``objscalar.scale`` of each (mant, exp10) pair (where ``wanted``): exact
    products and quotients of doubles where both fit one, the kernel's loop
    for the rest."""
    exact = (mant < TWO53) & (np.abs(exp10) <= 22)
    e = np.clip(exp10, -22, 22)
    m = mant.astype(np.float64)
    value = np.where(e >= 0, m * POW10[np.abs(e)], m / POW10[np.abs(e)])
    value[mant == 0] = 0.0
    for k in np.flatnonzero(~exact & (mant != 0) & wanted):
        value[k] = objscalar.scale(int(mant[k]), int(exp10[k]), POW10)
    return value


_INDEX_DIGITS = 12  # more: left to the line-for-line reader
_FPOW10 = 10.0 ** np.arange(_INDEX_DIGITS)


def _plain_integers(buf: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray | None:
    """The values of tokens that are all digits (at most 12 each), or None when any
    is not. Tokens are read right-aligned, so each row is one power of ten."""
    length = end - start
    width = int(length.max())
    if width > _INDEX_DIGITS or int(length.min()) < 1:
        return None
    row = np.arange(width)[:, None]
    idx = np.maximum(end[None, :] - width + row, 0)
    pad = row < (width - length)[None, :]
    d = np.where(pad, np.uint8(48), np.take(buf, idx)) - np.uint8(48)  # padding reads as '0'
    if int(d.max()) > 9:  # uint8: bytes below '0' wrap up
        return None
    # below 10**12 every sum is an integer a double holds exactly
    return (_FPOW10[width - 1 :: -1] @ d.astype(np.float64)).astype(np.int64)


def parse_corners(
    buf: np.ndarray, start: np.ndarray, end: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The signed indices of ``a``, ``a/b``, ``a//c``, ``a/b/c`` corner tokens.

    A token is split at its first two '/'; each part is ``[sign] digits``,
    the vertex part and a part after the last '/' are not empty, the middle
    part is empty only in ``a//c`` (then without a sign).

    Returns
    -------
    index : (3, T) int64
        Vertex, texture, normal index as written (0 where absent).
    present : (3, T) bool
    ok : (T,) bool
        The token has that form, and no index has over 12 digits.
    """
    if start.size == 0:
        return (np.zeros((3, 0), np.int64), np.zeros((3, 0), bool), np.zeros(0, bool))
    plain = _plain_integers(buf, start, end)
    if plain is not None:  # every token is digits only
        absent = np.zeros(start.size, np.int64)
        return (
            np.stack([plain, absent, absent]),
            np.stack([np.ones(start.size, bool), absent > 0, absent > 0]),
            np.ones(start.size, bool),
        )
    m = TokenMatrix(buf, start, end)
    n = m.length
    slash = m.cls == _C_SLASH
    s1 = m.first(slash)
    s2 = m.first(slash, after=s1)
    s3 = m.first(slash, after=s2)
    bounds = [(np.zeros_like(n), s1), (s1 + 1, s2), (s2 + 1, n)]
    ok = s3 >= n  # at most two slashes
    index, present = [], []
    for p, (a, b) in enumerate(bounds):
        exists = a <= n if p else np.ones(n.size, bool)
        sign = exists & m.is_at(a, _C_SIGN)
        value, digits_ok = m.digits(a + sign, b)
        count = b - a - sign
        ok &= ~exists | (digits_ok & (count <= _INDEX_DIGITS))
        ok &= ~exists | (count > 0) | ((p == 1) & (s2 < n) & ~sign)
        neg = sign & (m.byte_at(a) == 45)
        index.append(np.where(neg, -value, value))
        present.append(exists & (count > 0))
    return np.array(index), np.array(present), ok


# ------------------------------------------------------------------ fill


def fill(
    buf,
    lo,
    hi,
    start,
    counts,
    pow10,
    vertices,
    normals,
    face_start,
    cv,
    ct,
    cn,
    use_face,
    use_span,
    lib_span,
    err,
) -> None:
    """Second pass: parse every statement of ``buf[lo:hi]`` into the preallocated arrays.

    Parameters and outputs as the kernel ``_objparse.fill``: ``start`` (7,)
    the :func:`scan_counts` numbers before ``lo``, ``counts`` (7,) the
    file's; outputs ``vertices`` (V, 3), ``normals`` (N, 3) float64,
    ``face_start`` (P + 1,), ``cv``/``ct``/``cn`` (C,) (``ct``, ``cn`` may be
    empty), ``use_face`` (U,), ``use_span`` (U, 2), ``lib_span`` (L, 2)
    int64, and ``err`` (8,) int64 (see ``ERR_FIELDS``; 0 when valid).
    """
    t = _tokens(buf, lo, hi)
    face_start[start[3]] = start[4]
    if t.kind.size == 0:
        return
    adds = _stmt_counts(t)
    before = np.cumsum(adds, axis=0) - adds + np.asarray(start)[:7]  # (S, 7)
    good = np.isin(t.kind, (0, K_V, K_VN, K_VT, K_F))  # usemtl/mtllib: line for line
    few = np.where(t.kind == K_VT, 1, 3)
    good &= ~np.isin(t.kind, (K_V, K_VN, K_VT, K_F)) | (t.nargs >= few)
    kind_of = t.kind[t.stmt]
    good &= _fill_numbers(buf, t, kind_of, before, vertices, normals)
    good &= _fill_faces(buf, t, kind_of, before, counts, face_start, cv, ct, cn)
    for s in np.flatnonzero(~good).tolist():  # in file order: the first error wins
        objscalar.fill(
            buf,
            *t.line_span(s),
            before[s],
            counts,
            pow10,
            vertices,
            normals,
            face_start,
            cv,
            ct,
            cn,
            use_face,
            use_span,
            lib_span,
            err,
        )
        if err[0]:
            return


def _fill_numbers(buf, t: Tokens, kind_of, before, vertices, normals) -> np.ndarray:
    """Parse the arguments of v, vn, vt; write the first three of v and vn.

    Returns (S,) bool: False for statements with a token :func:`parse_numbers` refused.
    """
    good = np.ones(t.kind.size, bool)
    arg = np.flatnonzero(t.is_arg & np.isin(kind_of, (K_V, K_VN, K_VT)))
    if arg.size == 0:
        return good
    value, ok = parse_numbers(buf, t.start[arg], t.end[arg])
    ok &= t.end[arg] - t.start[arg] <= MAX_TOKEN
    stmt = t.stmt[arg]
    good[stmt[~ok]] = False
    k = np.arange(arg.size) - np.searchsorted(stmt, stmt)  # position in its statement
    for kind, out, col in ((K_V, vertices, 0), (K_VN, normals, 1)):
        use = (kind_of[arg] == kind) & (k < 3) & good[stmt]
        out[before[stmt[use], col], k[use]] = value[use]
    return good


def _fill_faces(buf, t: Tokens, kind_of, before, counts, face_start, cv, ct, cn) -> np.ndarray:
    """Parse and resolve the corners of f statements; write cv, ct, cn, face_start.

    Returns (S,) bool: False for statements with a corner :func:`parse_corners`
    refused or an index out of range.
    """
    good = np.ones(t.kind.size, bool)
    arg = np.flatnonzero(t.is_arg & (kind_of == K_F))
    faces = np.flatnonzero(t.kind == K_F)
    if faces.size:
        face_start[before[faces, 3] + 1] = before[faces, 4] + t.nargs[faces]
    if arg.size == 0:
        return good
    index, present, ok = parse_corners(buf, t.start[arg], t.end[arg])
    ok &= t.end[arg] - t.start[arg] <= MAX_TOKEN
    stmt = t.stmt[arg]
    col = np.ascontiguousarray(before.T)  # (7, S)
    slot = col[4][stmt] + np.arange(arg.size) - np.searchsorted(stmt, stmt)
    resolved = []
    # (part, total in the file, defined before the statement): v, vt, vn
    for part, total, defined in (
        (0, counts[0], col[0][stmt]),
        (1, counts[2], col[2][stmt]),
        (2, counts[1], col[1][stmt]),
    ):
        if part and not present[part].any():
            resolved.append(np.full(arg.size, -1, np.int64))
            continue
        i = index[part]
        fine = ((i > 0) & (i <= total)) | ((i < 0) & (-i <= defined))
        ok &= fine | ~present[part]
        resolved.append(np.where(present[part], np.where(i > 0, i - 1, defined + i), -1))
    good[stmt[~ok]] = False
    use = good[stmt]
    cv[slot[use]] = resolved[0][use]
    if ct.shape[0]:
        ct[slot[use]] = resolved[1][use]
    if cn.shape[0]:
        cn[slot[use]] = resolved[2][use]
    return good
