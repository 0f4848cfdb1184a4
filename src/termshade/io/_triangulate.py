"""Splitting polygons into triangles (docs/spec/shading.md §4), as a numba kernel.

A polygon is projected onto the plane of its Newell normal, where it winds
counter-clockwise. A convex polygon is split as a fan from its first vertex;
any other polygon by ear clipping, which never creates a triangle outside the
polygon. Triangles keep the polygon's winding. An n-gon always gives n - 2
triangles, degenerate ones included (the renderer skips zero-area triangles).
"""

from __future__ import annotations

import math

import numpy as np

from termshade import kernels, speedups
from termshade.jit import njit


@njit(cache=True)
def _project(vertices, cv, a, m, xy):
    """2-D coordinates of polygon corners cv[a:a+m] in its Newell plane.

    Fills ``xy`` (shape (>= m, 2)) so that the polygon winds counter-clockwise
    and returns the largest absolute coordinate, or -1.0 when the Newell
    normal is zero (a degenerate polygon). The coordinates are those of the
    corners scaled by a power of two (only shapes and turns are read from them).
    """
    # Work in coordinates scaled by a power of two (exact) that brings the largest
    # to [0.5, 1): differences, products and squares of coordinates near 1e308 or
    # 1e-308 would otherwise overflow to inf or underflow to 0.
    big = 0.0
    for k in range(m):
        for c in range(3):
            big = max(big, abs(vertices[cv[a + k], c]))
    if not big > 0.0:
        return -1.0
    s = math.ldexp(1.0, -min(max(math.frexp(big)[1], -1021), 1023))
    nx = 0.0
    ny = 0.0
    nz = 0.0
    o = vertices[cv[a]] * s
    for k in range(m):
        p = vertices[cv[a + k]] * s
        q = vertices[cv[a + (k + 1) % m]] * s
        nx += (p[1] - q[1]) * (p[2] + q[2] - 2 * o[2])
        ny += (p[2] - q[2]) * (p[0] + q[0] - 2 * o[0])
        nz += (p[0] - q[0]) * (p[1] + q[1] - 2 * o[1])
    norm = math.sqrt(nx * nx + ny * ny + nz * nz)
    if not norm > 0.0:
        return -1.0
    nx /= norm
    ny /= norm
    nz /= norm
    # u: perpendicular to n, built from the axis least aligned with n
    if abs(nx) <= abs(ny) and abs(nx) <= abs(nz):
        ux, uy, uz = 0.0, -nz, ny
    elif abs(ny) <= abs(nz):
        ux, uy, uz = nz, 0.0, -nx
    else:
        ux, uy, uz = -ny, nx, 0.0
    un = math.sqrt(ux * ux + uy * uy + uz * uz)
    ux /= un
    uy /= un
    uz /= un
    vx = ny * uz - nz * uy  # v = n x u, so (u, v, n) is right-handed
    vy = nz * ux - nx * uz
    vz = nx * uy - ny * ux
    ext = 0.0
    for k in range(m):
        p = vertices[cv[a + k]] * s
        dx = p[0] - o[0]
        dy = p[1] - o[1]
        dz = p[2] - o[2]
        xy[k, 0] = dx * ux + dy * uy + dz * uz
        xy[k, 1] = dx * vx + dy * vy + dz * vz
        ext = max(ext, abs(xy[k, 0]), abs(xy[k, 1]))
    return ext


@njit(cache=True)
def _cross(xy, i, j, k):
    """z of (xy[j] - xy[i]) x (xy[k] - xy[j]): > 0 for a left turn at j."""
    ax = xy[j, 0] - xy[i, 0]
    ay = xy[j, 1] - xy[i, 1]
    bx = xy[k, 0] - xy[j, 0]
    by = xy[k, 1] - xy[j, 1]
    return ax * by - ay * bx


@njit(cache=True)
def _is_convex(xy, m, eps):
    """All turns left (or straight), and the boundary winds exactly once."""
    turning = 0.0
    for k in range(m):
        i = (k - 1) % m
        j = (k + 1) % m
        c = _cross(xy, i, k, j)
        if c < -eps:
            return False
        d = (xy[k, 0] - xy[i, 0]) * (xy[j, 0] - xy[k, 0]) + (xy[k, 1] - xy[i, 1]) * (
            xy[j, 1] - xy[k, 1]
        )
        turning += math.atan2(c, d)
    return m <= 4 or abs(turning - 2.0 * math.pi) < 1.0


@njit(cache=True)
def _inside(xy, p, a, b, c, eps):
    """Point p inside or on triangle (a, b, c) (counter-clockwise)."""
    return (
        _cross(xy, a, b, p) >= -eps and _cross(xy, b, c, p) >= -eps and _cross(xy, c, a, p) >= -eps
    )


@njit(cache=True)
def _same(xy, i, j):
    return xy[i, 0] == xy[j, 0] and xy[i, 1] == xy[j, 1]


@njit(cache=True)
def _is_ear(xy, nxt, p, k, q, eps):
    if _cross(xy, p, k, q) <= eps:
        return False
    j = nxt[q]
    while j != p:
        if not (_same(xy, j, p) or _same(xy, j, k) or _same(xy, j, q)):
            if _inside(xy, j, p, k, q, eps):
                return False
        j = nxt[j]
    return True


@njit(cache=True)
def _pick_ear(xy, nxt, prv, start, left, eps):
    """A corner to clip: a proper ear, else a straight corner, else any."""
    k = start
    for _ in range(left):
        if _is_ear(xy, nxt, prv[k], k, nxt[k], eps):
            return k
        k = nxt[k]
    best = start
    best_c = -np.inf
    k = start
    for _ in range(left):
        c = _cross(xy, prv[k], k, nxt[k])
        if abs(c) <= eps:
            return k
        if c > best_c:
            best_c = c
            best = k
        k = nxt[k]
    return best


@njit(cache=True)
def ear_clip(xy, m, eps, out, bits):
    """Ear-clip an m-gon given by xy[:m] (counter-clockwise).

    Writes m - 2 triangles of local corner numbers into ``out`` (shape
    (>= m - 2, 3)) and their polygon-edge bits into ``bits``.
    """
    nxt = np.empty(m, np.int64)
    prv = np.empty(m, np.int64)
    orig = np.ones(m, np.uint8)  # edge k -> nxt[k] is a polygon edge
    for k in range(m):
        nxt[k] = (k + 1) % m
        prv[k] = (k - 1) % m
    left = m
    start = 0
    t = 0
    while left > 3:
        k = _pick_ear(xy, nxt, prv, start, left, eps)
        p = prv[k]
        q = nxt[k]
        out[t, 0] = p
        out[t, 1] = k
        out[t, 2] = q
        bits[t] = orig[p] | (orig[k] << 1)
        t += 1
        nxt[p] = q
        prv[q] = p
        orig[p] = 0
        left -= 1
        start = q
    p = start
    k = nxt[p]
    q = nxt[k]
    out[t, 0] = p
    out[t, 1] = k
    out[t, 2] = q
    bits[t] = orig[p] | (orig[k] << 1) | (orig[q] << 2)


@njit(cache=True)
def triangulate(vertices, face_start, cv, cn):
    """Split every face into triangles.

    Parameters
    ----------
    vertices : ndarray, shape (V, 3), float64
    face_start : ndarray, shape (P + 1,), int64
        Corners of face p are ``face_start[p]:face_start[p + 1]``.
    cv, cn : ndarray, shape (C,), int64
        Vertex and normal index per corner.

    Returns
    -------
    faces : ndarray, shape (F, 3), int64
    polygon : ndarray, shape (F,), int64
    edges : ndarray, shape (F,), uint8
    face_normals : ndarray, shape (F, 3), int64
        ``cn`` of each triangle corner.
    """
    nf = face_start.size - 1
    total = 0
    mmax = 3
    for p in range(nf):
        m = face_start[p + 1] - face_start[p]
        total += m - 2
        mmax = max(mmax, m)
    faces = np.empty((total, 3), np.int64)
    polygon = np.empty(total, np.int64)
    edges = np.empty(total, np.uint8)
    fn = np.empty((total, 3), np.int64)
    xy = np.empty((mmax, 2), np.float64)
    loc = np.empty((mmax, 3), np.int64)
    bits = np.empty(mmax, np.uint8)
    t = 0
    for p in range(nf):
        a = face_start[p]
        m = face_start[p + 1] - a
        if m == 3:
            nt = 1
            loc[0, 0], loc[0, 1], loc[0, 2] = 0, 1, 2
            bits[0] = 7
        else:
            nt = m - 2
            ext = _project(vertices, cv, a, m, xy)
            eps = 1e-12 * ext * ext
            if ext <= 0.0 or _is_convex(xy, m, eps):
                for k in range(nt):
                    loc[k, 0], loc[k, 1], loc[k, 2] = 0, k + 1, k + 2
                    bits[k] = 2 | (1 if k == 0 else 0) | (4 if k == nt - 1 else 0)
            else:
                ear_clip(xy, m, eps, loc, bits)
        for k in range(nt):
            for j in range(3):
                faces[t, j] = cv[a + loc[k, j]]
                fn[t, j] = cn[a + loc[k, j]]
            polygon[t] = p
            edges[t] = bits[k]
            t += 1
    return faces, polygon, edges, fn


def split_polygons(
    vertices: np.ndarray, face_start: np.ndarray, cv: np.ndarray, cn: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`triangulate`, with the common all-triangle mesh done without copying.

    Same parameters and results; every face must have at least three corners
    (both readers refuse fewer), so when there are three times as many
    corners as faces every face has exactly three, and the faces are ``cv``
    as (F, 3) rows (the kernel would give the same, at a cost per triangle).
    ``TERMSHADE_FAST_PATHS=0`` (:mod:`termshade.speedups`) sends them through the
    kernel too.
    """
    n = face_start.size - 1
    if cv.size == 3 * n and speedups.on(speedups.FAST_PATHS):
        return (
            cv.reshape(n, 3),
            np.arange(n, dtype=np.int64),
            np.full(n, 7, np.uint8),
            cn.reshape(n, 3),
        )
    if kernels.compiled(n):
        return triangulate(vertices, face_start, cv, cn)
    from termshade.plain import triangulate as twin

    return twin.triangulate(vertices, face_start, cv, cn)
