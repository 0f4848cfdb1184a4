"""The PLY body kernels line for line in Python: the spec, and the fallback path.

:mod:`termshade.plain.plyparse` reads well-formed ASCII bodies with numpy
and falls back to :func:`parse_ascii` here whenever anything is unusual, so
that results and errors are the kernels' exactly; :func:`parse_binary` is
only needed where :func:`termshade.io.ply._binary_records` (numpy already)
gives up: lists of varying length, or an error to locate. Codes, tables and
results are those of :mod:`termshade.io._plyparse`.
"""

from __future__ import annotations

import struct

import numpy as np

from termshade.io._objparse import E_BAD_NUMBER, E_NOT_FINITE
from termshade.io._plyparse import (
    CORNERS,
    DROP,
    E_BAD_COUNT,
    E_BAD_INDEX,
    E_FEW_CORNERS,
    E_INDEX_RANGE,
    E_NOT_INTEGER,
    E_TRUNCATED,
    E_TYPE_RANGE,
    INT_MAX,
    INT_MIN,
    NX,
    NZ,
    SIGNED,
    SIZES,
    T_FLOAT32,
    T_FLOAT64,
    X,
    Z,
)
from termshade.plain.objscalar import parse_float

_SPACE = frozenset(b" \t\n\r\x0b\x0c")
_INT_MIN, _INT_MAX = INT_MIN.tolist(), INT_MAX.tolist()


def _set_err(err, code, ts, te, element, item, value) -> None:
    err[0], err[1], err[2], err[3], err[4], err[6] = code, ts, te, element, item, value


def _skip_space(b, i: int, n: int) -> int:
    while i < n and b[i] in _SPACE:
        i += 1
    return i


def _tok_end(b, i: int, n: int) -> int:
    while i < n and b[i] not in _SPACE:
        i += 1
    return i


def parse_int(b, i: int, n: int) -> tuple[int, int, bool]:
    """An optionally signed decimal integer token (at most 18 digits) at b[i]:
    (value, end, ok)."""
    e = _tok_end(b, i, n)
    neg = False
    if i < e and b[i] in b"+-":
        neg = b[i] == 45
        i += 1
    if i == e or e - i > 18 or not bytes(b[i:e]).isdigit():
        return 0, e, False
    v = int(bytes(b[i:e]))
    return (-v if neg else v), e, True


class _Result:
    """The growing outputs of a parse (the kernel's arrays)."""

    def __init__(self, nv: int, nf: int, has_normals: bool) -> None:
        self.vertices = np.zeros((nv, 3))
        self.normals = np.zeros((nv if has_normals else 0, 3))
        self.face_start = np.zeros(nf + 1, np.int64)
        self.cv: list[int] = []

    def out(self, *extra):
        return (self.vertices, self.normals, self.face_start, np.array(self.cv, np.int64), *extra)


def parse_ascii(buf, start, e_lo, e_hi, counts, prop_start, props, pow10, nv, nf, has_normals, err):
    """The kernel ``_plyparse.parse_ascii``, value by value (same parameters and results)."""
    b = memoryview(buf)
    n = buf.shape[0]
    res = _Result(nv, nf, has_normals)
    i = start
    for e in range(e_lo, e_hi):
        rows = props[prop_start[e] : prop_start[e + 1]].tolist()
        if not rows:
            continue
        for item in range(int(counts[e])):
            for is_list, t, count_type, target in rows:
                i = _skip_space(b, i, n)
                if i >= n:
                    _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                    return res.out(i)
                if not is_list:
                    bad = _ascii_scalar(b, i, n, t, target, item, res, pow10)
                    if isinstance(bad, tuple):
                        code, end, value, etype = bad
                        _set_err(err, code, i, end, e, item, value)
                        if etype is not None:
                            err[5] = etype
                        return res.out(i)
                    i = bad
                    continue
                m, end, ok = parse_int(b, i, n)
                if not ok or m < 0:
                    _set_err(err, E_BAD_COUNT, i, end, e, item, 0)
                    return res.out(i)
                if m > _INT_MAX[count_type]:
                    _set_err(err, E_TYPE_RANGE, i, end, e, item, m)
                    err[5] = count_type
                    return res.out(i)
                if target == CORNERS and m < 3:
                    _set_err(err, E_FEW_CORNERS, i, end, e, item, m)
                    return res.out(i)
                i = end
                if m > (n - i + 1) // 2:  # each value needs a separator and a digit
                    _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                    return res.out(i)
                for _ in range(m):
                    i = _skip_space(b, i, n)
                    if i >= n:
                        _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                        return res.out(i)
                    if target == CORNERS:
                        v, end, ok = parse_int(b, i, n)
                        if not ok:
                            _set_err(err, E_BAD_INDEX, i, end, e, item, 0)
                            return res.out(i)
                        if v < _INT_MIN[t] or v > _INT_MAX[t]:
                            _set_err(err, E_TYPE_RANGE, i, end, e, item, v)
                            err[5] = t
                            return res.out(i)
                        if v < 0 or v >= nv:
                            _set_err(err, E_INDEX_RANGE, i, end, e, item, v)
                            return res.out(i)
                        res.cv.append(v)
                    else:
                        _, end, status = parse_float(b, i, n, pow10)
                        if status == E_BAD_NUMBER:
                            _set_err(err, status, i, end, e, item, 0)
                            return res.out(i)
                    i = end
                if target == CORNERS:
                    res.face_start[item + 1] = len(res.cv)
    return res.out(i)


def _ascii_scalar(b, i, n, t, target, item, res, pow10):
    """One scalar value at b[i]: the offset after it, or (code, end, value, type) on error."""
    if target != DROP and t < T_FLOAT32:  # an integer property in use
        iv, end, ok = parse_int(b, i, n)
        if not ok:
            return E_NOT_INTEGER, end, 0, t
        if iv < _INT_MIN[t] or iv > _INT_MAX[t]:
            return E_TYPE_RANGE, end, iv, t
        if target <= Z:
            res.vertices[item, target] = iv
        else:
            res.normals[item, target - NX] = iv
        return end
    value, end, status = parse_float(b, i, n, pow10)
    if status == E_BAD_NUMBER or (status != 0 and X <= target <= Z):
        return status, end, 0, None
    if X <= target <= Z:
        res.vertices[item, target] = value
    elif NX <= target <= NZ:  # a bad normal: the caller drops them
        res.normals[item, target - NX] = value if status == 0 else np.nan
    return end


_FORMATS = {
    (1, 1): "b",
    (1, 0): "B",
    (2, 1): "h",
    (2, 0): "H",
    (4, 1): "i",
    (4, 0): "I",
    (8, 1): "q",
    (8, 0): "Q",
}


def _read(b, i: int, t: int, big: bool):
    """The value of type ``t`` at b[i] (float for the float types, else int)."""
    if t == T_FLOAT32:
        fmt = "f"
    elif t == T_FLOAT64:
        fmt = "d"
    else:
        fmt = _FORMATS[(int(SIZES[t]), int(SIGNED[t]))]
    return struct.unpack_from((">" if big else "<") + fmt, b, i)[0]


def parse_binary(buf, start, counts, prop_start, props, nv, nf, has_normals, big, err):
    """The kernel ``_plyparse.parse_binary``, value by value (same parameters and results)."""
    b = memoryview(buf)
    n = buf.shape[0]
    res = _Result(nv, nf, has_normals)
    i = start
    for e in range(counts.shape[0]):
        rows = props[prop_start[e] : prop_start[e + 1]].tolist()
        if not rows:
            continue
        for item in range(int(counts[e])):
            for is_list, t, ct, target in rows:
                if not is_list:
                    size = int(SIZES[t])
                    if i + size > n:
                        _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                        return res.out()
                    if target != DROP:
                        value = float(_read(b, i, t, big))
                        if target <= Z and not np.isfinite(value):
                            _set_err(err, E_NOT_FINITE, i, i + size, e, item, 0)
                            return res.out()
                        if target <= Z:
                            res.vertices[item, target] = value
                        elif target <= NZ:
                            res.normals[item, target - NX] = value
                    i += size
                    continue
                csize, vsize = int(SIZES[ct]), int(SIZES[t])
                if i + csize > n:
                    _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                    return res.out()
                if ct >= T_FLOAT32:
                    _set_err(err, E_BAD_COUNT, i, i + csize, e, item, 0)
                    return res.out()
                m = _read(b, i, ct, big)
                if m < 0:
                    _set_err(err, E_BAD_COUNT, i, i + csize, e, item, m)
                    return res.out()
                if target == CORNERS and m < 3:
                    _set_err(err, E_FEW_CORNERS, i, i + csize, e, item, m)
                    return res.out()
                i += csize
                if i + m * vsize > n:
                    _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                    return res.out()
                if target != CORNERS:
                    i += m * vsize
                    continue
                if t >= T_FLOAT32:
                    _set_err(err, E_BAD_INDEX, i, i + vsize, e, item, 0)
                    return res.out()
                for _ in range(m):
                    v = _read(b, i, t, big)
                    if v < 0 or v >= nv:
                        _set_err(err, E_INDEX_RANGE, i, i + vsize, e, item, v)
                        return res.out()
                    res.cv.append(v)
                    i += vsize
                res.face_start[item + 1] = len(res.cv)
    return res.out()
