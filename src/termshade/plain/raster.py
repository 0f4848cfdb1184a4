"""Rasterisation in plain numpy: the twin of the numba kernels in :mod:`termshade.raster`.

Same functions, same arguments, same in-place outputs, the same pixels. The
kernels walk the triangles one by one and test every pixel of each one's box;
this module does the same arithmetic, in the same order for each number, for a
batch of triangles (then of their fragments) at a time, so depths and
barycentrics come out bit for bit.

Spaces
------
- object space, the mesh's own coordinates; ``mv`` takes them to
- view space: camera at the origin looking down -z; then
- clip space ``(x_c, y_c, w) = (sx x, sy y, d)`` with eye depth ``d = -z``
  (orthographic: ``w = 1``); then
- screen pixels ``X = (x_c / w + 1) W / 2``, ``Y = (1 - y_c / w) H / 2``: the
  origin at the image's top left corner, y down, pixel ``(i, j)`` centred at
  ``(i + 1/2, j + 1/2)``.

Fixed point and the top-left rule
---------------------------------
Screen positions are snapped to 1/256 pixel, ``X_f = floor(256 X + 1/2)`` as an
int64; pixel centre ``i`` is at ``256 i + 128``. The edge function of the
directed edge a -> b at point p,

    E(a, b, p) = (b - a) x (p - a) = dx (p_y - a_y) - dy (p_x - a_x),

is then an exact integer (|E| < 2^60 inside the guard band). With the corners
ordered so that the doubled area ``E(v0, v1, v2)`` is positive, a pixel centre
is inside when all three edge functions ``e0 = E(v1, v2, p)``,
``e1 = E(v2, v0, p)``, ``e2 = E(v0, v1, p)`` are > 0, or = 0 on a *top* edge
(horizontal, ``dy == 0, dx > 0``: the triangle lies below it) or a *left* edge
(``dy < 0``); written ``e + bias >= 0``, bias 0 on those edges and -1 on the
others. Two triangles sharing an edge see it in opposite directions, so
exactly one of them owns a pixel centre on it.

Along a row of pixel centres E changes by ``-256 dy`` per pixel, so the pixels
of row j inside a triangle form one span, found exactly with integer floor
division; fragments are made only inside the spans.

Depth test
----------
The kernels draw fragment after fragment and keep one when its float32 depth
is strictly less than the stored one: a pixel ends up showing the first of its
nearest fragments. Here every fragment gets the key ``(depth, drawing order)``
and each pixel keeps its least key; a pixel's initial depth counts as drawn
before every fragment, so an equal depth never replaces it. Batches can then be
resolved in any order.

Steps of :func:`rasterize`
--------------------------
1. vertices to view space, clip space and fixed-point screen positions
   (:func:`screen_vertices`);
2. faces with all corners inside the near plane and the guard band: culling,
   zero area, empty boxes, beyond the far plane (:func:`whole_triangles`);
   the others are clipped in clip space, a face at a time in Python, into fans
   of screen triangles (:func:`clipped_triangles`, rare);
   Steps 1 and 2 take :data:`BLOCK` vertices or faces at a time: a dense mesh's
   first passes are then a few small temporaries used again and again, not a
   dozen arrays as long as the mesh, each of whose pages the system must first
   map (a 1.1M-triangle scan's first frame: 20-30 ms less); with two CPUs the blocks
   run in two halves on two threads (:func:`in_halves`; numpy lets go of the GIL
   inside each operation);
3. the pixel centres inside each screen triangle (:func:`fragments`), their
   perspective-correct weights and depth, the depth test (:class:`DepthTest`)
   and the writes, a batch of fragments at a time.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Iterator
from typing import NamedTuple

import numpy as np

from termshade.facing import back_faces, screen_back, view_back
from termshade.speedups import RASTER_THREADS
from termshade.speedups import on as switched_on
from termshade.threads import cpu_count, run_all

SUB_BITS = 8
SUB = 1 << SUB_BITS  # sub-pixel steps per pixel
HALF = SUB // 2
GUARD = float(1 << 21)  # pixels: larger screen coordinates are clipped away

FAN = 8  # drawing order of fan triangle t of face f: FAN f + t (a clipped polygon: <= 8 corners)
ROWS_PER_BATCH = 1 << 13  # triangle rows set up at once
FRAGMENTS_PER_BATCH = 1 << 14  # fragments (or line samples) shaded and depth-tested at once
BLOCK = 1 << 15  # vertices or faces of a first pass at a time (their temporaries: ~1 MB)
THREADED_FROM = 4  # blocks from which a first pass runs on two threads
_EYE3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


# ---------------------------------------------------------------- vertices


def to_view(positions: np.ndarray, mv: np.ndarray) -> np.ndarray:
    """Object-space points to view space: ``mv[:3, :3] @ p + mv[:3, 3]``.

    Parameters
    ----------
    positions : ndarray, shape (S, 3), float64
    mv : ndarray, shape (4, 4), float64

    Returns
    -------
    ndarray, shape (S, 3), float64
    """
    return np.ascontiguousarray(view_space(positions, mv).T)


def view_space(positions: np.ndarray, mv: np.ndarray) -> np.ndarray:
    """:func:`to_view` as rows x, y, z: shape (3, S), the layout used below (numpy
    gathers from 1-D rows much faster than rows of a 2-D array). Summed left to
    right, as the kernel does (``@`` may round differently)."""
    p = np.asarray(positions, np.float64)
    out = np.empty((3, p.shape[0]))

    def blocks(starts: range) -> None:  # in blocks: small temporaries, reused
        for s in starts:
            x, y, z = p[s : s + BLOCK, 0], p[s : s + BLOCK, 1], p[s : s + BLOCK, 2]
            for r in range(3):
                out[r, s : s + BLOCK] = mv[r, 0] * x + mv[r, 1] * y + mv[r, 2] * z + mv[r, 3]

    in_halves(blocks, p.shape[0])
    return out


def clip_coords(
    view: np.ndarray, perspective: bool, sx: float, sy: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """View-space points (rows x, y, z of shape (3, ...)) to clip space ``x_c, y_c, w``
    and eye depth ``d``, each (...)."""
    d = -view[2]
    w = d if perspective else np.ones_like(d)
    return sx * view[0], sy * view[1], w, d


def fixed(v: np.ndarray) -> np.ndarray:
    """Pixels (float64) to the nearest 1/256 pixel, int64: ``floor(256 v + 1/2)``."""
    return np.floor(v * SUB + 0.5).astype(np.int64)


def first_centre(a):
    """Index of the first pixel whose centre is at or after fixed-point a (a ceiling).

    ``>>`` on int64 is an arithmetic shift, so it floors also for negative a.
    """
    return -((HALF - a) >> SUB_BITS)


def last_centre(a):
    """Index of the last pixel whose centre is at or before fixed-point a (a floor)."""
    return (a - HALF) >> SUB_BITS


class Vertices(NamedTuple):
    """Screen positions of the mesh vertices, each of shape (S,).

    inside : bool, in front of the near plane and within the guard band; faces
        with a corner not inside are clipped
    x, y : int64, fixed-point screen position (0 where not inside)
    inv_w : float64, 1/w (-1 where not inside)
    depth : float64, eye depth d
    box : int64, four int16 packed in one number for a single gather per corner:
        the first column and row of pixel centres at or after the vertex and the
        last ones at or before it, ``(i0, i1, j0, j1)``, clamped to [-1, W] and
        [-1, H]. A face's box of pixel centres (clamped to the image) is the min,
        max, min, max over its corners (:func:`centre_box`).
    """

    inside: np.ndarray
    x: np.ndarray
    y: np.ndarray
    inv_w: np.ndarray
    depth: np.ndarray
    box: np.ndarray


def screen_vertices(
    view: np.ndarray, perspective: bool, sx: float, sy: float, near: float, width: int, height: int
) -> Vertices:
    """Project view-space vertices (3, S) to fixed-point screen positions, a block of
    :data:`BLOCK` vertices at a time (each number as for all at once: the arithmetic is
    elementwise; the blocks keep the temporaries small and their memory reused)."""
    count = view.shape[1]
    inside = np.empty(count, bool)
    x, y, box = np.empty(count, np.int64), np.empty(count, np.int64), np.empty((count, 4), np.int16)
    inv_w, depth = np.empty(count), np.empty(count)

    def blocks(starts: range) -> None:
        for s in starts:
            e = min(s + BLOCK, count)
            _screen_block(
                view[:, s:e],
                perspective,
                sx,
                sy,
                near,
                width,
                height,
                (inside[s:e], x[s:e], y[s:e], inv_w[s:e], depth[s:e], box[s:e]),
            )

    in_halves(blocks, count)
    return Vertices(inside, x, y, inv_w, depth, box.view(np.int64)[:, 0])


def _screen_block(view, perspective, sx, sy, near, width, height, out) -> None:
    """:func:`screen_vertices` of the vertices (3, B) into ``out``: its six arrays' blocks."""
    inside_out, x_out, y_out, inv_w_out, depth_out, box = out
    xc, yc, w, d = clip_coords(view, perspective, sx, sy)
    g = GUARD / max(width, height)  # the guard band, |x_c / w| <= g, in clip units
    inside = ~((d < near) | (np.abs(xc) > g * w) | (np.abs(yc) > g * w))
    if not inside.all():
        xc, yc, w = np.where(inside, xc, 0.0), np.where(inside, yc, 0.0), np.where(inside, w, 1.0)
    inv_w = np.divide(1.0, w, out=inv_w_out)
    x = fixed((xc * inv_w + 1.0) * (0.5 * width))
    y = fixed((1.0 - yc * inv_w) * (0.5 * height))
    if not inside.all():
        inv_w[~inside] = -1.0
    inside_out[:], x_out[:], y_out[:], depth_out[:] = inside, x, y, d
    # Clamping each corner's value clamps the face's min / max alike; a first index
    # beyond the image (W) or a last one before it (-1) keeps the box empty.
    box[:, 0] = np.clip(first_centre(x), 0, width)
    box[:, 1] = np.clip(last_centre(x), -1, width - 1)
    box[:, 2] = np.clip(first_centre(y), 0, height)
    box[:, 3] = np.clip(last_centre(y), -1, height - 1)


def centre_box(verts: Vertices, corners: list[np.ndarray]) -> list[np.ndarray]:
    """``i_min, i_max, j_min, j_max`` (each (T,) int16) of the pixels whose centres lie in
    the bounding box of the triangles with vertices ``corners`` (3 arrays (T,)), clamped
    to the image; empty when ``i_min > i_max`` or ``j_min > j_max``."""
    a, b, c = (verts.box[k].view(np.int16).reshape(-1, 4) for k in corners)
    lo, hi = np.minimum(np.minimum(a, b), c), np.maximum(np.maximum(a, b), c)
    return [lo[:, 0], hi[:, 1], lo[:, 2], hi[:, 3]]


def is_back(view: np.ndarray, corners: list[np.ndarray], perspective: bool) -> np.ndarray:
    """Back-face test in view space (:func:`termshade.facing.view_back`) of the triangles
    with vertex indices ``corners`` (three (T,) arrays a, b, c) into ``view`` (3, S).
    Returns (T,) bool."""
    (ax, bx, cx), (ay, by, cy), (az, bz, cz) = ([v[k] for k in corners] for v in view)
    return view_back(ax, ay, az, bx, by, bz, cx, cy, cz, perspective)


# ---------------------------------------------------------------- screen triangles
#
# Per-triangle data is kept corner-major: an array of shape (3, T) holds corner k
# of every triangle in row k, so that row operations run over contiguous memory.


def true_at(mask: np.ndarray) -> np.ndarray:
    """Indices (N,) int64 where a (T,) bool array is True (``np.flatnonzero``, faster)."""
    return mask.nonzero()[0]


def rows(arrays: list[np.ndarray], dtype=None) -> np.ndarray:
    """(K, N) array of K arrays (N,) (``np.stack``, with less overhead)."""
    out = np.empty((len(arrays), len(arrays[0])), dtype or arrays[0].dtype)
    for k, a in enumerate(arrays):
        out[k] = a
    return out


def gather(a: np.ndarray, index: np.ndarray) -> np.ndarray:
    """Columns ``index`` of a (K, T) array, (K, N) (row by row: faster than ``a[:, index]``)."""
    out = np.empty((a.shape[0], index.shape[0]), a.dtype)
    for k in range(a.shape[0]):
        out[k] = a[k][index]
    return out


def doubled_area(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``E(v0, v1, v2)`` of (3, T) fixed-point corners, (T,) int64: twice the signed area,
    > 0 when the corners turn clockwise in the image (y down)."""
    return (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0])


class Triangles(NamedTuple):
    """Screen triangles with corners ordered to give a positive area.

    order : (T,) int64, drawing order, ``FAN * face + fan index``
    face : (T,) int64, the mesh face each one draws
    x, y : (3, T) int64, fixed-point corners
    inv_w, depth : (3, T) float64, 1/w and eye depth of the corners
    area : (T,) int64 > 0, the doubled area ``E(v0, v1, v2)``
    box : (4, T) int64, ``i_min, i_max, j_min, j_max``: the pixels whose centres
        lie in the bounding box, clamped to the image (not empty)
    swapped : (T,) bool, corners 1 and 2 of the face were exchanged for a positive area
    corner_bary : (T, 3, 3) float64 or None, ``[t, k]`` = barycentrics on its face of
        corner k of a triangle cut out of a clipped face; None when the corners
        are the face's own (then ``swapped`` says which is which)
    """

    order: np.ndarray
    face: np.ndarray
    x: np.ndarray
    y: np.ndarray
    inv_w: np.ndarray
    depth: np.ndarray
    area: np.ndarray
    box: np.ndarray
    swapped: np.ndarray
    corner_bary: np.ndarray | None


def whole_triangles(
    verts: Vertices, triangles: np.ndarray, valid: np.ndarray, far: float, cull: bool
) -> tuple[Triangles, np.ndarray]:
    """The faces drawn as they are, and the faces (F',) that need clipping.

    A face whose corners are all inside (in front of the near plane and within
    the guard band) is drawn unless it covers no pixel centre, is culled (its
    screen area is >= 0: it faces away), has zero area or lies beyond the far
    plane.
    """
    faces, at, box, cut_faces = _candidates(verts, triangles, valid)
    x, y = verts.x[at], verts.y[at]  # at: (3, T) the corners' vertex indices
    area = doubled_area(x, y)
    depth = verts.depth[at]
    keep = ~screen_back(x[0], y[0], x[1], y[1], x[2], y[2]) if cull else (area != 0)
    keep &= ~((depth[0] > far) & (depth[1] > far) & (depth[2] > far))
    sel = true_at(keep)
    at = gather(at, sel)
    return orient(
        FAN * faces[sel],
        faces[sel],
        gather(x, sel),
        gather(y, sel),
        verts.inv_w[at],
        gather(depth, sel),
        area[sel],
        rows([b[sel] for b in box], np.int64),
        None,
    ), cut_faces


def _candidates(
    verts: Vertices, triangles: np.ndarray, valid: np.ndarray
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray], np.ndarray]:
    """The faces (T,) with all corners inside and a box of pixel centres that is not
    empty, their corners' vertices (3, T), boxes (4 arrays (T,)), and the faces (N,)
    with a corner outside; a block of :data:`BLOCK` faces at a time."""
    all_inside, all_valid = bool(verts.inside.all()), bool(valid.all())
    parts: dict[int, tuple] = {}

    def blocks(starts: range) -> None:
        for s in starts:
            e = min(s + BLOCK, len(triangles))
            if all_valid:
                faces = np.arange(s, e)
                corners = [triangles[s:e, k] for k in range(3)]
            else:
                faces = true_at(valid[s:e]) + s
                corners = [triangles[faces, k] for k in range(3)]
            box = centre_box(verts, corners)
            keep = (box[0] <= box[1]) & (box[2] <= box[3])  # a dense mesh's faces: mostly not
            cut_here = faces[:0]
            if not all_inside:
                inside = verts.inside
                whole = inside[corners[0]] & inside[corners[1]] & inside[corners[2]]
                cut_here = faces[true_at(~whole)]
                keep &= whole
            sel = true_at(keep)
            parts[s] = (faces[sel], [c[sel] for c in corners], [b[sel] for b in box], cut_here)

    in_halves(blocks, len(triangles))
    found = [parts[s] for s in sorted(parts)]  # in the faces' order, as one pass
    if not found:  # no faces
        none = np.arange(0)
        return none, np.zeros((3, 0), np.int64), [np.zeros(0, np.int16)] * 4, none
    faces = np.concatenate([f for f, _, _, _ in found])
    at = rows([np.concatenate([c[k] for _, c, _, _ in found]) for k in range(3)])
    box = [np.concatenate([b[k] for _, _, b, _ in found]) for k in range(4)]
    return faces, at, box, np.concatenate([cut for _, _, _, cut in found])


def in_halves(work: Callable[[range], None], count: int) -> None:
    """``work(starts)`` over the block starts ``range(0, count, BLOCK)``: in two halves on
    two threads when there are :data:`THREADED_FROM` blocks or more and two CPUs (numpy
    lets go of the GIL inside each operation on a block), else at once. ``work`` writes
    each block's results to its own place, so the halves' order does not matter. Both
    threads run under the caller's numpy error settings (``np.errstate`` is per thread:
    a new one would warn where :func:`rasterize` computes on in IEEE arithmetic)."""
    starts = range(0, count, BLOCK)
    if len(starts) < THREADED_FROM or not switched_on(RASTER_THREADS) or cpu_count() < 2:
        work(starts)
        return
    half = len(starts) // 2
    errors = np.geterr()

    def part(these: range) -> None:
        with np.errstate(**errors):
            work(these)

    run_all([lambda: part(starts[:half]), lambda: part(starts[half:])])


def orient(order, face, x, y, inv_w, depth, area, box, corner_bary) -> Triangles:
    """Exchange corners 1 and 2 where the area is negative, so that every area is positive."""
    swapped = area < 0
    if swapped.any():
        for a in (x, y, inv_w, depth):
            a[1], a[2] = np.where(swapped, a[2], a[1]), np.where(swapped, a[1], a[2])
        if corner_bary is not None:
            corner_bary[swapped, 1], corner_bary[swapped, 2] = (
                corner_bary[swapped, 2],
                corner_bary[swapped, 1],
            )
    return Triangles(order, face, x, y, inv_w, depth, np.abs(area), box, swapped, corner_bary)


# ---------------------------------------------------------------- clipping (rare: a loop)


def clipped_triangles(
    view: np.ndarray,
    triangles: np.ndarray,
    faces: np.ndarray,
    perspective: bool,
    sx: float,
    sy: float,
    near: float,
    cull: bool,
    width: int,
    height: int,
) -> Triangles:
    """The fan triangles of the clipped polygons of ``faces``.

    Back faces are culled first with the view-space test (:func:`is_back`);
    fan triangles with no pixel centre in their box or zero area are dropped.
    """
    if cull and faces.size:
        corners = [triangles[faces, k] for k in range(3)]
        faces = faces[true_at(~is_back(view, corners, perspective))]
    g = GUARD / max(width, height)
    out: list[tuple] = []
    for f in faces.tolist():
        xc, yc, w, d = clip_coords(view[:, triangles[f]], perspective, sx, sy)
        poly: list[tuple[float, ...]] = [
            (float(xc[k]), float(yc[k]), float(w[k]), float(d[k]), *_EYE3[k]) for k in range(3)
        ]
        poly = clip_polygon(poly, near, g, perspective)
        for t in range(len(poly) - 2):  # fan (0, t + 1, t + 2)
            corners = [poly[0], poly[t + 1], poly[t + 2]]
            # inside the guard band, as the clip made it in exact arithmetic
            nx = [min(max(c[0] / c[2], -g), g) for c in corners]
            ny = [min(max(c[1] / c[2], -g), g) for c in corners]
            xs = [math.floor((x + 1.0) * 0.5 * width * SUB + 0.5) for x in nx]
            ys = [math.floor((1.0 - y) * 0.5 * height * SUB + 0.5) for y in ny]
            box = (
                max(0, first_centre(min(xs))),
                min(width - 1, last_centre(max(xs))),
                max(0, first_centre(min(ys))),
                min(height - 1, last_centre(max(ys))),
            )
            area = (xs[1] - xs[0]) * (ys[2] - ys[0]) - (ys[1] - ys[0]) * (xs[2] - xs[0])
            if box[0] > box[1] or box[2] > box[3] or area == 0:
                continue
            out.append(
                (
                    FAN * f + t,
                    f,
                    xs,
                    ys,
                    [1.0 / c[2] for c in corners],
                    [c[3] for c in corners],
                    area,
                    box,
                    [c[4:] for c in corners],
                )
            )

    def column(k: int, dtype: type) -> np.ndarray:  # item k of every fan triangle
        return np.array([o[k] for o in out], dtype)

    def corner_rows(k: int, dtype: type, n: int = 3) -> np.ndarray:  # (n, C)
        return np.ascontiguousarray(column(k, dtype).reshape(-1, n).T)

    return orient(
        column(0, np.int64),
        column(1, np.int64),
        corner_rows(2, np.int64),
        corner_rows(3, np.int64),
        corner_rows(4, np.float64),
        corner_rows(5, np.float64),
        column(6, np.int64),
        corner_rows(7, np.int64, 4),
        column(8, np.float64).reshape(-1, 3, 3),
    )


def clip_polygon(
    poly: list[tuple[float, ...]], near: float, g: float, perspective: bool
) -> list[tuple[float, ...]]:
    """Sutherland-Hodgman against the near plane and the four guard-band planes.

    poly : rows ``(x_c, y_c, w, d, b0, b1, b2)`` (b: barycentrics on the face).
    Returns the clipped polygon's rows; fewer than 3 when nothing is left.
    Each intersection is computed from the inside vertex towards the outside
    one, so an edge shared by two faces is cut at the same point for both. A
    point cut at the near plane gets its depth (and perspective w) set to
    ``near`` exactly: interpolating towards a vertex far behind the camera
    can cancel it to 0; a point cut at a guard plane keeps them at ``near`` or
    more for the same reason (vertices 1e100 away cancel there too).
    """
    planes = (
        lambda r: r[3] - near,  # d >= near
        lambda r: g * r[2] - r[0],  # x_c <= g w
        lambda r: g * r[2] + r[0],  # x_c >= -g w
        lambda r: g * r[2] - r[1],  # y_c <= g w
        lambda r: g * r[2] + r[1],
    )  # y_c >= -g w
    for p, plane in enumerate(planes):
        out = []
        n = len(poly)
        for k in range(n):
            a, b = poly[k], poly[(k + 1) % n]
            da, db = plane(a), plane(b)
            if da >= 0.0:
                out.append(a)
            if (da >= 0.0) != (db >= 0.0):
                ins, outs, di, do = (a, b, da, db) if da >= 0.0 else (b, a, db, da)
                t = di / (di - do)
                cut = [u + t * (v - u) for u, v in zip(ins, outs, strict=True)]
                if p == 0:
                    cut[3] = near
                    if perspective:
                        cut[2] = near
                else:  # a guard-band cut stays in front: the same cancellation
                    cut[3] = max(cut[3], near)
                    if perspective:
                        cut[2] = max(cut[2], near)
                out.append(tuple(cut))
        poly = out
        if len(poly) < 3:
            return []
    return poly


# ---------------------------------------------------------------- fragments


def batches(sizes: np.ndarray, limit: int) -> Iterator[tuple[int, int]]:
    """Split ``range(len(sizes))`` into consecutive ``[start, stop)`` holding at most
    ``limit`` in total (or a single item larger than that)."""
    ends = np.cumsum(sizes)
    start = 0
    while start < len(sizes):
        base = ends[start - 1] if start else 0
        stop = max(int(np.searchsorted(ends, base + limit, side="right")), start + 1)
        yield start, stop
        start = stop


def expand(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``owner, offset`` (each (sum(counts),) int64): item ``owner[n]`` repeated, and
    ``offset[n]`` counting 0, 1, ... within each item's run."""
    owner = np.repeat(np.arange(len(counts)), counts)
    starts = np.cumsum(counts) - counts
    return owner, np.arange(owner.size) - starts[owner]


class Fragments(NamedTuple):
    """Pixel centres inside triangles.

    tri : (N,) int64, index into the :class:`Triangles`
    pix : (N,) int64, pixel ``j * W + i``
    e : (3, N) int64, the edge functions ``e0, e1, e2`` there
    """

    tri: np.ndarray
    pix: np.ndarray
    e: np.ndarray


class Edges(NamedTuple):
    """The three edges of triangles, each (3, T) int64: edge k runs from corner k + 1
    to corner k + 2 (opposite corner k), from ``(ax, ay)`` by ``(dx, dy)``; ``bias``
    is 0 on a top or left edge and -1 on the others (see the module notes)."""

    ax: np.ndarray
    ay: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    bias: np.ndarray


def edges(x: np.ndarray, y: np.ndarray) -> Edges:
    """The :class:`Edges` of triangles with (3, T) fixed-point corners."""
    ax, ay = x[[1, 2, 0]], y[[1, 2, 0]]
    dx, dy = x[[2, 0, 1]] - ax, y[[2, 0, 1]] - ay
    bias = ((dy < 0) | ((dy == 0) & (dx > 0))).astype(np.int64) - 1
    return Edges(ax, ay, dx, dy, bias)


def fragments(tris: Triangles, width: int) -> Iterator[Fragments]:
    """The pixel centres inside each triangle by the top-left rule, in batches."""
    box = tris.box
    one = (box[0] == box[1]) & (box[2] == box[3])
    # most triangles of a dense mesh have just one candidate pixel: test it directly
    single = true_at(one)
    for start in range(0, len(single), FRAGMENTS_PER_BATCH):
        yield pixel_fragments(tris, single[start : start + FRAGMENTS_PER_BATCH], width)
    rest = true_at(~one)
    heights = box[3][rest] - box[2][rest] + 1
    for start, stop in batches(heights, ROWS_PER_BATCH):
        yield from row_fragments(tris, rest[start:stop], width)


def coalesced(pieces: Iterator[Fragments], limit: int) -> Iterator[Fragments]:
    """The same fragments, consecutive small batches joined up to about ``limit``
    (fewer numpy calls for a small image)."""
    held: list[Fragments] = []
    size = 0
    for fr in pieces:
        held.append(fr)
        size += len(fr.tri)
        if size >= limit // 2:
            yield join(held)
            held, size = [], 0
    if held:
        yield join(held)


def join(pieces: list[Fragments]) -> Fragments:
    """Fragments one after another, in one batch."""
    if len(pieces) == 1:
        return pieces[0]
    return Fragments(
        np.concatenate([f.tri for f in pieces]),
        np.concatenate([f.pix for f in pieces]),
        np.concatenate([f.e for f in pieces], axis=1),
    )


def pixel_fragments(tris: Triangles, ids: np.ndarray, width: int) -> Fragments:
    """The fragments of triangles ``ids`` whose box is the single pixel ``(i_min, j_min)``."""
    ed = edges(gather(tris.x, ids), gather(tris.y, ids))
    i, j = tris.box[0][ids], tris.box[2][ids]
    e = ed.dx * ((j * SUB + HALF) - ed.ay) - ed.dy * ((i * SUB + HALF) - ed.ax)
    inside = true_at(((e + ed.bias) >= 0).all(axis=0))
    return Fragments(ids[inside], (j * width + i)[inside], gather(e, inside))


def row_fragments(tris: Triangles, ids: np.ndarray, width: int) -> Iterator[Fragments]:
    """The fragments of triangles ``ids``, found a row of pixel centres at a time."""
    ed = edges(gather(tris.x, ids), gather(tris.y, ids))
    box = gather(tris.box, ids)
    # E at the centre of the box's top left pixel
    e_corner = ed.dx * ((box[2] * SUB + HALF) - ed.ay) - ed.dy * ((box[0] * SUB + HALF) - ed.ax)
    # one row per (triangle, j) in the box; E at its first pixel in the box is E one
    # pixel down from the row above (+256 dx), and one pixel right is -256 dy
    rt, dj = expand(box[3] - box[2] + 1)
    e_row = gather(e_corner, rt) + gather(ed.dx, rt) * (SUB * dj)
    step = gather(ed.dy, rt) * SUB
    # the pixel offsets k in [0, i_max - i_min] with lim - step k >= 0 for all three
    # edges, lim = e_row + bias: with q = floor(lim / |step|) (exact integer division),
    # k <= q where step > 0 and k >= ceil(-lim / |step|) = -q where step < 0
    lim = e_row + gather(ed.bias, rt)
    q = lim // np.maximum(np.abs(step), 1)
    lo = np.maximum(np.where(step < 0, -q, 0).max(axis=0), 0)
    hi = np.where(step > 0, q, np.iinfo(np.int64).max).min(axis=0)
    hi = np.minimum(hi, (box[1] - box[0])[rt])
    hi = np.where(((step == 0) & (lim < 0)).any(axis=0), -1, hi)  # an edge < 0 all along
    length = np.maximum(hi - lo + 1, 0)
    e_first = e_row - step * lo
    pix_first = (box[2][rt] + dj) * width + box[0][rt] + lo
    for a, b in batches(length, FRAGMENTS_PER_BATCH):
        fr, off = expand(length[a:b])
        fr += a
        yield Fragments(
            ids[rt[fr]], pix_first[fr] + off, gather(e_first, fr) - gather(step, fr) * off
        )


# ---------------------------------------------------------------- the depth test


def float32_at_most(v: float) -> np.float32:
    """The largest float32 <= v: ``d32 <= v`` holds in float32 exactly when it holds in
    float64, as in the kernels, where float32 is promoted."""
    v32 = np.float32(v)
    return np.nextafter(v32, np.float32(-np.inf)) if v32 > v else v32


def depth_key(depth: np.ndarray) -> np.ndarray:
    """float32 depths (N,) to uint64 ``bits << 32``, ordered as the numbers (-0 as +0)."""
    bits = (depth + np.float32(0.0)).view(np.uint32)
    # sign bit clear: set it; set: flip every bit (then more negative is smaller)
    bits = np.where(bits >> 31 == 1, ~bits, bits | np.uint32(0x80000000))
    return bits.astype(np.uint64) << np.uint64(32)


_INF_KEY = int(depth_key(np.array([np.inf], np.float32))[0])
_work = threading.local()


def key_buffer(n: int) -> np.ndarray:
    """An (n,) uint64 work array, reused within a thread up to 32 MB: a new one for
    every frame would cost a page fault per 4 KB."""
    keys = getattr(_work, "keys", None)
    if keys is None or keys.size != n:
        keys = np.empty(n, np.uint64)
        _work.keys = keys if n <= 1 << 22 else None
    return keys


class DepthTest:
    """The kernels' sequence of strict less-than tests, a batch of fragments at a time.

    ``best`` (H * W,) uint64 holds per pixel the least ``depth_key | (order + 1)``
    so far; the buffer's initial depth counts as order -1, so a fragment at an
    equal depth does not replace it. A NaN in the buffer is never replaced.
    """

    def __init__(self, depth_flat: np.ndarray):
        self.best = key_buffer(depth_flat.size)
        if (depth_flat == np.inf).all():
            self.best.fill(_INF_KEY)
        else:
            self.best[:] = depth_key(depth_flat)
            self.best[np.isnan(depth_flat)] = 0

    def winners(self, pix: np.ndarray, depth: np.ndarray, order: np.ndarray) -> np.ndarray:
        """Indices of the fragments (pix, depth, order: each (N,)) that now hold their pixel."""
        key = depth_key(depth) | (order + 1).astype(np.uint64)
        np.minimum.at(self.best, pix, key)
        return true_at(self.best[pix] == key)


def _flat(a: np.ndarray) -> np.ndarray:
    """A C-contiguous array's flat view (the buffers :func:`termshade.pipeline.visibility`
    makes)."""
    if not a.flags.c_contiguous:
        raise ValueError("plain.raster: the output buffers must be C-contiguous")
    return a.reshape(-1)


# ---------------------------------------------------------------- triangles


def rasterize(
    positions,
    triangles,
    valid,
    mv,
    perspective,
    sx,
    sy,
    near,
    far,
    cull,
    face_buf,
    bary_buf,
    depth_buf,
    counts,
) -> None:
    """Draw triangles into the visibility buffer (the twin of :func:`termshade.raster.rasterize`).

    Parameters
    ----------
    positions : ndarray, shape (S, 3), float64
        Object-space vertex positions.
    triangles : ndarray, shape (F, 3), int64
    valid : ndarray, shape (F,), bool
        False for degenerate faces, which are skipped.
    mv : ndarray, shape (4, 4), float64
        Model-view matrix.
    perspective : bool
    sx, sy, near, far : float
        Projection (see :class:`termshade.camera.Projection`).
    cull : bool
        Skip back-facing triangles.
    face_buf : ndarray, shape (H, W), int32
        In: -1; out: index of the visible face.
    bary_buf : ndarray, shape (H, W, 3), float32
        Out: perspective-correct barycentrics on that face.
    depth_buf : ndarray, shape (H, W), float32
        In: +inf; out: eye depth of the visible fragment.
    counts : ndarray, shape (H, W) or (0, 0), int32
        When not empty, counts every fragment, written or not (for tests).

    Notes
    -----
    The buffers must be C-contiguous. Memory beyond them: 8 bytes a pixel and a
    few MB for a batch of fragments.
    """
    height, width = face_buf.shape
    if height == 0 or width == 0:
        return
    triangles = np.asarray(triangles, np.int64)
    if FAN * len(triangles) >= 1 << 32 or max(width, height) >= 1 << 15:
        raise ValueError("plain.raster: at most 2^29 triangles and 32767 pixels a side")
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):  # IEEE, as the kernel
        _rasterize(
            positions,
            triangles,
            valid,
            mv,
            perspective,
            sx,
            sy,
            near,
            far,
            cull,
            face_buf,
            bary_buf,
            depth_buf,
            counts,
        )


def _rasterize(
    positions,
    triangles,
    valid,
    mv,
    perspective,
    sx,
    sy,
    near,
    far,
    cull,
    face_buf,
    bary_buf,
    depth_buf,
    counts,
) -> None:
    """:func:`rasterize` after its checks, with overflow to inf, underflow to 0 and NaN silent
    (as in the kernel: coordinates near the ends of float64 go to inf or 0 on the way to
    clip space, and are then outside the guard band or degenerate)."""
    height, width = face_buf.shape
    view = view_space(positions, mv)
    verts = screen_vertices(view, perspective, sx, sy, near, width, height)
    whole, cut_faces = whole_triangles(verts, triangles, np.asarray(valid, bool), far, cull)
    parts = [whole]
    if cut_faces.size:
        parts.append(
            clipped_triangles(
                view, triangles, cut_faces, perspective, sx, sy, near, cull, width, height
            )
        )
    face_flat, depth_flat, bary_flat = _flat(face_buf), _flat(depth_buf), _flat(bary_buf)
    count_flat = _flat(counts) if counts.size else None
    far32 = float32_at_most(far)
    test = DepthTest(depth_flat)
    for tris in parts:
        inv_area = 1.0 / tris.area
        for fr in coalesced(fragments(tris, width), FRAGMENTS_PER_BATCH):
            t, pix = fr.tri, fr.pix
            # perspective-correct weights: screen weights e_k / area divided by w_k,
            # renormalised; the depth interpolated with them, stored as float32
            q = fr.e * inv_area[t] * gather(tris.inv_w, t)
            b = q * (1.0 / (q[0] + q[1] + q[2]))
            d = gather(tris.depth, t)
            depth = (b[0] * d[0] + b[1] * d[1] + b[2] * d[2]).astype(np.float32)
            near_enough = depth <= far32
            if not near_enough.all():
                keep = true_at(near_enough)
                t, pix, b, depth = t[keep], pix[keep], gather(b, keep), depth[keep]
            if count_flat is not None and pix.size:
                lo = pix.min()
                hits = np.bincount(pix - lo)
                count_flat[lo : lo + hits.size] += hits.astype(np.int32)
            win = test.winners(pix, depth, tris.order[t])
            p, t = pix[win], t[win]
            depth_flat[p] = depth[win]
            face_flat[p] = tris.face[t]
            write_bary(bary_flat, p, gather(b, win), tris, t)


def write_bary(
    bary_flat: np.ndarray, p: np.ndarray, b: np.ndarray, tris: Triangles, t: np.ndarray
) -> None:
    """Store weights b (3, N) on screen triangles t (N,) as barycentrics on their faces at
    pixels p (N,) of the flat (H * W * 3,) buffer."""
    out = np.empty((len(p), 3), np.float32)
    if tris.corner_bary is None:  # screen corners 0, 1, 2 are face corners 0, c1, c2
        swapped = tris.swapped[t]
        out[:, 0] = b[0]
        out[:, 1] = np.where(swapped, b[2], b[1])
        out[:, 2] = np.where(swapped, b[1], b[2])
    else:  # corners of a clipped face's fan triangle: weigh their barycentrics
        rows = tris.corner_bary[t]
        for k in range(3):
            out[:, k] = b[0] * rows[:, 0, k] + b[1] * rows[:, 1, k] + b[2] * rows[:, 2, k]
    bary_flat.reshape(-1, 3)[p] = out


# ---------------------------------------------------------------- lines


def screen_points(x, y, z, perspective, sx, sy, width, height):
    """View-space points (arrays) in front of the near plane to screen pixels ``X, Y``
    (float64, not snapped) and eye depth."""
    xc, yc, w, d = sx * x, sy * y, (-z if perspective else 1.0), -z
    return (xc / w + 1.0) * 0.5 * width, (1.0 - yc / w) * 0.5 * height, d


def segments(view, triangles, edges, front_only, perspective, sx, sy, near, width, height):
    """The polygon edges to draw: ``order, face, u, v`` (each (G,) int64), from vertex u
    to vertex v, drawn in the kernel as edge k of face f, ``order = 3 f + k``; with
    ``front_only``, of the faces :func:`termshade.facing.back_faces` calls front-facing."""
    edges = np.asarray(edges)
    draw = edges != 0
    if front_only:
        verts = screen_vertices(view, perspective, sx, sy, near, width, height)
        draw &= ~back_faces(view, verts.x, verts.y, verts.inside, triangles, perspective)
    parts = []
    for k in range(3):  # bit k: the edge from corner k to corner k + 1
        face = true_at(draw & ((edges >> k) & 1).astype(bool))
        parts.append((3 * face + k, face, triangles[face, k], triangles[face, (k + 1) % 3]))
    return [np.concatenate(c) for c in zip(*parts, strict=True)]


def segment_ends(view, u, v, perspective, sx, sy, near, width, height):
    """Screen end points ``x0, y0, d0, x1, y1, d1`` (each (G,) float64) of segments u -> v,
    and a (G,) bool: False for a segment wholly behind the near plane.

    An end behind the near plane (``d < near``) is moved along the segment onto it, in
    view space, the new point computed from the other end.
    """
    X, Y, D = screen_points(view[0], view[1], view[2], perspective, sx, sy, width, height)
    front = (D >= near) & (D > 0.0)
    out = [X[u], Y[u], D[u], X[v], Y[v], D[v]]
    keep = np.ones(len(u), bool)
    cut = true_at(~(front[u] & front[v]))
    if cut.size:
        a, b = view[:, u[cut]], view[:, v[cut]]  # (3, n): x, y, z
        ea, eb = -a[2] - near, -b[2] - near
        front_part = ~((ea < 0.0) & (eb < 0.0))
        keep[cut] = front_part
        move_a = (ea < 0.0) & front_part
        move_b = (eb < 0.0) & front_part & ~move_a
        with np.errstate(divide="ignore", invalid="ignore"):  # 0 / 0 where nothing moves
            ta, tb = eb / (eb - ea), ea / (ea - eb)
        a[:2, move_a] = b[:2, move_a] + ta[move_a] * (a[:2, move_a] - b[:2, move_a])
        a[2, move_a] = -near
        b[:2, move_b] = a[:2, move_b] + tb[move_b] * (b[:2, move_b] - a[:2, move_b])
        b[2, move_b] = -near
        with np.errstate(divide="ignore", invalid="ignore"):  # wholly behind: unused
            ends = (
                *screen_points(a[0], a[1], a[2], perspective, sx, sy, width, height),
                *screen_points(b[0], b[1], b[2], perspective, sx, sy, width, height),
            )
        for o, e in zip(out, ends, strict=True):
            o[cut] = e
    return (*out, keep)


def segment_span(x0, y0, x1, y1, width, height):
    """Liang-Barsky: the part ``(t0, t1)`` of each segment a -> b (arrays (G,)) inside the
    image rectangle ``[0, W) x [0, H)``; ``t0 > t1`` where none is."""
    t0, t1 = np.zeros(len(x0)), np.ones(len(x0))
    inside = (
        (0.0 <= x0)
        & (x0 < width)
        & (0.0 <= x1)
        & (x1 < width)
        & (0.0 <= y0)
        & (y0 < height)
        & (0.0 <= y1)
        & (y1 < height)
    )
    out = true_at(~inside)
    if out.size == 0:
        return t0, t1
    x0, y0, x1, y1 = x0[out], y0[out], x1[out], y1[out]
    lo, hi = t0[out], t1[out]
    ddx, ddy = x1 - x0, y1 - y0
    none = np.zeros(len(out), bool)
    for p, q in ((-ddx, x0), (ddx, width - x0), (-ddy, y0), (ddy, height - y0)):
        none |= (p == 0.0) & (q < 0.0)  # parallel to this side, outside it
        with np.errstate(divide="ignore", invalid="ignore"):
            t = q / p
        lo = np.where(p < 0.0, np.maximum(lo, t), lo)  # entering
        hi = np.where(p > 0.0, np.minimum(hi, t), hi)  # leaving
    lo[none], hi[none] = 1.0, 0.0
    t0[out], t1[out] = lo, hi
    return t0, t1


def line_samples(
    x0, y0, x1, y1, t0, t1, limit: int = FRAGMENTS_PER_BATCH
) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """The samples of the line routine on the parts ``[t0, t1]`` of segments a -> b (screen
    pixels; each argument (G,) float64): ``steps + 1`` evenly spaced points, ``steps`` =
    the part's longer screen extent, rounded down, + 1.

    Yields, a batch of about ``limit`` samples at a time and in segment order, ``s``
    (segment index), ``t`` (parameter along a -> b) and the pixel ``i, j`` each sample
    falls in (each (N,); ``i, j`` int64, maybe outside the image).
    """
    ddx, ddy = x1 - x0, y1 - y0
    steps = (np.maximum(np.abs(ddx), np.abs(ddy)) * (t1 - t0)).astype(np.int64) + 1
    dt = (t1 - t0) / steps
    for lo, hi in batches(steps + 1, limit):
        s, st = expand(steps[lo:hi] + 1)
        s += lo
        t = t0[s] + dt[s] * st
        i = np.floor(x0[s] + t * ddx[s]).astype(np.int64)
        j = np.floor(y0[s] + t * ddy[s]).astype(np.int64)
        yield s, t, i, j


def line_pixels(
    x0, y0, x1, y1, width: int, height: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pixels the line routine of :func:`draw_edges` marks for 2D segments a -> b.

    Parameters
    ----------
    x0, y0, x1, y1 : ndarray, shape (G,), float64
        End points in screen pixels (finite).
    width, height : int

    Returns
    -------
    s, i, j : ndarray, shape (N,), int64
        For every sample inside the image, in segment order: its segment and pixel
        (column i, row j).
    """
    x0, y0, x1, y1 = (np.asarray(a, np.float64).reshape(-1) for a in (x0, y0, x1, y1))
    t0, t1 = segment_span(x0, y0, x1, y1, width, height)
    keep = true_at(~(t0 > t1))
    out = []
    for s, _, i, j in line_samples(x0[keep], y0[keep], x1[keep], y1[keep], t0[keep], t1[keep]):
        ok = true_at((i.view(np.uint64) < width) & (j.view(np.uint64) < height))
        out.append((keep[s[ok]], i[ok], j[ok]))
    if not out:
        empty = np.zeros(0, np.int64)
        return empty, empty, empty
    seg, col, row = (np.concatenate(c) for c in zip(*out, strict=True))
    return seg, col, row


def draw_edges(
    positions, triangles, edges, mv, perspective, sx, sy, near, far, front_only, face_buf, depth_buf
) -> None:
    """Draw polygon edges as 1-pixel lines (render modes ``wire`` and ``cull``), the twin of
    :func:`termshade.raster.draw_edges`.

    Parameters
    ----------
    positions, triangles, mv, perspective, sx, sy, near, far
        As in :func:`rasterize`.
    edges : ndarray, shape (F,), uint8
        Bit k: draw the edge from corner k to corner k+1 of triangle F.
    front_only : bool
        Only edges of front-facing triangles (``cull`` mode).
    face_buf : ndarray, shape (H, W), int32
    depth_buf : ndarray, shape (H, W), float32
        As in :func:`rasterize`; the depth only decides which face's colour a
        pixel shows (no hidden-line removal).

    Notes
    -----
    Each segment is clipped to the near plane in view space and to the image
    (Liang-Barsky), then sampled at ``steps + 1`` evenly spaced points, ``steps``
    = its longer screen extent (of the part in the image) + 1, rounded down; a
    sample marks the pixel it falls in.
    """
    height, width = face_buf.shape
    if height == 0 or width == 0:
        return
    triangles = np.asarray(triangles, np.int64)
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):  # IEEE, as the kernel
        _draw_edges(
            positions,
            triangles,
            edges,
            mv,
            perspective,
            sx,
            sy,
            near,
            far,
            front_only,
            face_buf,
            depth_buf,
        )


def _draw_edges(
    positions,
    triangles,
    edges,
    mv,
    perspective,
    sx,
    sy,
    near,
    far,
    front_only,
    face_buf,
    depth_buf,
) -> None:
    """:func:`draw_edges` after its checks (overflow, underflow and NaN silent, as in
    :func:`_rasterize`)."""
    height, width = face_buf.shape
    view = view_space(positions, mv)
    order, face, u, v = segments(
        view, triangles, edges, front_only, perspective, sx, sy, near, width, height
    )
    x0, y0, da, x1, y1, db, keep = segment_ends(
        view, u, v, perspective, sx, sy, near, width, height
    )
    t0, t1 = segment_span(x0, y0, x1, y1, width, height)
    keep &= ~(t0 > t1)
    if not keep.all():
        keep = true_at(keep)
        x0, y0, da, x1, y1, db, t0, t1, order, face = (
            a[keep] for a in (x0, y0, da, x1, y1, db, t0, t1, order, face)
        )
    with np.errstate(divide="ignore"):  # orthographic with near <= 0: unused
        ida, idb = 1.0 / da, 1.0 / db
    face_flat, depth_flat = _flat(face_buf), _flat(depth_buf)
    far32 = float32_at_most(far)
    # drawing order: the segment's; samples of one segment at one pixel and equal depth
    # write the same face and depth, so their order among themselves does not matter
    test = DepthTest(depth_flat)
    for s, t, i, j in line_samples(x0, y0, x1, y1, t0, t1):
        if perspective:  # 1/depth is linear in screen space
            depth = (1.0 / ((1.0 - t) * ida[s] + t * idb[s])).astype(np.float32)
        else:
            depth = ((1.0 - t) * da[s] + t * db[s]).astype(np.float32)
        # as unsigned numbers, negative i and j are huge: one test for 0 <= i < W
        ok = true_at((i.view(np.uint64) < width) & (j.view(np.uint64) < height) & (depth <= far32))
        s, depth, pix = s[ok], depth[ok], j[ok] * width + i[ok]
        win = test.winners(pix, depth, order[s])
        depth_flat[pix[win]] = depth[win]
        face_flat[pix[win]] = face[s[win]]
