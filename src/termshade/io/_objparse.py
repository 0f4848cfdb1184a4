"""numba kernels of the OBJ reader: byte scanning and number parsing.

The reader makes two passes over the file's bytes: :func:`scan_counts` counts
the statements (so that every array is allocated once, at its final size) and
:func:`fill` parses them. Neither pass counts lines: errors are reported as
byte offsets and turned into line numbers by the caller, once, when an error
actually happens. Both passes take a byte range and release the GIL, so the
parts of a large file are read on several threads (:mod:`._parallel`).

Error codes (``err[0]``) and the other ``err`` slots are documented at
:data:`ERR_FIELDS`; :mod:`termshade.io.obj` turns them into messages.
"""

from __future__ import annotations

import numpy as np

from termshade.jit import njit

# Statement kinds, stored in err[1].
K_V, K_VN, K_VT, K_F = 1, 2, 3, 4

# Error codes, stored in err[0].
E_NONE = 0
E_FEW_NUMBERS = 1  # v/vn: fewer than 3 numbers, vt: none
E_BAD_NUMBER = 2  # a token that is not a number
E_NOT_FINITE = 3  # nan, inf, or a number that overflows
E_FEW_CORNERS = 4  # f with fewer than 3 vertices
E_BAD_REF = 5  # f token that is not a/b/c
E_ZERO_INDEX = 6  # f index 0
E_V_RANGE = 7  # vertex index out of range
E_VT_RANGE = 8  # texture index out of range
E_VN_RANGE = 9  # normal index out of range

#: err[k] meaning: 0 code, 1 kind, 2 statement start, 3 statement end,
#: 4 token start, 5 token end, 6 the index (range errors), 7 the count.
ERR_FIELDS = ("code", "kind", "stmt_start", "stmt_end", "tok_start", "tok_end", "index", "count")

#: Powers of ten 1e0 .. 1e308, each correctly rounded.
POW10 = np.array([float(f"1e{k}") for k in range(309)], dtype=np.float64)

_MANT_LIMIT = 100_000_000_000_000_000  # 1e17: keep 17-18 significant digits
_TWO53 = 9007199254740992


@njit(cache=True)
def _is_space(c):
    # space, tab, CR, VT, FF (LF ends a statement and is handled apart)
    return c == 32 or c == 9 or c == 13 or c == 11 or c == 12


@njit(cache=True)
def _is_end(c):
    # a character that ends a token: white space, LF, or a comment
    return c == 32 or c == 9 or c == 13 or c == 10 or c == 11 or c == 12 or c == 35


@njit(cache=True)
def _stmt_end(buf, i, n):
    """Offset just past the statement's last non-blank byte before LF or '#'."""
    while i < n and buf[i] != 10 and buf[i] != 35:
        i += 1
    while i > 0 and _is_space(buf[i - 1]):
        i -= 1
    return i


@njit(cache=True, nogil=True)
def byte_range(buf):
    """Smallest and largest byte of ``buf`` (uint8, 1-D): NUL and non-ASCII checks."""
    lo = 255
    hi = 0
    for k in range(buf.size):
        c = buf[k]
        lo = min(lo, c)
        hi = max(hi, c)
    return lo, hi


@njit(cache=True)
def _keyword(buf, s, e):
    """Statement kind of the keyword buf[s:e]: K_* or 5 usemtl, 6 mtllib, 0 other."""
    m = e - s
    c = buf[s]
    if c == 118:  # v
        if m == 1:
            return K_V
        if m == 2 and buf[s + 1] == 110:
            return K_VN
        if m == 2 and buf[s + 1] == 116:
            return K_VT
        return 0
    if c == 102 and m == 1:  # f
        return K_F
    if m == 6 and c == 117:  # usemtl
        if (
            buf[s + 1] == 115
            and buf[s + 2] == 101
            and buf[s + 3] == 109
            and buf[s + 4] == 116
            and buf[s + 5] == 108
        ):
            return 5
    if m == 6 and c == 109:  # mtllib
        if (
            buf[s + 1] == 116
            and buf[s + 2] == 108
            and buf[s + 3] == 108
            and buf[s + 4] == 105
            and buf[s + 5] == 98
        ):
            return 6
    return 0


@njit(cache=True, nogil=True)
def scan_counts(buf, lo=0, hi=-1):
    """First pass: count statements in ``buf[lo:hi]``.

    Parameters
    ----------
    buf : ndarray, shape (B,), uint8
        The file's bytes, line continuations already blanked.
    lo, hi : int
        The part to scan (``hi = -1``: to the end); ``lo`` is 0 or just after
        a line feed, ``hi`` the end or just after one.

    Returns
    -------
    ndarray, shape (7,), int64
        Numbers of ``v``, ``vn``, ``vt``, ``f`` statements, face corners
        (tokens on ``f`` lines), ``usemtl`` and ``mtllib`` statements.
    """
    counts = np.zeros(7, np.int64)
    n = buf.size if hi < 0 else hi
    i = lo
    while i < n:
        while i < n and _is_space(buf[i]):
            i += 1
        if i >= n:
            break
        s = i
        while i < n and not _is_end(buf[i]):
            i += 1
        if i > s:
            kind = _keyword(buf, s, i)
            if kind == K_F:
                counts[3] += 1
                while True:
                    while i < n and _is_space(buf[i]):
                        i += 1
                    if i >= n or buf[i] == 10 or buf[i] == 35:
                        break
                    while i < n and not _is_end(buf[i]):
                        i += 1
                    counts[4] += 1
            elif kind == K_V:
                counts[0] += 1
            elif kind == K_VN:
                counts[1] += 1
            elif kind == K_VT:
                counts[2] += 1
            elif kind == 5:
                counts[5] += 1
            elif kind == 6:
                counts[6] += 1
        while i < n and buf[i] != 10:
            i += 1
        i += 1
    return counts


@njit(cache=True)
def _tok_end(buf, i, n):
    while i < n and not _is_end(buf[i]):
        i += 1
    return i


@njit(cache=True)
def _lower(c):
    return c + 32 if 65 <= c <= 90 else c


@njit(cache=True)
def _is_nonfinite_word(buf, s, e):
    """True when buf[s:e] is nan, inf or infinity (any case, optional sign)."""
    if s < e and (buf[s] == 43 or buf[s] == 45):
        s += 1
    m = e - s
    if m == 3:
        a, b, c = _lower(buf[s]), _lower(buf[s + 1]), _lower(buf[s + 2])
        return (a == 110 and b == 97 and c == 110) or (a == 105 and b == 110 and c == 102)
    if m == 8:
        word = (105, 110, 102, 105, 110, 105, 116, 121)  # infinity
        for k in range(8):
            if _lower(buf[s + k]) != word[k]:
                return False
        return True
    return False


@njit(cache=True)
def _scale(mant, exp10, pow10):
    """mant * 10**exp10 as float64, exact when both fit a double exactly."""
    if mant == 0:
        return 0.0
    if -22 <= exp10 <= 22 and mant < _TWO53:
        if exp10 >= 0:
            return float(mant) * pow10[exp10]
        return float(mant) / pow10[-exp10]
    v = float(mant)
    if exp10 > 0:
        while exp10 > 308:
            v *= pow10[308]
            exp10 -= 308
        return v * pow10[exp10]
    exp10 = -exp10
    while exp10 > 308:
        v /= pow10[308]
        exp10 -= 308
    return v / pow10[exp10]


@njit(cache=True)
def parse_float(buf, i, n, pow10):
    """Parse one number starting at ``buf[i]``.

    Returns
    -------
    value : float
    end : int
        Offset after the token.
    status : int
        0 ok, ``E_BAD_NUMBER`` or ``E_NOT_FINITE``.
    """
    s = i
    neg = False
    if i < n and (buf[i] == 45 or buf[i] == 43):
        neg = buf[i] == 45
        i += 1
    mant = 0
    exp10 = 0
    digits = 0
    while i < n and 48 <= buf[i] <= 57:
        if mant < _MANT_LIMIT:
            mant = mant * 10 + (buf[i] - 48)
        else:
            exp10 += 1
        digits += 1
        i += 1
    if i < n and buf[i] == 46:
        i += 1
        while i < n and 48 <= buf[i] <= 57:
            if mant < _MANT_LIMIT:
                mant = mant * 10 + (buf[i] - 48)
                exp10 -= 1
            digits += 1
            i += 1
    if digits == 0:
        e = _tok_end(buf, s, n)
        if _is_nonfinite_word(buf, s, e):
            return 0.0, e, E_NOT_FINITE
        return 0.0, e, E_BAD_NUMBER
    if i < n and (buf[i] == 101 or buf[i] == 69):
        i += 1
        eneg = False
        if i < n and (buf[i] == 45 or buf[i] == 43):
            eneg = buf[i] == 45
            i += 1
        ed = 0
        ev = 0
        while i < n and 48 <= buf[i] <= 57:
            if ev < 100000:
                ev = ev * 10 + (buf[i] - 48)
            ed += 1
            i += 1
        if ed == 0:
            return 0.0, _tok_end(buf, s, n), E_BAD_NUMBER
        exp10 += -ev if eneg else ev
    if i < n and not _is_end(buf[i]):
        return 0.0, _tok_end(buf, s, n), E_BAD_NUMBER
    v = _scale(mant, exp10, pow10)
    if v == np.inf:
        return 0.0, i, E_NOT_FINITE
    return -v if neg else v, i, 0


@njit(cache=True)
def _set_err(err, code, kind, stmt, n, buf, ts, te, index, count):
    err[0] = code
    err[1] = kind
    err[2] = stmt
    err[3] = _stmt_end(buf, stmt, n)
    err[4] = ts
    err[5] = te
    err[6] = index
    err[7] = count


@njit(cache=True, nogil=True)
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
):
    """Second pass: parse every statement of ``buf[lo:hi]`` into the preallocated arrays.

    Parts of a file can be filled at the same time, each with its own ``err``.

    Parameters
    ----------
    buf : ndarray, shape (B,), uint8
    lo, hi : int
        The part, as for :func:`scan_counts`.
    start : ndarray, shape (7,), int64
        The :func:`scan_counts` numbers of everything before ``lo``.
    counts : ndarray, shape (7,), int64
        The :func:`scan_counts` numbers of the whole file.
    pow10 : ndarray, shape (309,), float64
    vertices : ndarray, shape (V, 3), float64
        Output positions.
    normals : ndarray, shape (N, 3), float64
        Output ``vn`` list.
    face_start : ndarray, shape (P + 1,), int64
        Output: corners of face p are ``face_start[p]:face_start[p + 1]``.
    cv, ct, cn : ndarray, shape (C,), int64
        Output: 0-based vertex, texture and normal index per corner (-1: none);
        ``ct`` (``cn``) may be empty when the file has no ``vt`` (``vn``).
    use_face : ndarray, shape (U,), int64
        Output: number of faces before each ``usemtl``.
    use_span, lib_span : ndarray, shape (U, 2) and (L, 2), int64
        Output: byte span of the argument text of each ``usemtl``/``mtllib``.
    err : ndarray, shape (8,), int64
        Output: error description (see :data:`ERR_FIELDS`), ``err[0] == 0``
        when the file is valid.
    """
    n = hi
    nv_total = counts[0]
    nvn_total = counts[1]
    nvt_total = counts[2]
    nv = start[0]  # v, vn, vt defined so far
    nvn = start[1]
    nvt = start[2]
    nf = start[3]
    nc = start[4]
    nu = start[5]
    nl = start[6]
    face_start[nf] = nc
    i = lo
    while i < n:
        while i < n and _is_space(buf[i]):
            i += 1
        if i >= n:
            break
        stmt = i
        while i < n and not _is_end(buf[i]):
            i += 1
        kind = _keyword(buf, stmt, i) if i > stmt else 0
        if kind == K_V or kind == K_VN or kind == K_VT:
            k = 0
            while True:
                while i < n and _is_space(buf[i]):
                    i += 1
                if i >= n or buf[i] == 10 or buf[i] == 35:
                    break
                ts = i
                v, i, st = parse_float(buf, i, n, pow10)
                if st != 0:
                    _set_err(err, st, kind, stmt, n, buf, ts, i, 0, 0)
                    return
                if k < 3:
                    if kind == K_V:
                        vertices[nv, k] = v
                    elif kind == K_VN:
                        normals[nvn, k] = v
                k += 1
            if k < (1 if kind == K_VT else 3):
                _set_err(err, E_FEW_NUMBERS, kind, stmt, n, buf, stmt, i, k, 3)
                return
            if kind == K_V:
                nv += 1
            elif kind == K_VN:
                nvn += 1
            else:
                nvt += 1
        elif kind == K_F:
            m = 0
            while True:
                while i < n and _is_space(buf[i]):
                    i += 1
                if i >= n or buf[i] == 10 or buf[i] == 35:
                    break
                ts = i
                # vertex index, then optional /texture and /normal
                c = nc + m
                if ct.shape[0]:  # empty when the file has no vt (vn): nothing to record
                    ct[c] = -1
                if cn.shape[0]:
                    cn[c] = -1
                for part in range(3):
                    neg = False
                    if i < n and (buf[i] == 45 or buf[i] == 43):
                        neg = buf[i] == 45
                        i += 1
                    idx = 0
                    d = 0
                    while i < n and 48 <= buf[i] <= 57:
                        if idx < 1_000_000_000_000:
                            idx = idx * 10 + (buf[i] - 48)
                        d += 1
                        i += 1
                    if d == 0:
                        if part == 1 and not neg and i < n and buf[i] == 47:  # a//c
                            i += 1
                            continue
                        _set_err(err, E_BAD_REF, K_F, stmt, n, buf, ts, _tok_end(buf, ts, n), 0, 0)
                        return
                    if neg:
                        idx = -idx
                    if part == 0:
                        total, cur, code = nv_total, nv, E_V_RANGE
                    elif part == 1:
                        total, cur, code = nvt_total, nvt, E_VT_RANGE
                    else:
                        total, cur, code = nvn_total, nvn, E_VN_RANGE
                    if idx > 0 and idx <= total:
                        r = idx - 1
                    elif idx < 0 and -idx <= cur:
                        r = cur + idx
                    else:
                        te = _tok_end(buf, ts, n)
                        if idx == 0:
                            _set_err(err, E_ZERO_INDEX, K_F, stmt, n, buf, ts, te, part, total)
                        else:
                            _set_err(
                                err, code, K_F, stmt, n, buf, ts, te, idx, total if idx > 0 else cur
                            )
                        return
                    if part == 0:
                        cv[c] = r
                    elif part == 1:
                        ct[c] = r
                    else:
                        cn[c] = r
                    if part < 2 and i < n and buf[i] == 47:
                        i += 1
                        continue
                    break
                if i < n and not _is_end(buf[i]):
                    _set_err(err, E_BAD_REF, K_F, stmt, n, buf, ts, _tok_end(buf, ts, n), 0, 0)
                    return
                m += 1
            if m < 3:
                _set_err(err, E_FEW_CORNERS, K_F, stmt, n, buf, stmt, i, m, 3)
                return
            nc += m
            nf += 1
            face_start[nf] = nc
        elif kind == 5 or kind == 6:
            while i < n and _is_space(buf[i]):
                i += 1
            a = i
            b = max(_stmt_end(buf, a, n), a)
            if kind == 5:
                use_face[nu] = nf
                use_span[nu, 0] = a
                use_span[nu, 1] = b
                nu += 1
            else:
                lib_span[nl, 0] = a
                lib_span[nl, 1] = b
                nl += 1
        while i < n and buf[i] != 10:
            i += 1
        i += 1
