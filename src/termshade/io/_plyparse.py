"""numba kernels of the PLY reader: the body after ``end_header``, ASCII or binary.

Both kernels walk the elements in header order, driven by a small property
table built by :mod:`termshade.io.ply`; a property either feeds one of the
mesh's arrays (its *target*) or is read and dropped. Errors are returned as
codes with byte offsets (``err``, see :data:`ERR_FIELDS`); the caller turns
an offset into a line number only when an error happened.
"""

from __future__ import annotations

import numpy as np

from termshade.io._objparse import E_BAD_NUMBER, E_NOT_FINITE, parse_float
from termshade.jit import njit

# value types (column TYPE and COUNT_TYPE of the property table)
T_INT8, T_UINT8, T_INT16, T_UINT16, T_INT32, T_UINT32, T_FLOAT32, T_FLOAT64 = range(8)
SIZES = np.array([1, 1, 2, 2, 4, 4, 4, 8], np.int64)
SIGNED = np.array([1, 0, 1, 0, 1, 0, 1, 1], np.int64)
#: value range of the integer types (the float rows are unused)
INT_MIN = np.array([-128, 0, -32768, 0, -2147483648, 0, 0, 0], np.int64)
INT_MAX = np.array([127, 255, 32767, 65535, 2147483647, 4294967295, 0, 0], np.int64)

# targets (column TARGET): where a value goes
DROP, X, Y, Z, NX, NY, NZ, CORNERS = -1, 0, 1, 2, 3, 4, 5, 6

# property table columns
IS_LIST, TYPE, COUNT_TYPE, TARGET = 0, 1, 2, 3

# error codes, err[0]; E_BAD_NUMBER and E_NOT_FINITE as in the OBJ reader (2, 3)
E_NONE = 0
E_TRUNCATED = 10  # the data ends inside element err[3], item err[4]
E_BAD_COUNT = 11  # a list count that is not a non-negative integer
E_BAD_INDEX = 12  # a vertex index that is not an integer
E_FEW_CORNERS = 13  # a face with fewer than 3 vertices (err[6]: the count)
E_INDEX_RANGE = 14  # vertex index err[6] outside [0, V)
E_NOT_INTEGER = 15  # a value of an integer property that is not an integer (ASCII)
E_TYPE_RANGE = 16  # an integer err[6] outside its type's range (ASCII); err[5]: the type

#: err[k] meaning: 0 code, 1 token start, 2 token end, 3 element, 4 item, 5 type, 6 value.
ERR_FIELDS = ("code", "tok_start", "tok_end", "element", "item", "type", "value")


@njit(cache=True)
def _set_err(err, code, ts, te, element, item, value):
    err[0] = code
    err[1] = ts
    err[2] = te
    err[3] = element
    err[4] = item
    err[6] = value


@njit(cache=True)
def _skip_space(buf, i, n):
    while i < n and (
        buf[i] == 32 or buf[i] == 9 or buf[i] == 10 or buf[i] == 13 or buf[i] == 11 or buf[i] == 12
    ):
        i += 1
    return i


@njit(cache=True)
def _tok_end(buf, i, n):
    while i < n and not (
        buf[i] == 32 or buf[i] == 9 or buf[i] == 10 or buf[i] == 13 or buf[i] == 11 or buf[i] == 12
    ):
        i += 1
    return i


@njit(cache=True)
def _parse_int(buf, i, n):
    """An optionally signed decimal integer token at buf[i]: (value, end, ok)."""
    e = _tok_end(buf, i, n)
    neg = False
    if i < e and (buf[i] == 45 or buf[i] == 43):
        neg = buf[i] == 45
        i += 1
    if i == e or e - i > 18:
        return 0, e, False
    v = 0
    while i < e:
        c = buf[i]
        if c < 48 or c > 57:
            return 0, e, False
        v = v * 10 + (c - 48)
        i += 1
    return (-v if neg else v), e, True


@njit(cache=True)
def _grow(cv, need):
    if need <= cv.shape[0]:
        return cv
    bigger = np.empty(max(need, 2 * cv.shape[0]), np.int64)
    bigger[: cv.shape[0]] = cv
    return bigger


@njit(cache=True, nogil=True)
def line_end(buf, start, lines):
    """Offset just after the ``lines``-th line feed from ``start`` (-1: there are fewer)."""
    n = buf.shape[0]
    i = start
    for _ in range(lines):
        while i < n and buf[i] != 10:
            i += 1
        if i >= n:
            return -1
        i += 1
    return i


@njit(cache=True, nogil=True)
def parse_ascii(buf, start, e_lo, e_hi, counts, prop_start, props, pow10, nv, nf, has_normals, err):
    """Parse an ASCII body: white-space separated numbers, element after element.

    Parameters
    ----------
    buf : (B,) uint8;  start : offset of element ``e_lo``'s first item (the first
    byte after ``end_header`` for element 0)
    e_lo, e_hi : the elements to parse (all: 0, E); the arrays of the others stay zero
    counts : (E,) int64, items per element;  prop_start : (E + 1,) int64, each
    element's rows of ``props`` (P, 4) int64: IS_LIST, TYPE, COUNT_TYPE, TARGET
    nv, nf : vertices and faces (items of the elements feeding X..NZ and CORNERS)
    err : (7,) int64, out

    Returns
    -------
    vertices : (nv, 3) float64;  normals : (nv or 0, 3) float64;
    face_start : (nf + 1,) int64;  cv : (C,) int64, vertex index per corner;
    end : offset just after the last value read
    """
    n = buf.shape[0]
    vertices = np.zeros((nv, 3))
    normals = np.zeros((nv if has_normals else 0, 3))
    face_start = np.zeros(nf + 1, np.int64)
    cv = np.empty(3 * nf, np.int64)
    k = 0
    i = start
    for e in range(e_lo, e_hi):
        if prop_start[e] == prop_start[e + 1]:
            continue  # no properties: its items take no bytes (any count is harmless)
        for item in range(counts[e]):
            for p in range(prop_start[e], prop_start[e + 1]):
                target = props[p, TARGET]
                i = _skip_space(buf, i, n)
                if i >= n:
                    _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                    return vertices, normals, face_start, cv[:k], i
                if props[p, IS_LIST] == 0:
                    t = props[p, TYPE]
                    if target != DROP and t < T_FLOAT32:  # an integer property in use
                        iv, end, ok = _parse_int(buf, i, n)
                        if not ok:
                            _set_err(err, E_NOT_INTEGER, i, end, e, item, 0)
                            err[5] = t
                            return vertices, normals, face_start, cv[:k], i
                        if iv < INT_MIN[t] or iv > INT_MAX[t]:
                            _set_err(err, E_TYPE_RANGE, i, end, e, item, iv)
                            err[5] = t
                            return vertices, normals, face_start, cv[:k], i
                        if target <= Z:
                            vertices[item, target] = iv
                        else:
                            normals[item, target - NX] = iv
                        i = end
                        continue
                    value, end, status = parse_float(buf, i, n, pow10)
                    if status == E_BAD_NUMBER or (status != 0 and target >= X and target <= Z):
                        _set_err(err, status, i, end, e, item, 0)
                        return vertices, normals, face_start, cv[:k], i
                    if target >= X and target <= Z:
                        vertices[item, target] = value
                    elif target >= NX and target <= NZ:  # a bad normal: the caller drops them
                        normals[item, target - NX] = value if status == 0 else np.nan
                    i = end
                    continue
                m, end, ok = _parse_int(buf, i, n)
                if not ok or m < 0:
                    _set_err(err, E_BAD_COUNT, i, end, e, item, 0)
                    return vertices, normals, face_start, cv[:k], i
                if m > INT_MAX[props[p, COUNT_TYPE]]:
                    _set_err(err, E_TYPE_RANGE, i, end, e, item, m)
                    err[5] = props[p, COUNT_TYPE]
                    return vertices, normals, face_start, cv[:k], i
                if target == CORNERS and m < 3:
                    _set_err(err, E_FEW_CORNERS, i, end, e, item, m)
                    return vertices, normals, face_start, cv[:k], i
                i = end
                if m > (n - i + 1) // 2:  # each value needs a separator and a digit
                    _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                    return vertices, normals, face_start, cv[:k], i
                if target == CORNERS:
                    cv = _grow(cv, k + m)
                for _ in range(m):
                    i = _skip_space(buf, i, n)
                    if i >= n:
                        _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                        return vertices, normals, face_start, cv[:k], i
                    if target == CORNERS:
                        v, end, ok = _parse_int(buf, i, n)
                        if not ok:
                            _set_err(err, E_BAD_INDEX, i, end, e, item, 0)
                            return vertices, normals, face_start, cv[:k], i
                        if v < INT_MIN[props[p, TYPE]] or v > INT_MAX[props[p, TYPE]]:
                            _set_err(err, E_TYPE_RANGE, i, end, e, item, v)
                            err[5] = props[p, TYPE]
                            return vertices, normals, face_start, cv[:k], i
                        if v < 0 or v >= nv:
                            _set_err(err, E_INDEX_RANGE, i, end, e, item, v)
                            return vertices, normals, face_start, cv[:k], i
                        cv[k] = v
                        k += 1
                    else:
                        value, end, status = parse_float(buf, i, n, pow10)
                        if status == E_BAD_NUMBER:
                            _set_err(err, status, i, end, e, item, 0)
                            return vertices, normals, face_start, cv[:k], i
                    i = end
                if target == CORNERS:
                    face_start[item + 1] = k
    return vertices, normals, face_start, cv[:k], i


@njit(cache=True)
def parse_binary(buf, start, counts, prop_start, props, nv, nf, has_normals, big, err):
    """Parse a binary body (little or big endian); parameters and results as
    :func:`parse_ascii`, ``big`` selects big-endian values."""
    n = buf.shape[0]
    vertices = np.zeros((nv, 3))
    normals = np.zeros((nv if has_normals else 0, 3))
    face_start = np.zeros(nf + 1, np.int64)
    cv = np.empty(3 * nf, np.int64)
    scratch = np.zeros(8, np.uint8)  # a value's bytes in machine (little-endian) order
    as_f32 = scratch[:4].view(np.float32)
    as_f64 = scratch.view(np.float64)
    k = 0
    i = start
    for e in range(counts.shape[0]):
        if prop_start[e] == prop_start[e + 1]:
            continue  # no properties: its items take no bytes (any count is harmless)
        for item in range(counts[e]):
            for p in range(prop_start[e], prop_start[e + 1]):
                target = props[p, TARGET]
                if props[p, IS_LIST] == 0:
                    t = props[p, TYPE]
                    size = SIZES[t]
                    if i + size > n:
                        _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                        return vertices, normals, face_start, cv[:k]
                    if target != DROP:
                        for b in range(size):
                            scratch[b] = buf[i + size - 1 - b] if big else buf[i + b]
                        if t == T_FLOAT32:
                            value = np.float64(as_f32[0])
                        elif t == T_FLOAT64:
                            value = as_f64[0]
                        else:
                            value = np.float64(_int_of(scratch, size, SIGNED[t]))
                        if target <= Z and not np.isfinite(value):
                            _set_err(err, E_NOT_FINITE, i, i + size, e, item, 0)
                            return vertices, normals, face_start, cv[:k]
                        if target <= Z:
                            vertices[item, target] = value
                        elif target <= NZ:
                            normals[item, target - NX] = value
                    i += size
                    continue
                ct, vt = props[p, COUNT_TYPE], props[p, TYPE]
                csize, vsize = SIZES[ct], SIZES[vt]
                if i + csize > n:
                    _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                    return vertices, normals, face_start, cv[:k]
                for b in range(csize):
                    scratch[b] = buf[i + csize - 1 - b] if big else buf[i + b]
                if ct >= T_FLOAT32:
                    _set_err(err, E_BAD_COUNT, i, i + csize, e, item, 0)
                    return vertices, normals, face_start, cv[:k]
                m = _int_of(scratch, csize, SIGNED[ct])
                if m < 0:
                    _set_err(err, E_BAD_COUNT, i, i + csize, e, item, m)
                    return vertices, normals, face_start, cv[:k]
                if target == CORNERS and m < 3:
                    _set_err(err, E_FEW_CORNERS, i, i + csize, e, item, m)
                    return vertices, normals, face_start, cv[:k]
                i += csize
                if i + m * vsize > n:
                    _set_err(err, E_TRUNCATED, n, n, e, item, 0)
                    return vertices, normals, face_start, cv[:k]
                if target == CORNERS:
                    if vt >= T_FLOAT32:
                        _set_err(err, E_BAD_INDEX, i, i + vsize, e, item, 0)
                        return vertices, normals, face_start, cv[:k]
                    cv = _grow(cv, k + m)
                    for _ in range(m):
                        for b in range(vsize):
                            scratch[b] = buf[i + vsize - 1 - b] if big else buf[i + b]
                        v = _int_of(scratch, vsize, SIGNED[vt])
                        if v < 0 or v >= nv:
                            _set_err(err, E_INDEX_RANGE, i, i + vsize, e, item, v)
                            return vertices, normals, face_start, cv[:k]
                        cv[k] = v
                        k += 1
                        i += vsize
                    face_start[item + 1] = k
                else:
                    i += m * vsize
    return vertices, normals, face_start, cv[:k]


@njit(cache=True)
def _int_of(scratch, size, signed):
    """The little-endian integer in scratch[:size], sign-extended when ``signed``."""
    v = np.int64(0)
    for b in range(size):
        v |= np.int64(scratch[b]) << (8 * b)
    if signed and size < 8 and v >= (np.int64(1) << (8 * size - 1)):
        v -= np.int64(1) << (8 * size)
    return v
