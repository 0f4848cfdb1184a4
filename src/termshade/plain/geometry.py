"""Mesh preparation in numpy: twin of :func:`termshade.geometry.build_render_mesh`.

:func:`build_render_mesh` returns the same :class:`~termshade.geometry.RenderMesh`
as the kernel version: the integer arrays (triangles, vertex, valid, ...) are
identical, so pixel face ids line up, and the float arrays are equal bit for
bit (every sum is taken in the kernel's order, starting from 0.0).

Spec section 4, in object space:

- the face normal of a polygon is its Newell vector, the sum of its
  triangles' cross products ``n' = (P3 - P2) x (P1 - P2)``, normalised;
- flat shading evaluates at the polygon's area centroid (the centroids of
  its triangles weighted by their areas ``|n'| / 2``);
- a vertex normal is the normalised sum of the Newell vectors of the
  polygons around the vertex (each polygon once), or, with a crease angle,
  of those within that angle of the corner's own polygon; or it is the
  file's normal where every corner has one;
- a shading vertex is a file vertex with one of its normals; shading
  vertices are numbered in the order the triangles' corners first use them.

Inside this module a set of N vectors is stored component-first, shape
(3, N), so that ``x, y, z = a`` are contiguous rows (numpy gathers and
computes on those several times faster than on the columns of (N, 3));
the :class:`RenderMesh` has the usual (N, 3) rows. A "corner" is an entry
of ``faces.reshape(-1)``: corner ``3 f + k`` is corner k of triangle f.
"""

from __future__ import annotations

import math

import numpy as np

import termshade.speedups as speedups
from termshade.geometry import (  # numpy already: no twin needed
    RenderMesh,
    coordinate_unit,
    edge_owners,
    triangle_cross,
)
from termshade.mesh import Mesh

__all__ = [
    "RenderMesh",
    "bounds",
    "build_render_mesh",
    "crease_corner_normals",
    "edge_owners",
    "first_alike",
    "newell_polygons",
    "shading_vertices",
    "triangle_cross",
    "unit_rows",
    "vertex_normals",
]


# --- vectors -----------------------------------------------------------------------------


def columns(a: np.ndarray) -> np.ndarray:
    """(N, 3) rows as (3, N) contiguous components."""
    return np.ascontiguousarray(np.asarray(a, np.float64).T)


def rows(a: np.ndarray) -> np.ndarray:
    """(3, N) components as (N, 3) contiguous rows (what the kernels take)."""
    return np.ascontiguousarray(a.T)


def gather(a: np.ndarray, index: np.ndarray) -> np.ndarray:
    """``a[:, index]`` of a (3, N) array, shape (3, M)."""
    return np.take(a, index, axis=1)


def unit_columns(a: np.ndarray) -> np.ndarray:
    """The vectors of ``a`` (3, N) divided by their length; zero vectors stay zero."""
    length = np.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2)
    return np.divide(a, length, out=np.zeros_like(a), where=length > 0.0)


def unit_rows(a: np.ndarray) -> np.ndarray:
    """Rows of ``a`` (N, 3) scaled to unit length; zero rows stay zero (``geometry.unit_rows``).

    Returns
    -------
    ndarray, shape (N, 3), float64
    """
    return rows(unit_columns(columns(a).reshape(3, -1)))


# --- polygons ----------------------------------------------------------------------------


def polygon_runs(polygon: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The polygons as runs of consecutive triangles.

    Returns
    -------
    start, count : ndarray, shape (P,), int64
        First triangle and number of triangles of each polygon.
    of_face : ndarray, shape (F,), int64
        The polygon number (0 .. P-1) of each triangle.
    """
    if not len(polygon):
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64)
    start = np.flatnonzero(np.r_[True, polygon[1:] != polygon[:-1]])
    count = np.diff(np.append(start, len(polygon)))
    if len(start) == len(polygon):  # all triangles
        return start, count, start
    return start, count, np.repeat(np.arange(len(start)), count)


def sum_over_polygons(values: np.ndarray, start: np.ndarray, count: np.ndarray) -> np.ndarray:
    """``values[..., start[p]] + ... + values[..., start[p] + count[p] - 1]`` per polygon p,
    added in that order from 0.0 (as the kernel's loops: bitwise the same sums).

    Parameters
    ----------
    values : ndarray, shape (..., F), float64

    Returns
    -------
    ndarray, shape (..., P), float64
    """
    if len(start) == values.shape[-1]:  # all triangles: the usual case
        return 0.0 + values
    out = np.zeros(values.shape[:-1] + (len(start),))
    by_count = np.argsort(-count, kind="stable")  # polygons with more triangles first
    descending = -count[by_count]
    for k in range(int(count.max(initial=0))):  # the k-th triangle of every polygon
        has_k = by_count[: np.searchsorted(descending, -k, side="left")]
        out[..., has_k] += values[..., start[has_k] + k]
    return out


#: Triangles computed at a time: the temporaries stay in the cache.
BLOCK = 8192


def triangle_blocks(vertices: np.ndarray, faces: np.ndarray):
    """Per triangle P1 P2 P3: ``n' = (P3 - P2) x (P1 - P2)``, its length (twice the
    triangle's area) and the centroid ``(P1 + P2 + P3) / 3``, :data:`BLOCK` at a time.

    Parameters
    ----------
    vertices : (3, V) float64, component-first;  faces : (F, 3) int64

    Yields
    ------
    s : slice of the triangles;  cross : (3, m);  length : (m,);  centre : (3, m)
    """
    for start in range(0, len(faces), BLOCK):
        s = slice(start, min(start + BLOCK, len(faces)))
        p1, p2, p3 = (gather(vertices, faces[s, k]) for k in range(3))
        centre = p1 + p2
        centre += p3
        centre /= 3.0
        u, w = np.subtract(p3, p2, out=p3), np.subtract(p1, p2, out=p1)
        cross = np.stack(
            [
                u[1] * w[2] - u[2] * w[1],  # n' = u x w
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ]
        )
        yield (
            s,
            cross,
            np.sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]),
            centre,
        )


def newell_polygons(vertices: np.ndarray, faces: np.ndarray, polygon: np.ndarray):
    """Newell vectors, face normals, area centroids and validity of the polygons.

    Parameters
    ----------
    vertices : (3, V) float64, component-first;  faces : (F, 3) int64
    polygon : (F,) int64
        The polygon of each triangle; a polygon's triangles are consecutive.

    Returns
    -------
    newell : (3, P) float64
        The polygons' Newell vectors: the sums of their triangles' cross
        products (interior diagonals cancel); length twice the area of a
        planar polygon.
    face_normal : (F, 3) float64
        Unit Newell vector of each triangle's polygon, zero where it is zero.
    centroid : (F, 3) float64
        Area centroid of each triangle's polygon (mean of its triangles'
        centroids where its area is zero).
    valid : (F,) bool
        The triangle has a non-zero cross product and its polygon a non-zero
        Newell vector.
    of_face : (F,) int64
        Polygon number of each triangle.
    """
    start, count, of_face = polygon_runs(polygon)
    if len(start) == len(faces) and speedups.on(speedups.FAST_PATHS):
        return lone_triangles(vertices, faces) + (of_face,)
    f = len(faces)
    cross, area2, centre = np.empty((3, f)), np.empty(f), np.empty((3, f))
    for s, n, length, g in triangle_blocks(vertices, faces):
        cross[:, s], area2[s], centre[:, s] = n, length, g
    newell = sum_over_polygons(cross, start, count)
    area = sum_over_polygons(area2, start, count)
    centroid = sum_over_polygons(centre * area2, start, count)  # sum of area * centre
    np.divide(centroid, area, out=centroid, where=area > 0.0)
    if not (area > 0.0).all():  # no area: the mean of the triangles' centres
        flat = np.flatnonzero(~(area > 0.0))
        centroid[:, flat] = sum_over_polygons(centre, start, count)[:, flat] / count[flat]
    normal = unit_columns(newell)
    nonzero = (newell[0] != 0.0) | (newell[1] != 0.0) | (newell[2] != 0.0)
    return (
        newell,
        rows(gather(normal, of_face)),
        rows(gather(centroid, of_face)),
        (area2 > 0.0) & nonzero[of_face],
        of_face,
    )


def lone_triangles(vertices: np.ndarray, faces: np.ndarray):
    """:func:`newell_polygons` where every polygon is one triangle (most meshes): the
    sums over a polygon's triangles are ``0.0 + `` its one triangle's terms, and
    written where they belong block by block.

    Returns
    -------
    newell : (3, F);  face_normal, centroid : (F, 3);  valid : (F,)
    """
    f = len(faces)
    newell, valid = np.empty((3, f)), np.empty(f, bool)
    face_normal, centroid = np.empty((f, 3)), np.empty((f, 3))
    for s, n, area, g in triangle_blocks(vertices, faces):
        n += 0.0  # the kernel's "0.0 +": -0.0 becomes +0.0
        newell[:, s] = n
        positive = area > 0.0
        weighted = g * area  # 0.0 + area * centre, over the area
        weighted += 0.0
        np.divide(weighted, area, out=weighted, where=positive)
        g += 0.0
        centroid[s] = np.where(positive, weighted, g).T
        face_normal[s] = np.divide(n, area, out=np.zeros_like(n), where=positive).T
        valid[s] = positive
    return newell, face_normal, centroid, valid


def vertex_normals(
    faces: np.ndarray, of_face: np.ndarray, newell: np.ndarray, n_vertices: int
) -> np.ndarray:
    """Unit sum, per vertex, of the Newell vectors ``newell`` (3, P) of the polygons
    it belongs to, each polygon counted once; zero where the sum is zero.

    Returns
    -------
    ndarray, shape (3, V), float64
    """
    total = np.empty((3, n_vertices))
    if len(of_face) == newell.shape[1]:
        # triangles only: every corner adds its triangle's vector (a triangle with a
        # repeated vertex has a zero cross product, so adding it twice adds +0.0)
        corner_vertex = faces.reshape(-1)
        for c in range(3):  # bincount adds in corner order, from 0.0, as the kernel does
            total[c] = np.bincount(corner_vertex, np.repeat(newell[c], 3), minlength=n_vertices)
        return unit_columns(total)
    once = polygon_corners_once(faces, of_face, n_vertices)
    v, p = faces.reshape(-1)[once], of_face[once // 3]
    for c in range(3):
        total[c] = np.bincount(v, newell[c].take(p), minlength=n_vertices)
    return unit_columns(total)


def polygon_corners_once(faces: np.ndarray, of_face: np.ndarray, n_vertices: int) -> np.ndarray:
    """The corners (ascending) that are the first of their polygon at their vertex."""
    if len(of_face) < 2 or (of_face[1:] != of_face[:-1]).all():  # triangles only
        a, b, d = faces[:, 0], faces[:, 1], faces[:, 2]
        first = np.column_stack([np.ones(len(faces), bool), b != a, (d != a) & (d != b)])
        return np.flatnonzero(first.reshape(-1))
    first = first_alike(faces.reshape(-1), n_vertices, np.repeat(of_face, 3))
    return np.flatnonzero(first == np.arange(len(first)))


def first_alike(
    group: np.ndarray, n_groups: int, value: np.ndarray | None = None, max_rounds: int = 32
) -> np.ndarray:
    """For each item, the first item of its group with an equal value.

    Round by round: the earliest item of each group not matched yet is the
    first of its kind, and every item equal to it is matched to it. A group
    needs as many rounds as it has distinct values (a vertex: as many as it
    has normals); items left after ``max_rounds`` are matched by sorting.

    Parameters
    ----------
    group : ndarray, shape (N,), int64 in [0, n_groups)
    value : ndarray, shape (N,) or (k, N), optional
        Compared whole (all k components equal); None: all equal.

    Returns
    -------
    ndarray, shape (N,), int64
        ``first[i] <= i``; ``first[i] == i`` where item i is the first of its kind.
    """
    n = len(group)
    earliest = np.full(n_groups, n, np.int64)
    if value is None:
        np.minimum.at(earliest, group, np.arange(n))
        return earliest[group]
    first = np.empty(n, np.int64)
    todo = np.arange(n)
    for _ in range(max_rounds):
        if not len(todo):
            return first
        earliest[:] = n
        np.minimum.at(earliest, group[todo], todo)
        head = earliest[group[todo]]
        same = value[..., head] == value[..., todo]
        if same.ndim > 1:
            same = same.all(axis=0)
        first[todo[same]] = head[same]
        todo = todo[~same]
    # the rest: no item of their kinds has been matched yet
    rest = np.column_stack([group[todo], value[..., todo].T]).astype(np.float64)
    _, index, inverse = np.unique(rest, axis=0, return_index=True, return_inverse=True)
    first[todo] = todo[index[inverse.reshape(-1)]]
    return first


def crease_corner_normals(
    faces: np.ndarray, of_face: np.ndarray, newell: np.ndarray, n_vertices: int, cos_limit: float
) -> np.ndarray:
    """Per corner, the sum of the Newell vectors ``newell`` (3, P) of the polygons at
    its vertex that lie within the crease angle of the corner's own polygon
    (``cos >= cos_limit``; faces at exactly the angle stay smooth).

    Returns
    -------
    ndarray, shape (3, F * 3), float64
        Un-normalised sums, corners in face order.
    """
    n_poly = np.int64(max(newell.shape[1], 1))
    corner_vertex = faces.reshape(-1)
    # the polygons around each vertex, each once, in polygon order (CSR)
    once = polygon_corners_once(faces, of_face, n_vertices)
    incidence = np.sort(corner_vertex[once] * n_poly + of_face[once // 3])
    around, degree_start = incidence % n_poly, np.zeros(n_vertices + 1, np.int64)
    np.cumsum(np.bincount(incidence // n_poly, minlength=n_vertices), out=degree_start[1:])
    # one pair per (corner, polygon around the corner's vertex)
    degree = np.diff(degree_start)[corner_vertex]
    pair_corner = np.repeat(np.arange(len(corner_vertex)), degree)
    first_pair = np.cumsum(degree) - degree
    rank = np.arange(len(pair_corner)) - np.repeat(first_pair, degree)
    pair_polygon = around[np.repeat(degree_start[:-1][corner_vertex], degree) + rank]
    unit = unit_columns(newell)
    own, other = gather(unit, of_face[pair_corner // 3]), gather(unit, pair_polygon)
    cos = own[0] * other[0] + own[1] * other[1] + own[2] * other[2]
    within = cos >= cos_limit - 1e-12  # cos 90 deg is 6e-17, not 0
    c, q = pair_corner[within], pair_polygon[within]
    out = np.empty((3, len(corner_vertex)))
    for k in range(3):  # in pair order: each corner's polygons ascending, from 0.0
        out[k] = np.bincount(c, newell[k].take(q), minlength=len(corner_vertex))
    return out


def bounds(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, float]:
    """Bounding-box centre of the vertices (3, V) the faces use and the distance of
    the farthest one from it (zeros when there are none).

    Returns
    -------
    center : (3,) float64;  radius : float
    """
    used = np.zeros(vertices.shape[1], bool)
    used[faces.reshape(-1)] = True
    x, y, z = gather(vertices, np.flatnonzero(used))
    if not len(x):
        return np.zeros(3), 0.0
    lo = np.array([x.min(), y.min(), z.min()])
    hi = np.array([x.max(), y.max(), z.max()])
    if not lo[0] <= hi[0]:
        return np.zeros(3), 0.0
    center = (lo + hi) / 2.0
    r2 = ((x - center[0]) ** 2 + (y - center[1]) ** 2 + (z - center[2]) ** 2).max()
    return center, math.sqrt(max(0.0, float(r2)))


# --- shading vertices --------------------------------------------------------------------


def shading_vertices(
    faces: np.ndarray, n_vertices: int, corner_key: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """One shading vertex per distinct (file vertex, normal key) of the corners,
    numbered in the order the corners first use them (``geometry.shading_vertices``).

    Parameters
    ----------
    faces : ndarray, shape (F, 3), int64
    corner_key : ndarray, shape (F * 3,) or (k, F * 3), optional
        Which normal each corner uses (k components compared whole); None:
        one normal per file vertex.

    Returns
    -------
    tris : ndarray, shape (F, 3), int64
        Corners as shading vertex indices.
    first : ndarray, shape (S,), int64
        The corner that first uses each shading vertex.
    """
    corner_vertex = faces.reshape(-1)
    n = len(corner_vertex)
    is_first = np.zeros(n + 1, bool)
    if corner_key is None:  # the first corner at each vertex; n for an unused vertex
        earliest = np.full(n_vertices, n, np.int64)
        np.minimum.at(earliest, corner_vertex, np.arange(n))
        is_first[earliest] = True
        first = np.flatnonzero(is_first[:n])
        number = np.empty(n_vertices, np.int64)
        number[corner_vertex[first]] = np.arange(len(first))
        return number[faces], first
    alike = first_alike(corner_vertex, n_vertices, corner_key)
    is_first[alike] = True
    first = np.flatnonzero(is_first[:n])
    number = np.empty(n, np.int64)
    number[first] = np.arange(len(first))
    return number[alike].reshape(faces.shape), first


def build_render_mesh(mesh: Mesh, crease_angle: float = 180.0) -> RenderMesh:
    """Everything the renderer needs that does not change per frame (as
    ``geometry.build_render_mesh``).

    Parameters
    ----------
    mesh : Mesh
    crease_angle : float
        Degrees; below 180, vertex normals are split where faces meet at more
        than this angle (ignored where the file has normals).
    """
    with np.errstate(all="ignore"):  # IEEE arithmetic without warnings, as in the kernels
        return _build_render_mesh(mesh, crease_angle)


def _build_render_mesh(mesh: Mesh, crease_angle: float) -> RenderMesh:
    unit = coordinate_unit(mesh.vertices)
    verts = columns(mesh.vertices * unit if unit != 1.0 else mesh.vertices)  # exact: 2 ** k
    faces = mesh.faces
    newell, face_normal, centroid, valid, of_face = newell_polygons(
        verts, faces, np.ascontiguousarray(mesh.polygon, dtype=np.int64)
    )
    center, radius = bounds(verts, faces)
    corner_vertex = faces.reshape(-1)
    if mesh.normals is not None and mesh.face_normals is not None:  # the file's normals
        key = mesh.face_normals.reshape(-1)
        tris, first = shading_vertices(faces, verts.shape[1], key)
        normals = rows(gather(columns(unit_rows(mesh.normals)), key[first]))
    elif crease_angle >= 180.0:  # one normal per file vertex
        tris, first = shading_vertices(faces, verts.shape[1])
        normals = rows(
            gather(vertex_normals(faces, of_face, newell, verts.shape[1]), corner_vertex[first])
        )
    else:  # a normal per crease class of a corner
        corner = unit_columns(
            crease_corner_normals(
                faces, of_face, newell, verts.shape[1], math.cos(math.radians(crease_angle))
            )
        )
        tris, first = shading_vertices(faces, verts.shape[1], np.round(corner, 12))
        normals = np.empty((len(first), 3))
        normals[tris.reshape(-1)] = rows(corner)  # as the kernel path: corners of a class
    vertex = corner_vertex[first]  # differ in the last bits; the last wins
    face_material = (
        mesh.face_material
        if len(mesh.face_material) == len(faces)
        else np.full(len(faces), -1, np.int32)
    )
    return RenderMesh(
        positions=rows(gather(verts, vertex)),
        normals=normals,
        triangles=tris,
        vertex=vertex,
        face_normal=face_normal,
        face_centroid=centroid,
        valid=valid,
        edges=mesh.edges,
        face_material=face_material.astype(np.int32, copy=False),
        polygon=mesh.polygon,
        materials=mesh.materials,
        center=center,
        radius=radius,
        unit=unit,
    )
