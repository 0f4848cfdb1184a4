"""Twin of the kernel of :mod:`termshade.io._weld`: ``_weld_kernel`` -> :func:`weld_kernel`.

Instead of a hash table, the positions are sorted by their 64-bit key (one argsort);
a run of equal keys is one position when the coordinates agree, which is checked; if
two different positions share a key, the coordinates themselves are sorted.
"""

from __future__ import annotations

import numpy as np

MIX = (0xBF58476D1CE4E5B9, 0x94D049BB133111EB)
"""The multipliers of splitmix64's finaliser ``mix``: ``k ^= k >> 30; k *= M0;
k ^= k >> 27; k *= M1; k ^= k >> 31`` (modulo 2^64), every bit of ``k`` reaching
every bit of the result. A position's key is ``mix(mix(mix(x) ^ y) ^ z)`` of its
coordinates' bit patterns: a line of points along one axis spreads over all keys
(with products and shifts alone, points (0, 0, z) used a quarter of the table's
slots and the probing went quadratic)."""


def mix(k: np.ndarray) -> np.ndarray:
    """splitmix64's finaliser of ``k`` (N,) uint64, in place; returns ``k``."""
    with np.errstate(over="ignore"):  # products modulo 2^64
        k ^= k >> np.uint64(30)
        k *= np.uint64(MIX[0])
        k ^= k >> np.uint64(27)
        k *= np.uint64(MIX[1])
        k ^= k >> np.uint64(31)
    return k


def position_key(bits: np.ndarray) -> np.ndarray:
    """The kernel's key (N,) uint64 of the bit patterns (N, 3) uint64 of positions."""
    x, y, z = bits.T.copy()  # (3, N) a copy: for N = 1 the transpose is a view
    key = mix(x)
    key ^= y
    key = mix(key)
    key ^= z
    return mix(key)


def weld_kernel(bits: np.ndarray, index: np.ndarray, first: np.ndarray) -> int:
    """Number the distinct rows of ``bits`` (N, 3) uint64, N >= 1, by first occurrence
    (the kernel's outputs: ``index`` (N,) and ``first[:M]``; returns M)."""
    key = position_key(bits)
    order = np.argsort(key, kind="stable")  # stable: a run starts at its first occurrence
    key = key[order]
    same_key = key[1:] == key[:-1]
    rows = bits[order]
    same = same_key & (rows[1:] == rows[:-1]).all(axis=1)
    if (same_key & ~same).any():  # two positions share a key: sort the coordinates
        order = np.lexsort((bits[:, 2], bits[:, 1], bits[:, 0]))  # stable as well
        rows = bits[order]
        same = (rows[1:] == rows[:-1]).all(axis=1)
    starts = np.concatenate([[True], ~same])
    run = np.cumsum(starts) - 1  # (N,) the run of each sorted row
    firsts = order[starts]  # (M,) the first occurrence of each position
    number = np.empty(len(firsts), np.int64)
    number[np.argsort(firsts, kind="stable")] = np.arange(len(firsts))
    index[order] = number[run]
    m = len(firsts)
    first[:m] = np.sort(firsts)
    return m
