"""Twin of the polygon-splitting kernel (:mod:`termshade.io._triangulate`).

``triangulate`` -> :func:`triangulate` (same signature and results), used by
``split_polygons`` for meshes that are not all triangles. Polygons are
grouped by corner count: every group's Newell projection and convexity test
is computed with numpy, in the kernel's order of operations (so the same
floating-point results), convex polygons are split as fans at once, and the
others are ear-clipped one by one by the line-for-line :func:`ear_clip`.
"""

from __future__ import annotations

import math

import numpy as np


# ------------------------------------------------------------------ one polygon (the spec)

def _cross(xy, i, j, k) -> float:
    """z of (xy[j] - xy[i]) x (xy[k] - xy[j]): > 0 for a left turn at j."""
    ax = xy[j][0] - xy[i][0]
    ay = xy[j][1] - xy[i][1]
    bx = xy[k][0] - xy[j][0]
    by = xy[k][1] - xy[j][1]
    return ax * by - ay * bx


def _inside(xy, p, a, b, c, eps) -> bool:
    return (_cross(xy, a, b, p) >= -eps and _cross(xy, b, c, p) >= -eps
            and _cross(xy, c, a, p) >= -eps)


def _same(xy, i, j) -> bool:
    return xy[i][0] == xy[j][0] and xy[i][1] == xy[j][1]


def _is_ear(xy, nxt, p, k, q, eps) -> bool:
    if _cross(xy, p, k, q) <= eps:
        return False
    j = nxt[q]
    while j != p:
        if not (_same(xy, j, p) or _same(xy, j, k) or _same(xy, j, q)):
            if _inside(xy, j, p, k, q, eps):
                return False
        j = nxt[j]
    return True


def _pick_ear(xy, nxt, prv, start, left, eps) -> int:
    """A corner to clip: a proper ear, else a straight corner, else the most convex."""
    k = start
    for _ in range(left):
        if _is_ear(xy, nxt, prv[k], k, nxt[k], eps):
            return k
        k = nxt[k]
    best, best_c = start, -math.inf
    k = start
    for _ in range(left):
        c = _cross(xy, prv[k], k, nxt[k])
        if abs(c) <= eps:
            return k
        if c > best_c:
            best_c, best = c, k
        k = nxt[k]
    return best


def ear_clip(xy, m: int, eps: float) -> tuple[list[tuple[int, int, int]], list[int]]:
    """Ear-clip an m-gon ``xy`` (m pairs of floats, counter-clockwise).

    Returns m - 2 triangles of local corner numbers and their polygon-edge bits
    (1: edge p-k, 2: edge k-q, 4: edge q-p is a polygon edge).
    """
    nxt = [(k + 1) % m for k in range(m)]
    prv = [(k - 1) % m for k in range(m)]
    orig = [1] * m                        # edge k -> nxt[k] is a polygon edge
    tris, bits = [], []
    left, start = m, 0
    while left > 3:
        k = _pick_ear(xy, nxt, prv, start, left, eps)
        p, q = prv[k], nxt[k]
        tris.append((p, k, q))
        bits.append(orig[p] | (orig[k] << 1))
        nxt[p], prv[q] = q, p
        orig[p] = 0
        left -= 1
        start = q
    p = start
    k = nxt[p]
    q = nxt[k]
    tris.append((p, k, q))
    bits.append(orig[p] | (orig[k] << 1) | (orig[q] << 2))
    return tris, bits


# ------------------------------------------------------------------ polygons of m corners at once

def project(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """2-D coordinates of polygons in their Newell planes (the kernel's ``_project``).

    Parameters
    ----------
    corners : ndarray, shape (P, m, 3), float64

    Returns
    -------
    xy : ndarray, shape (P, m, 2), float64
        Counter-clockwise in the plane, in coordinates scaled by a power of two.
    ext : ndarray, shape (P,), float64
        The largest absolute coordinate, -1.0 for a degenerate polygon.
    """
    count, m = corners.shape[:2]
    big = np.abs(corners).max(axis=(1, 2))
    ok = big > 0.0
    # 2 ** -(exponent of big), the exponent clamped to [-1021, 1023]
    exponent = np.frexp(np.where(ok, big, 1.0))[1]
    s = np.ldexp(1.0, -np.clip(exponent, -1021, 1023))
    c = corners * s[:, None, None]
    o = c[:, 0]
    n = np.zeros((count, 3))
    for k in range(m):                    # Newell sums in the kernel's order
        p, q = c[:, k], c[:, (k + 1) % m]
        n[:, 0] += (p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2] - 2 * o[:, 2])
        n[:, 1] += (p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0] - 2 * o[:, 0])
        n[:, 2] += (p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1] - 2 * o[:, 1])
    nx, ny, nz = n[:, 0], n[:, 1], n[:, 2]
    norm = np.sqrt(nx * nx + ny * ny + nz * nz)
    ok &= norm > 0.0
    norm = np.where(ok, norm, 1.0)
    nx, ny, nz = nx / norm, ny / norm, nz / norm
    # u: perpendicular to n, from the axis least aligned with n
    ax, ay, az = np.abs(nx), np.abs(ny), np.abs(nz)
    first = (ax <= ay) & (ax <= az)
    second = ~first & (ay <= az)
    zero = np.zeros(count)
    ux = np.where(first, zero, np.where(second, nz, -ny))
    uy = np.where(first, -nz, np.where(second, zero, nx))
    uz = np.where(first, ny, np.where(second, -nx, zero))
    un = np.sqrt(ux * ux + uy * uy + uz * uz)
    un = np.where(un > 0, un, 1.0)
    ux, uy, uz = ux / un, uy / un, uz / un
    vx = ny * uz - nz * uy                # v = n x u
    vy = nz * ux - nx * uz
    vz = nx * uy - ny * ux
    d = c - o[:, None, :]
    xy = np.empty((count, m, 2))
    xy[:, :, 0] = d[:, :, 0] * ux[:, None] + d[:, :, 1] * uy[:, None] + d[:, :, 2] * uz[:, None]
    xy[:, :, 1] = d[:, :, 0] * vx[:, None] + d[:, :, 1] * vy[:, None] + d[:, :, 2] * vz[:, None]
    ext = np.abs(xy).max(axis=(1, 2))
    return xy, np.where(ok, ext, -1.0)


def is_convex(xy: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """The kernel's ``_is_convex`` of each polygon ``xy`` (P, m, 2): all turns left
    (or straight within ``eps`` (P,)) and, above 4 corners, one winding."""
    count, m = xy.shape[:2]
    convex = np.ones(count, bool)
    turning = np.zeros(count)
    for k in range(m):
        i, j = (k - 1) % m, (k + 1) % m
        a, b, c = xy[:, i], xy[:, k], xy[:, j]
        cr = (b[:, 0] - a[:, 0]) * (c[:, 1] - b[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - b[:, 0])
        convex &= ~(cr < -eps)
        d = (b[:, 0] - a[:, 0]) * (c[:, 0] - b[:, 0]) + (b[:, 1] - a[:, 1]) * (c[:, 1] - b[:, 1])
        turning += np.arctan2(cr, d)
    if m > 4:
        convex &= np.abs(turning - 2.0 * math.pi) < 1.0
    return convex


def triangulate(vertices: np.ndarray, face_start: np.ndarray, cv: np.ndarray, cn: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Split every face into triangles (the kernel ``_triangulate.triangulate``).

    Parameters
    ----------
    vertices : (V, 3) float64;  face_start : (P + 1,) int64;  cv, cn : (C,) int64

    Returns
    -------
    faces : (F, 3) int64;  polygon : (F,) int64;  edges : (F,) uint8;
    face_normals : (F, 3) int64 (``cn`` of each triangle corner)
    """
    m_of = np.diff(face_start)
    nt = np.maximum(m_of - 2, 0)
    first_tri = np.concatenate(([0], np.cumsum(nt)))
    total = int(first_tri[-1])
    local = np.zeros((total, 3), np.int64)          # corner numbers within the polygon
    edges = np.zeros(total, np.uint8)
    polygon = np.repeat(np.arange(m_of.size), nt)
    for m in np.unique(m_of[m_of >= 3]).tolist():
        polys = np.flatnonzero(m_of == m)
        k = np.arange(m - 2)
        rows = first_tri[polys][:, None] + k[None, :]          # (P, m - 2) triangle slots
        fan = np.ones(polys.size, bool)
        if m > 3:
            corners = vertices[cv[face_start[polys][:, None] + np.arange(m)]]
            xy, ext = project(corners)
            eps = 1e-12 * ext * ext
            fan = (ext <= 0.0) | is_convex(xy, eps)
        local[rows[fan]] = np.stack([np.zeros_like(k), k + 1, k + 2], axis=1)
        edges[rows[fan]] = (2 | (k == 0) | ((k == m - 3) << 2)).astype(np.uint8)
        for p in np.flatnonzero(~fan):
            tris, bits = ear_clip(xy[p].tolist(), m, float(eps[p]))
            local[rows[p]] = tris
            edges[rows[p]] = bits
    corner = face_start[polygon][:, None] + local
    return cv[corner], polygon, edges, cn[corner]
