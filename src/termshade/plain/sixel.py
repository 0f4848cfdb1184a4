"""Sixel bands in numpy and Python: the twin of ``_bands_kernel`` in
:mod:`termshade.output.sixel`, byte for byte.

For each band of six rows, a colour's six bits per column are the sum of
``(index == c) << k`` over the band's rows k; runs of equal characters are
found with :func:`numpy.diff` and written ``!N c`` when longer than three.
"""

from __future__ import annotations

import numpy as np

__all__ = ["bands_kernel", "nearest_kernel"]

_WEIGHTS = (1 << np.arange(6, dtype=np.int32))[:, None]


def _runs(chars: np.ndarray) -> bytes:
    """Run-length encoded sixel characters (1-D uint8 array)."""
    edges = np.flatnonzero(np.diff(chars)) + 1
    starts = np.concatenate([[0], edges])
    lengths = np.diff(np.concatenate([starts, [len(chars)]]))
    parts = []
    for start, length in zip(starts.tolist(), lengths.tolist(), strict=True):
        ch = bytes([int(chars[start])])
        parts.append(b"!%d" % length + ch if length > 3 else ch * length)
    return b"".join(parts)


def _band(index: np.ndarray, drawn: np.ndarray) -> bytes:
    rows = index.shape[0]
    parts = []
    for c in _first_use_order(index, drawn):
        bits = (((index == c) & drawn).astype(np.int32) * _WEIGHTS[:rows]).sum(axis=0)
        used = np.flatnonzero(bits)
        chars = (63 + bits[: used[-1] + 1]).astype(np.uint8)
        parts.append(b"#%d" % c + _runs(chars))
    return b"$".join(parts) + b"-"


def _first_use_order(index: np.ndarray, drawn: np.ndarray) -> list[int]:
    """Colours of a band in the order the kernel meets them: row by row, left to right."""
    values = index[drawn]  # row-major: row by row, left to right
    _, first = np.unique(values, return_index=True)
    return [int(values[i]) for i in np.sort(first)]


def bands_kernel(index: np.ndarray, drawn: np.ndarray, colors: int, out: np.ndarray) -> int:
    """Write the sixel data of ``index`` (H, W) uint8 where ``drawn`` (H, W) bool into
    ``out`` (uint8); return the number of bytes (as the kernel does)."""
    data = b"".join(
        _band(index[top : top + 6], drawn[top : top + 6]) for top in range(0, index.shape[0], 6)
    )
    out[: len(data)] = np.frombuffer(data, np.uint8)
    return len(data)


def nearest_kernel(
    rgb: np.ndarray,
    palette: np.ndarray,
    threshold: np.ndarray,
    spread: float,
    shift: int,
    cache: np.ndarray,
    out: np.ndarray,
) -> None:
    """Twin of ``_nearest_kernel``: every node met is looked up once, all at once
    (:func:`numpy.unique`), with the same integer distances and the first of equal
    ones, so the indices are the kernel's."""
    height, width = rgb.shape[:2]
    levels = 256 >> shift
    t = np.tile(threshold, (-(-height // 8), -(-width // 8)))[:height, :width] * spread
    v = np.clip(np.floor(rgb.astype(np.float64) + t[..., None] + 0.5), 0, 255).astype(np.int64)
    q = v >> shift
    node = (q[..., 0] * levels + q[..., 1]) * levels + q[..., 2]
    nodes, inverse = np.unique(node, return_inverse=True)
    centre = np.stack(
        [nodes // (levels * levels), nodes // levels % levels, nodes % levels], axis=1
    ) * (1 << shift) + ((1 << shift) >> 1)
    d = ((centre[:, None, :] - palette[None, :, :].astype(np.int64)) ** 2).sum(axis=2)
    best = np.argmin(d, axis=1)
    cache[nodes] = best
    out[:] = best[inverse.reshape(height, width)]
