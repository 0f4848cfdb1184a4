"""Splitting polygons into triangles (docs/spec/shading.md §4), in numpy.

The twin of :mod:`termshade.io._triangulate`, with the same results bit for
bit: a polygon is projected onto the plane of its Newell normal, where it
winds counter-clockwise; a convex polygon (or a degenerate one) is split as a
fan from its first corner, any other by ear clipping. An m-gon gives m - 2
triangles.

Polygons are handled in groups of equal corner count m. For a group, the
projection and the convexity test are done for all its polygons at once,
with the kernel's own floating-point operations in the kernel's order (so
every decision comes out the same). Concave quads are clipped at once too;
the remaining polygons (concave, with five or more corners) go through a
Python loop that follows the kernel step by step.

Corner numbers below are local: corner k of a polygon is its k-th corner,
``cv[face_start[p] + k]``.
"""

from __future__ import annotations

import math

import numpy as np

# Borderline for the winding test of m > 4 corners: np.arctan2 may differ from
# math.atan2 (the kernel's) by a few ulp, so a total turning this close to the
# threshold is summed again with math.atan2.
_TURNING_MARGIN = 1e-9


def _minus(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a - b``, in place in ``a`` (a temporary)."""
    a -= b
    return a


def _project(coords: np.ndarray, corners: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """2-D coordinates of n polygons of m corners in their Newell planes.

    Parameters
    ----------
    coords : ndarray, shape (3, V), float64
        Vertex x, y and z.
    corners : ndarray, shape (m + 1, n), int64
        Vertex index of corner k of polygon i at ``[k, i]``, and corner 0
        again in the last row.

    Returns
    -------
    x, y : ndarray, shape (m, n), float64
        Corner coordinates in the plane (u, v) of the Newell normal n, with
        (u, v, n) right-handed, so the polygon winds counter-clockwise; taken
        relative to corner 0 and scaled by a power of two.
    ext : ndarray, shape (n,), float64
        Largest absolute coordinate, -1.0 for a degenerate polygon (zero
        Newell normal). The coordinates of those are meaningless.
    """
    m, n = corners.shape[0] - 1, corners.shape[1]
    pe = np.take(coords, corners, axis=1)  # (3, m + 1, n): corners 0 .. m - 1, 0
    # Scale by a power of two (exact) that brings the largest coordinate to [0.5, 1), so
    # that products and squares neither overflow nor underflow. (A NaN coordinate makes
    # the Newell normal NaN below, so the polygon is degenerate whatever big is.)
    rows = pe.reshape(-1, n)
    big = np.maximum(rows.max(axis=0), -rows.min(axis=0))
    s = np.ldexp(1.0, -np.clip(np.frexp(big)[1], -1021, 1023))
    pe *= s
    (px, py, pz), (qx, qy, qz) = pe[:, :m], pe[:, 1:]  # corners k and k + 1
    o2x, o2y, o2z = 2 * pe[:, 0]
    # Newell normal, summed corner by corner from 0.0 as the kernel does
    tx, ty, tz = py - qy, pz - qz, px - qx
    tx *= _minus(pz + qz, o2z)
    ty *= _minus(px + qx, o2x)
    tz *= _minus(py + qy, o2y)
    nx, ny, nz = np.zeros(n), np.zeros(n), np.zeros(n)
    for k in range(m):
        nx += tx[k]
        ny += ty[k]
        nz += tz[k]
    norm = np.sqrt(nx * nx + ny * ny + nz * nz)
    degenerate = ~(big > 0.0) | ~(norm > 0.0)
    nx, ny, nz = nx / norm, ny / norm, nz / norm
    # u: perpendicular to n, built from the axis least aligned with n
    ax, ay, az = np.abs(nx), np.abs(ny), np.abs(nz)
    first = (ax <= ay) & (ax <= az)
    second = ~first & (ay <= az)
    ux = np.where(first, 0.0, np.where(second, nz, -ny))
    uy = np.where(first, -nz, np.where(second, 0.0, nx))
    uz = np.where(first, ny, np.where(second, -nx, 0.0))
    un = np.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux / un, uy / un, uz / un
    vx = ny * uz - nz * uy  # v = n x u
    vy = nz * ux - nx * uz
    vz = nx * uy - ny * ux
    d = pe[:, :m] - pe[:, :1]  # corner - corner 0
    x = d[0] * ux
    x += d[1] * uy
    x += d[2] * uz
    y = d[0] * vx
    y += d[1] * vy
    y += d[2] * vz
    # the kernel's max() skips NaN (from an infinite coordinate)
    ext = np.fmax(
        np.fmax.reduce(np.abs(x), axis=0, initial=0.0),
        np.fmax.reduce(np.abs(y), axis=0, initial=0.0),
    )
    return x, y, np.where(degenerate, -1.0, ext)


def _cross(xa, ya, xb, yb, xc, yc):
    """z of (b - a) x (c - b): > 0 for a left turn at b (any broadcastable shapes)."""
    return (xb - xa) * (yc - yb) - (yb - ya) * (xc - xb)


def _edges_at_corners(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
    """Edge into (a) and out of (b) each corner: ax, ay, bx, by, each (m, n)."""
    ex = np.concatenate([x[-1:], x, x[:1]])  # corners m - 1, 0 .. m - 1, 0
    ey = np.concatenate([y[-1:], y, y[:1]])
    ex = ex[1:] - ex[:-1]  # row k: corner k - 1 -> k
    ey = ey[1:] - ey[:-1]
    return ex[:-1], ey[:-1], ex[1:], ey[1:]


def _is_convex(x: np.ndarray, y: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """All turns left (or straight) and, above four corners, one winding; shape (n,)."""
    ax, ay, bx, by = _edges_at_corners(x, y)
    c = ax * by
    c -= ay * bx
    convex = ~(c < -eps).any(axis=0)
    if x.shape[0] > 4 and convex.any():
        d = ax * bx
        d += ay * by
        convex[convex] = _winds_once(c[:, convex], d[:, convex])
    return convex


def _winds_once(c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The turning angles sum to 2 pi (within 1), shape (n,): the kernel's winding test."""
    turning = np.zeros(c.shape[1])
    angles = np.arctan2(c, d)
    for k in range(c.shape[0]):
        turning += angles[k]
    off = np.abs(turning - 2.0 * math.pi)
    once = off < 1.0
    for i in np.flatnonzero(np.abs(off - 1.0) < _TURNING_MARGIN):
        total = 0.0
        for ck, dk in zip(c[:, i].tolist(), d[:, i].tolist(), strict=True):
            total += math.atan2(ck, dk)
        once[i] = abs(total - 2.0 * math.pi) < 1.0
    return once


def _quad_corner(x: np.ndarray, y: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """The corner the kernel clips first from a non-convex quad, shape (n,), int64.

    The first proper ear (a left turn whose opposite corner is not inside
    it), else the first straight corner, else the sharpest left turn.
    """
    prev = (np.roll(x, 1, axis=0), np.roll(y, 1, axis=0))
    nxt = (np.roll(x, -1, axis=0), np.roll(y, -1, axis=0))
    opp = (np.roll(x, 2, axis=0), np.roll(y, 2, axis=0))
    here = (x, y)
    c = _cross(*prev, *here, *nxt)

    def same(a, b):
        return (a[0] == b[0]) & (a[1] == b[1])

    inside = (
        (_cross(*prev, *here, *opp) >= -eps)
        & (_cross(*here, *nxt, *opp) >= -eps)
        & (_cross(*nxt, *prev, *opp) >= -eps)
    )
    ear = (c > eps) & (same(opp, prev) | same(opp, here) | same(opp, nxt) | ~inside)
    straight = np.abs(c) <= eps
    sharpest = np.argmax(np.where(np.isnan(c), -np.inf, c), axis=0)
    return np.where(
        ear.any(axis=0),
        np.argmax(ear, axis=0),
        np.where(straight.any(axis=0), np.argmax(straight, axis=0), sharpest),
    )


# --- ear clipping of one polygon, step by step as in the kernel ---------------------------


def _cross_at(xy: list[tuple[float, float]], i: int, j: int, k: int) -> float:
    ax = xy[j][0] - xy[i][0]
    ay = xy[j][1] - xy[i][1]
    bx = xy[k][0] - xy[j][0]
    by = xy[k][1] - xy[j][1]
    return ax * by - ay * bx


def _same(xy: list[tuple[float, float]], i: int, j: int) -> bool:
    return xy[i][0] == xy[j][0] and xy[i][1] == xy[j][1]


def _is_ear(xy, nxt: list[int], p: int, k: int, q: int, eps: float) -> bool:
    """Corner k (between p and q) turns left and no other corner lies in (p, k, q)."""
    if _cross_at(xy, p, k, q) <= eps:
        return False
    j = nxt[q]
    while j != p:
        if (
            not (_same(xy, j, p) or _same(xy, j, k) or _same(xy, j, q))
            and _cross_at(xy, p, k, j) >= -eps
            and _cross_at(xy, k, q, j) >= -eps
            and _cross_at(xy, q, p, j) >= -eps
        ):
            return False
        j = nxt[j]
    return True


def _pick_ear(xy, nxt: list[int], prv: list[int], start: int, left: int, eps: float) -> int:
    """A corner to clip: a proper ear, else a straight corner, else the sharpest left turn."""
    k = start
    for _ in range(left):
        if _is_ear(xy, nxt, prv[k], k, nxt[k], eps):
            return k
        k = nxt[k]
    best, best_c = start, -math.inf
    k = start
    for _ in range(left):
        c = _cross_at(xy, prv[k], k, nxt[k])
        if abs(c) <= eps:
            return k
        if c > best_c:
            best, best_c = k, c
        k = nxt[k]
    return best


def ear_clip(
    xy: list[tuple[float, float]], eps: float
) -> tuple[list[tuple[int, int, int]], list[int]]:
    """Ear-clip one counter-clockwise polygon (the kernel's ``ear_clip``).

    Parameters
    ----------
    xy : list of (float, float)
        The m corners in the plane.
    eps : float
        Tolerance of the turn tests.

    Returns
    -------
    triangles : list of (int, int, int)
        m - 2 triangles of local corner numbers, in clipping order.
    bits : list of int
        Per triangle, which of its edges (0: first-second, 1: second-third,
        2: third-first) are polygon edges.
    """
    m = len(xy)
    nxt = [(k + 1) % m for k in range(m)]
    prv = [(k - 1) % m for k in range(m)]
    orig = [1] * m  # edge k -> nxt[k] is a polygon edge
    triangles, bits = [], []
    left, start = m, 0
    while left > 3:
        k = _pick_ear(xy, nxt, prv, start, left, eps)
        p, q = prv[k], nxt[k]
        triangles.append((p, k, q))
        bits.append(orig[p] | orig[k] << 1)
        nxt[p], prv[q], orig[p] = q, p, 0
        left -= 1
        start = q
    p = start
    k = nxt[p]
    q = nxt[k]
    triangles.append((p, k, q))
    bits.append(orig[p] | orig[k] << 1 | orig[q] << 2)
    return triangles, bits


# --- all polygons -------------------------------------------------------------------------

# Polygons projected at once: (m, n) arrays of about this many corners stay in the cache.
_CHUNK_CORNERS = 65536


def _clip_chunk(
    coords: np.ndarray,
    face_start: np.ndarray,
    cv: np.ndarray,
    polys: np.ndarray,
    m: int,
    first_tri: np.ndarray,
    corner: np.ndarray,
    bits: np.ndarray,
) -> None:
    """Re-split those of the polygons ``polys`` (all of m >= 4 corners) that are not fans.

    ``corner`` (T, 3) (the corner number of each triangle corner) and
    ``bits`` (T,) hold every polygon's fan and are overwritten in place for
    the polygons the kernel ear-clips.
    """
    corners = cv[face_start[polys][None, :] + (np.arange(m + 1) % m)[:, None]]
    with np.errstate(all="ignore"):
        x, y, ext = _project(coords, corners)
        eps = 1e-12 * ext * ext
        clip = ~((ext <= 0.0) | _is_convex(x, y, eps))
        if not clip.any():
            return
        x, y, eps, polys = x[:, clip], y[:, clip], eps[clip], polys[clip]
        t0, a = first_tri[polys], face_start[polys][:, None]
        if m == 4:  # triangles (k - 1, k, k + 1) and (k + 1, k + 2, k + 3), k clipped first
            k = _quad_corner(x, y, eps)[:, None]
            corner[t0] = a + (k + [3, 0, 1]) % 4
            corner[t0 + 1] = a + (k + [1, 2, 3]) % 4
            bits[t0] = bits[t0 + 1] = 3
            return
    xs, ys = x.T.tolist(), y.T.tolist()
    for i, (t, start) in enumerate(zip(t0.tolist(), a[:, 0].tolist(), strict=True)):
        triangles, b = ear_clip(list(zip(xs[i], ys[i], strict=True)), float(eps[i]))
        corner[t : t + m - 2] = np.add(triangles, start)
        bits[t : t + m - 2] = b


def triangulate(
    vertices: np.ndarray, face_start: np.ndarray, cv: np.ndarray, cn: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Split every face into triangles, as :func:`termshade.io._triangulate.triangulate`.

    Parameters
    ----------
    vertices : ndarray, shape (V, 3), float64
    face_start : ndarray, shape (P + 1,), int64
        Corners of face p are ``face_start[p]:face_start[p + 1]`` (at least 3).
    cv, cn : ndarray, shape (C,), int64
        Vertex and normal index per corner.

    Returns
    -------
    faces : ndarray, shape (F, 3), int64
    polygon : ndarray, shape (F,), int64
        The face each triangle comes from.
    edges : ndarray, shape (F,), uint8
        Bit j set when triangle edge j (corners j, j + 1) is a polygon edge.
    face_normals : ndarray, shape (F, 3), int64
        ``cn`` of each triangle corner.
    """
    coords = np.ascontiguousarray(np.asarray(vertices, np.float64).T)  # (3, V)
    face_start = np.asarray(face_start, np.int64)
    cv, cn = np.asarray(cv, np.int64), np.asarray(cn, np.int64)
    count = np.diff(face_start)  # corners per polygon
    index = np.arange(count.size)
    first_tri = face_start[:-1] - face_start[0] - 2 * index
    polygon = np.repeat(index, count - 2)
    # Every polygon as a fan: triangle t (k-th of polygon p, k = t - first_tri[p]) has
    # corners fs[p] + (0, k + 1, k + 2), where fs[p] + k + 1 = t + 2 p + fs[0] + 1.
    corner = np.empty((polygon.size, 3), np.int64)
    corner[:, 0] = face_start[:-1][polygon]
    np.add(np.arange(polygon.size), 2 * polygon + (face_start[0] + 1), out=corner[:, 1])
    np.add(corner[:, 1], 1, out=corner[:, 2])
    # its edges: bit 1 (corner 1 -> 2) always, bit 0 in the first, bit 2 in the last
    bits = np.full(polygon.size, 2, np.uint8)
    bits[first_tri] |= 1
    bits[first_tri + count - 3] |= 4
    polygons_of_size = np.bincount(count) if count.size else np.zeros(0, np.int64)
    for m in (np.flatnonzero(polygons_of_size[4:]) + 4).tolist():
        polys = np.flatnonzero(count == m)
        step = max(_CHUNK_CORNERS // m, 1)
        for a in range(0, polys.size, step):
            _clip_chunk(coords, face_start, cv, polys[a : a + step], m, first_tri, corner, bits)
    faces = cv[corner]
    return faces, polygon, bits, faces.copy() if cn is cv else cn[corner]
