"""Twins of the PLY body kernels (:mod:`termshade.io._plyparse`), with numpy.

``line_end``, ``parse_ascii`` and ``parse_binary`` have the kernels'
signatures and results, so :mod:`termshade.io.ply` can use this module in
place of ``_plyparse`` (``K``) as it is; the constants are the kernels' own.

:func:`parse_ascii` splits the body into white-space separated tokens and
reads each element as a table: an element without lists is ``count`` rows of
its properties; an element with one list property has rows of one length
when every item's list has the first item's length (the usual case), else
the row starts are found by a walk over the list counts. Values are parsed
column-wise (:func:`termshade.plain.objparse.parse_numbers`, the kernel's
``parse_float`` bit for bit). Whenever something does not fit, a value is
malformed or out of range, or the data end early, the whole call is redone
by :func:`.plyscalar.parse_ascii`, which finds the kernel's error.

:func:`parse_binary` is :func:`.plyscalar.parse_binary`: the reader calls it
only when its numpy record path gives up (lists of varying length, or
something to report), and then a value-by-value walk is what is needed.
"""

from __future__ import annotations

import numpy as np

from termshade.io._objparse import E_BAD_NUMBER, E_NOT_FINITE  # noqa: F401
from termshade.io._plyparse import (  # noqa: F401
    CORNERS,
    COUNT_TYPE,
    DROP,
    E_BAD_COUNT,
    E_BAD_INDEX,
    E_FEW_CORNERS,
    E_INDEX_RANGE,
    E_NONE,
    E_NOT_INTEGER,
    E_TRUNCATED,
    E_TYPE_RANGE,
    ERR_FIELDS,
    INT_MAX,
    INT_MIN,
    IS_LIST,
    NX,
    NY,
    NZ,
    SIGNED,
    SIZES,
    T_FLOAT32,
    T_FLOAT64,
    T_INT8,
    T_INT16,
    T_INT32,
    T_UINT8,
    T_UINT16,
    T_UINT32,
    TARGET,
    TYPE,
    X,
    Y,
    Z,
)
from termshade.plain import plyscalar
from termshade.plain.objparse import MAX_TOKEN, TokenMatrix, parse_numbers
from termshade.plain.plyscalar import parse_binary  # noqa: F401

_SPACE = np.zeros(256, bool)
_SPACE[list(b" \t\n\r\x0b\x0c")] = True


def line_end(buf: np.ndarray, start: int, lines: int) -> int:
    """Offset just after the ``lines``-th line feed from ``start`` (-1: there are fewer)."""
    if lines <= 0:
        return start
    lf = np.flatnonzero(buf[start:] == 10)
    return int(start + lf[lines - 1] + 1) if lf.size >= lines else -1


def parse_ints(
    buf: np.ndarray, start: np.ndarray, end: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``_parse_int`` of the tokens ``buf[start:end]``: ``[sign] digits``, 1 to 18 digits.

    Returns (value (T,) int64, ok (T,) bool).
    """
    if start.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, bool)
    m = TokenMatrix(buf, start, end)
    sign = m.is_at(np.zeros_like(m.length), 2).astype(np.int64)  # 2: objparse's sign class
    value, ok = m.digits(sign, m.length)
    count = m.length - sign
    ok &= (count >= 1) & (count <= 18) & (end - start <= MAX_TOKEN)
    return np.where(m.mat[0] == 45, -value, value), ok


class _Misfit(Exception):
    """The body is not read here; :func:`.plyscalar.parse_ascii` reads it."""


def _tokens(buf: np.ndarray, start: int) -> tuple[np.ndarray, np.ndarray]:
    word = ~_SPACE[buf[start:]]
    edge = np.diff(word.view(np.int8), prepend=np.int8(0), append=np.int8(0))
    return np.flatnonzero(edge == 1) + start, np.flatnonzero(edge == -1) + start


def parse_ascii(buf, start, e_lo, e_hi, counts, prop_start, props, pow10, nv, nf, has_normals, err):
    """Parse an ASCII body (parameters and results as the kernel ``parse_ascii``).

    Returns
    -------
    vertices : (nv, 3) float64;  normals : (nv or 0, 3) float64;
    face_start : (nf + 1,) int64;  cv : (C,) int64;  end : int
    """
    try:
        return _parse_table(buf, start, e_lo, e_hi, counts, prop_start, props, nv, nf, has_normals)
    except _Misfit:
        return plyscalar.parse_ascii(
            buf, start, e_lo, e_hi, counts, prop_start, props, pow10, nv, nf, has_normals, err
        )


def _parse_table(buf, start, e_lo, e_hi, counts, prop_start, props, nv, nf, has_normals):
    ts, te = _tokens(buf, start)
    out = {
        "vertices": np.zeros((nv, 3)),
        "normals": np.zeros((nv if has_normals else 0, 3)),
        "face_start": np.zeros(nf + 1, np.int64),
        "cv": np.zeros(0, np.int64),
    }
    pos = 0  # next token
    for e in range(e_lo, e_hi):
        rows = props[prop_start[e] : prop_start[e + 1]]
        if len(rows) == 0 or counts[e] == 0:
            continue
        lists = np.flatnonzero(rows[:, IS_LIST])
        if len(lists) > 1:
            raise _Misfit
        count = int(counts[e])
        if len(lists) == 0:
            need = count * len(rows)
            if pos + need > ts.size:
                raise _Misfit  # the data end early
            first = pos + len(rows) * np.arange(count)
            for p, row in enumerate(rows):
                _scalar_column(buf, ts[first + p], te[first + p], row, out)
            pos += need
            continue
        at = int(lists[0])  # the list, after `at` scalars
        item_start, m = _list_items(buf, ts, te, pos, count, at, len(rows) - at - 1)
        for p, row in enumerate(rows):
            if p == at:
                _list_column(buf, ts, te, item_start + at, m, row, nv, out)
            else:
                k = item_start + p + (m if p > at else 0)
                _scalar_column(buf, ts[k], te[k], row, out)
        pos = int(item_start[-1] + len(rows) + m[-1])
    end = int(te[pos - 1]) if pos else start
    return out["vertices"], out["normals"], out["face_start"], out["cv"], end


def _list_items(buf, ts, te, pos, count, before, after) -> tuple[np.ndarray, np.ndarray]:
    """First token of each item (count,) and its list length (count,), for items of
    ``before`` scalars, a list and ``after`` scalars from token ``pos`` on."""
    if pos + before >= ts.size:
        raise _Misfit
    m0, ok = parse_ints(
        buf, ts[pos + before : pos + before + 1], te[pos + before : pos + before + 1]
    )
    if not ok[0] or m0[0] < 0:
        raise _Misfit
    stride = before + 1 + int(m0[0]) + after
    item_start = pos + stride * np.arange(count)
    if item_start[-1] + stride <= ts.size:
        m, ok = parse_ints(buf, ts[item_start + before], te[item_start + before])
        if ok.all() and (m == m0[0]).all():
            return item_start, m
    # lists of varying length: walk the counts (all tokens read as integers once)
    m_all, ok_all = parse_ints(buf, ts[pos:], te[pos:])
    counts_at = np.where(ok_all & (m_all >= 0), m_all, -1).tolist()
    starts = []
    j = 0
    for _ in range(count):
        if j + before >= len(counts_at) or counts_at[j + before] < 0:
            raise _Misfit
        starts.append(j)
        j += before + 1 + counts_at[j + before] + after
    if pos + j > ts.size:
        raise _Misfit
    item_start = pos + np.array(starts, np.int64)
    return item_start, np.array([counts_at[s + before] for s in starts], np.int64)


def _scalar_column(buf, s, e, row, out) -> None:
    """One scalar property of every item, tokens ``buf[s:e]`` (count,)."""
    _, t, _, target = (int(x) for x in row)
    if target != DROP and t < T_FLOAT32:  # an integer property in use
        value, ok = parse_ints(buf, s, e)
        if not (ok.all() and (value >= INT_MIN[t]).all() and (value <= INT_MAX[t]).all()):
            raise _Misfit
        value = value.astype(np.float64)
    else:
        value, ok = parse_numbers(buf, s, e)
        if not (ok & (e - s <= MAX_TOKEN)).all():
            raise _Misfit  # not a finite number: the kernel decides
    if X <= target <= Z:
        out["vertices"][:, target] = value
    elif NX <= target <= NZ:
        out["normals"][:, target - NX] = value


def _list_column(buf, ts, te, count_at, m, row, nv, out) -> None:
    """A list property: counts at tokens ``count_at`` (items,), lengths ``m``."""
    _, t, ct, target = (int(x) for x in row)
    if (m > INT_MAX[ct]).any() or (target == CORNERS and (m < 3).any()):
        raise _Misfit
    # token of each list value: count_at[i] + 1 + 0..m[i]-1
    total = int(m.sum())
    first = np.repeat(count_at + 1 - np.concatenate(([0], np.cumsum(m)[:-1])), m)
    k = first + np.arange(total)
    if target != CORNERS:
        _, ok = parse_numbers(buf, ts[k], te[k])
        if not (ok & (te[k] - ts[k] <= MAX_TOKEN)).all():
            raise _Misfit
        return
    v, ok = parse_ints(buf, ts[k], te[k])
    if not (
        ok.all()
        and (v >= max(0, int(INT_MIN[t]))).all()
        and (v <= INT_MAX[t]).all()
        and (v < nv).all()
    ):
        raise _Misfit
    out["cv"] = v
    out["face_start"][1 : m.size + 1] = np.cumsum(m)
