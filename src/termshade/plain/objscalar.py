"""The OBJ parse kernels line for line in Python: the spec, and the path for rare lines.

:mod:`termshade.plain.objparse` reads the common statements with numpy and
hands every other statement (usemtl, mtllib, anything unusual or malformed)
to :func:`fill` here, one line at a time, so that results and errors are the
kernels' exactly. Offsets, codes and arrays are those of
:mod:`termshade.io._objparse`; ``buf`` is the file's bytes as a 1-D uint8
array (read through a memoryview, so every byte is a Python int).
"""

from __future__ import annotations

import numpy as np

from termshade.io._objparse import (
    E_BAD_NUMBER,
    E_BAD_REF,
    E_FEW_CORNERS,
    E_FEW_NUMBERS,
    E_NOT_FINITE,
    E_V_RANGE,
    E_VN_RANGE,
    E_VT_RANGE,
    E_ZERO_INDEX,
    K_F,
    K_V,
    K_VN,
    K_VT,
)

MANT_LIMIT = 100_000_000_000_000_000  # 1e17: keep 17-18 significant digits
TWO53 = 9007199254740992
INDEX_LIMIT = 1_000_000_000_000  # face indices stop growing here (then out of range)

_SPACE = frozenset(b" \t\r\x0b\x0c")  # LF ends a statement and is handled apart
_END = frozenset(b" \t\r\n\x0b\x0c#")  # ends a token: white space, LF, a comment


def _stmt_end(b, i: int, n: int) -> int:
    """Offset just past the statement's last non-blank byte before LF or '#'."""
    while i < n and b[i] != 10 and b[i] != 35:
        i += 1
    while i > 0 and b[i - 1] in _SPACE:
        i -= 1
    return i


def keyword(b, s: int, e: int) -> int:
    """Statement kind of the keyword b[s:e]: K_* or 5 usemtl, 6 mtllib, 0 other."""
    word = bytes(b[s:e])
    return {b"v": K_V, b"vn": K_VN, b"vt": K_VT, b"f": K_F, b"usemtl": 5, b"mtllib": 6}.get(word, 0)


def _tok_end(b, i: int, n: int) -> int:
    while i < n and b[i] not in _END:
        i += 1
    return i


def _is_nonfinite_word(b, s: int, e: int) -> bool:
    """True when b[s:e] is nan, inf or infinity (any case, optional sign)."""
    if s < e and b[s] in b"+-":
        s += 1
    return bytes(b[s:e]).lower() in (b"nan", b"inf", b"infinity")


def scale(mant: int, exp10: int, pow10: np.ndarray) -> float:
    """mant * 10**exp10 as float64, exact when both fit a double exactly."""
    if mant == 0:
        return 0.0
    p = pow10.tolist() if isinstance(pow10, np.ndarray) else pow10
    if -22 <= exp10 <= 22 and mant < TWO53:
        return float(mant) * p[exp10] if exp10 >= 0 else float(mant) / p[-exp10]
    v = float(mant)
    if exp10 > 0:
        while exp10 > 308:
            v *= p[308]
            exp10 -= 308
        return v * p[exp10]
    exp10 = -exp10
    while exp10 > 308:
        v /= p[308]
        exp10 -= 308
    return v / p[exp10]


def _view(buf):
    return buf.data if isinstance(buf, np.ndarray) else buf  # ndarray.data: its memoryview


def parse_float(buf, i: int, n: int, pow10: np.ndarray) -> tuple[float, int, int]:
    """Parse one number starting at ``buf[i]``: (value, end offset, status).

    status is 0, ``E_BAD_NUMBER`` or ``E_NOT_FINITE`` (the kernel's rules: an
    optional sign, digits with an optional '.', an optional exponent; at
    least one digit; the token must end there).
    """
    b = _view(buf)
    s = i
    neg = False
    if i < n and b[i] in b"+-":
        neg = b[i] == 45
        i += 1
    mant = exp10 = digits = 0
    while i < n and 48 <= b[i] <= 57:
        if mant < MANT_LIMIT:
            mant = mant * 10 + (b[i] - 48)
        else:
            exp10 += 1
        digits += 1
        i += 1
    if i < n and b[i] == 46:
        i += 1
        while i < n and 48 <= b[i] <= 57:
            if mant < MANT_LIMIT:
                mant = mant * 10 + (b[i] - 48)
                exp10 -= 1
            digits += 1
            i += 1
    if digits == 0:
        e = _tok_end(b, s, n)
        return 0.0, e, E_NOT_FINITE if _is_nonfinite_word(b, s, e) else E_BAD_NUMBER
    if i < n and b[i] in b"eE":
        i += 1
        eneg = False
        if i < n and b[i] in b"+-":
            eneg = b[i] == 45
            i += 1
        ed = ev = 0
        while i < n and 48 <= b[i] <= 57:
            if ev < 100000:
                ev = ev * 10 + (b[i] - 48)
            ed += 1
            i += 1
        if ed == 0:
            return 0.0, _tok_end(b, s, n), E_BAD_NUMBER
        exp10 += -ev if eneg else ev
    if i < n and b[i] not in _END:
        return 0.0, _tok_end(b, s, n), E_BAD_NUMBER
    v = scale(mant, exp10, pow10)
    if v == np.inf:
        return 0.0, i, E_NOT_FINITE
    return (-v if neg else v), i, 0


def _set_err(err, code, kind, stmt, n, b, ts, te, index, count) -> None:
    err[:8] = (code, kind, stmt, _stmt_end(b, stmt, n), ts, te, index, count)


def _skip_space(b, i: int, n: int) -> int:
    while i < n and b[i] in _SPACE:
        i += 1
    return i


def _face_corner(b, i, n, c, totals, defined, cv, ct, cn):
    """Parse corner token ``a``, ``a/b``, ``a//c`` or ``a/b/c`` at b[i] into slot ``c``.

    Returns (end offset, error) with error None or (code, index, count).
    """
    if ct.shape[0]:
        ct[c] = -1
    if cn.shape[0]:
        cn[c] = -1
    for part in range(3):
        neg = False
        if i < n and b[i] in b"+-":
            neg = b[i] == 45
            i += 1
        idx = d = 0
        while i < n and 48 <= b[i] <= 57:
            if idx < INDEX_LIMIT:
                idx = idx * 10 + (b[i] - 48)
            d += 1
            i += 1
        if d == 0:
            if part == 1 and not neg and i < n and b[i] == 47:  # a//c
                i += 1
                continue
            return i, (E_BAD_REF, 0, 0)
        idx = -idx if neg else idx
        total, cur = totals[part], defined[part]
        if 0 < idx <= total:
            r = idx - 1
        elif idx < 0 and -idx <= cur:
            r = cur + idx
        elif idx == 0:
            return i, (E_ZERO_INDEX, part, total)
        else:
            return i, ((E_V_RANGE, E_VT_RANGE, E_VN_RANGE)[part], idx, total if idx > 0 else cur)
        (cv, ct, cn)[part][c] = r
        if part < 2 and i < n and b[i] == 47:
            i += 1
            continue
        break
    if i < n and b[i] not in _END:
        return i, (E_BAD_REF, 0, 0)
    return i, None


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
    """The kernel ``_objparse.fill``, statement by statement (same parameters)."""
    b = _view(buf)
    n = hi
    totals = (int(counts[0]), int(counts[2]), int(counts[1]))  # v, vt, vn
    nv, nvn, nvt, nf, nc, nu, nl = (int(x) for x in start[:7])
    face_start[nf] = nc
    i = lo
    while i < n:
        i = _skip_space(b, i, n)
        if i >= n:
            break
        stmt = i
        i = _tok_end(b, i, n)
        kind = keyword(b, stmt, i) if i > stmt else 0
        if kind in (K_V, K_VN, K_VT):
            k = 0
            while True:
                i = _skip_space(b, i, n)
                if i >= n or b[i] == 10 or b[i] == 35:
                    break
                ts = i
                v, i, st = parse_float(b, i, n, pow10)
                if st != 0:
                    _set_err(err, st, kind, stmt, n, b, ts, i, 0, 0)
                    return
                if k < 3 and kind == K_V:
                    vertices[nv, k] = v
                elif k < 3 and kind == K_VN:
                    normals[nvn, k] = v
                k += 1
            if k < (1 if kind == K_VT else 3):
                _set_err(err, E_FEW_NUMBERS, kind, stmt, n, b, stmt, i, k, 3)
                return
            nv += kind == K_V
            nvn += kind == K_VN
            nvt += kind == K_VT
        elif kind == K_F:
            m = 0
            while True:
                i = _skip_space(b, i, n)
                if i >= n or b[i] == 10 or b[i] == 35:
                    break
                ts = i
                i, bad = _face_corner(b, i, n, nc + m, totals, (nv, nvt, nvn), cv, ct, cn)
                if bad is not None:
                    _set_err(err, bad[0], K_F, stmt, n, b, ts, _tok_end(b, ts, n), bad[1], bad[2])
                    return
                m += 1
            if m < 3:
                _set_err(err, E_FEW_CORNERS, K_F, stmt, n, b, stmt, i, m, 3)
                return
            nc += m
            nf += 1
            face_start[nf] = nc
        elif kind in (5, 6):
            a = _skip_space(b, i, n)
            i = a
            span = (a, max(_stmt_end(b, a, n), a))
            if kind == 5:
                use_face[nu] = nf
                use_span[nu] = span
                nu += 1
            else:
                lib_span[nl] = span
                nl += 1
        while i < n and b[i] != 10:
            i += 1
        i += 1
