"""Welding repeated positions into one vertex (STL's corners), as a numba kernel.

An STL file stores every triangle's three corners and no vertex list: the
reader makes equal corners one vertex (docs/spec/shading.md section 4),
numbered in the order of first occurrence. The kernel keeps an open-addressing
hash table of the positions seen (their coordinates' bit patterns, mixed into
64 bits), comparing coordinates exactly on every probe; its numpy twin
(:func:`termshade.plain.weld.weld_kernel`) sorts the keys instead.
"""

from __future__ import annotations

import numpy as np

from termshade import kernels
from termshade.jit import njit
from termshade.plain.weld import MIX  # the key's constants, shared with the twin


@njit(cache=True)
def _mix(k):
    """splitmix64's finaliser of the uint64 ``k`` (:data:`termshade.plain.weld.MIX`)."""
    k ^= k >> np.uint64(30)
    k *= np.uint64(MIX[0])
    k ^= k >> np.uint64(27)
    k *= np.uint64(MIX[1])
    k ^= k >> np.uint64(31)
    return k


@njit(cache=True)
def _weld_kernel(bits, index, first):
    """Number the distinct rows of ``bits`` (N, 3) uint64 by first occurrence.

    Writes ``index`` (N,) int64, the number of each row's position, and ``first``
    (N,) int64, whose first M entries are the row of each number's first
    occurrence; returns M. The key of a row is that of
    :func:`termshade.plain.weld.position_key`.
    """
    n = bits.shape[0]
    size, log2 = 16, 4
    while size < 2 * n:  # at most half full: short probe runs
        size, log2 = size * 2, log2 + 1
    table = np.full(size, -1, np.int64)  # slot -> number, -1 empty
    # the slot is the key's top bits (the mix reaches all of them)
    shift = np.uint64(64 - log2)
    m = 0
    for i in range(n):
        x, y, z = bits[i, 0], bits[i, 1], bits[i, 2]
        key = _mix(_mix(_mix(x) ^ y) ^ z)
        slot = np.int64(key >> shift)
        while True:
            g = table[slot]
            if g < 0:
                table[slot] = m
                first[m] = i
                index[i] = m
                m += 1
                break
            j = first[g]
            if bits[j, 0] == x and bits[j, 1] == y and bits[j, 2] == z:
                index[i] = g
                break
            slot = (slot + 1) & (size - 1)
    return m


def weld(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each distinct position of ``vertices`` once, in the order of its first occurrence.

    Positions are the same when their coordinates are equal (0.0 and -0.0 are).

    Parameters
    ----------
    vertices : ndarray, shape (N, 3), float

    Returns
    -------
    unique : ndarray, shape (M, 3), float64
        ``vertices[first]`` for the first occurrence ``first`` of each position, in
        increasing order of ``first``.
    index : ndarray, shape (N,), int64
        ``unique[index] == vertices``.
    """
    v = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3) + 0.0  # -0.0 -> 0.0
    index = np.empty(len(v), np.int64)
    first = np.empty(len(v), np.int64)
    if len(v) == 0:
        return v, index
    weld_rows = kernels.pick(_weld_kernel, "weld:weld_kernel", len(v) // 3)
    m = weld_rows(v.view(np.uint64), index, first)
    return v[first[:m]], index
