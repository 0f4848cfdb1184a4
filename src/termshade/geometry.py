"""Mesh preparation for rendering: face normals, vertex normals, shading vertices.

Done once per mesh (and crease angle), in object space. Rendering the
result again with another camera, light or material re-computes
nothing here.

docs/spec/shading.md §4: the face normal of a polygon is its Newell normal (equal to
the sum of its triangles' cross products ``(P3 - P2) x (P1 - P2)``); vertex
normals come from the file where every corner has one, else they are the
normalised sum of the un-normalised normals of the faces around the vertex,
optionally only of those within the crease angle of the corner's own face.
"""

from __future__ import annotations

import math

import numpy as np

from termshade import speedups
from termshade.classcache import dataclass
from termshade.jit import njit
from termshade.mesh import Material, Mesh


@dataclass(frozen=True, eq=False)
class RenderMesh:
    """A mesh ready for the kernels (object space).

    Attributes
    ----------
    positions : ndarray, shape (S, 3), float64
        Shading vertices: a file vertex appears once per distinct normal.
    normals : ndarray, shape (S, 3), float64
        Unit vertex normals (zero where none can be defined).
    triangles : ndarray, shape (F, 3), int64
        Indices into ``positions``; triangle i is triangle i of the mesh.
    vertex : ndarray, shape (S,), int64
        The file vertex each shading vertex comes from.
    face_normal : ndarray, shape (F, 3), float64
        Unit Newell normal of the polygon each triangle belongs to.
    face_centroid : ndarray, shape (F, 3), float64
        Area centroid of that polygon (where flat shading evaluates).
    valid : ndarray, shape (F,), bool
        False for degenerate (zero-area) triangles.
    edges, face_material, polygon
        As in :class:`termshade.mesh.Mesh`.
    materials : tuple of Material
    center : ndarray, shape (3,), float64
        Bounding-box centre of the used vertices (in the units of ``positions``).
    radius : float
        Distance of the farthest used vertex from ``center`` (same units).
    unit : float
        ``positions`` are the file's coordinates times ``unit``, an exact power
        of two: 1 for ordinary coordinates; for a mesh whose largest coordinate
        is beyond 2**+-64 (1e30, 1e-300, ...) it brings that coordinate near 1,
        so that cross products, lengths and the lighting's squares neither
        overflow nor underflow. The model matrix includes ``1 / unit``.
    """

    positions: np.ndarray
    normals: np.ndarray
    triangles: np.ndarray
    vertex: np.ndarray
    face_normal: np.ndarray
    face_centroid: np.ndarray
    valid: np.ndarray
    edges: np.ndarray
    face_material: np.ndarray
    polygon: np.ndarray
    materials: tuple[Material, ...]
    center: np.ndarray
    radius: float
    unit: float = 1.0


#: The arrays of a :class:`RenderMesh` that :func:`render_mesh_arrays` gives (the rest
#: is the mesh's own).
PREPARED = (
    "positions",
    "normals",
    "triangles",
    "vertex",
    "face_normal",
    "face_centroid",
    "valid",
    "face_material",
    "center",
    "radius",
    "unit",
)


def render_mesh_arrays(rm: RenderMesh) -> dict[str, np.ndarray]:
    """What of ``rm`` is not the mesh's own, as arrays (for keeping it between runs)."""
    return {k: np.asarray(getattr(rm, k)) for k in PREPARED}


def render_mesh_from_arrays(mesh: Mesh, arrays: dict[str, np.ndarray]) -> RenderMesh | None:
    """The :class:`RenderMesh` of ``mesh`` from :func:`render_mesh_arrays`, or None when
    they do not fit it (names, shapes, dtypes, indices in range: the kernels index
    with them unchecked)."""
    if set(arrays) != set(PREPARED):
        return None
    a = arrays
    f, v = len(mesh.faces), len(mesh.vertices)
    s = len(a["positions"])
    want = {
        "positions": ((s, 3), np.float64),
        "normals": ((s, 3), np.float64),
        "triangles": ((f, 3), np.int64),
        "vertex": ((s,), np.int64),
        "face_normal": ((f, 3), np.float64),
        "face_centroid": ((f, 3), np.float64),
        "valid": ((f,), np.bool_),
        "face_material": ((f,), np.int32),
        "center": ((3,), np.float64),
        "radius": ((), np.float64),
        "unit": ((), np.float64),
    }
    if any(a[k].shape != shape or a[k].dtype != dtype for k, (shape, dtype) in want.items()):
        return None
    tris, vertex, material = a["triangles"], a["vertex"], a["face_material"]
    if f and (tris.min() < 0 or tris.max() >= s):
        return None
    if s and (vertex.min() < 0 or vertex.max() >= v):
        return None
    if f and (material.min() < -1 or material.max() >= len(mesh.materials)):
        return None
    return RenderMesh(
        positions=a["positions"],
        normals=a["normals"],
        triangles=tris,
        vertex=vertex,
        face_normal=a["face_normal"],
        face_centroid=a["face_centroid"],
        valid=a["valid"],
        edges=mesh.edges,
        face_material=material,
        polygon=mesh.polygon,
        materials=mesh.materials,
        center=a["center"],
        radius=float(a["radius"]),
        unit=float(a["unit"]),
    )


def triangle_cross(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Un-normalised face normals ``n' = (P3 - P2) x (P1 - P2)``, shape (F, 3).

    Their length is twice the triangle's area.
    """
    p1, p2, p3 = (vertices[faces[:, k]] for k in range(3))
    return np.cross(p3 - p2, p1 - p2)


@njit(cache=True)
def unit_rows(a: np.ndarray) -> np.ndarray:
    """Rows of ``a`` (N, 3) scaled to unit length; zero rows stay zero."""
    out = np.zeros_like(a)
    for i in range(a.shape[0]):
        length = math.sqrt(a[i, 0] ** 2 + a[i, 1] ** 2 + a[i, 2] ** 2)
        if length > 0.0:
            out[i, 0], out[i, 1], out[i, 2] = a[i, 0] / length, a[i, 1] / length, a[i, 2] / length
    return out


def _polygon_starts(polygon: np.ndarray) -> np.ndarray:
    return np.flatnonzero(np.r_[True, polygon[1:] != polygon[:-1]]) if len(polygon) else polygon


@njit(cache=True, nogil=True)
def _face_kernel(vertices, faces, polygon, keep_polygon_vectors, lone_triangles):
    """Per-polygon Newell normals and area centroids, vertex normals, and bounds.

    One pass over the faces does what the renderer needs of the mesh as a whole.

    Parameters
    ----------
    vertices : (V, 3) float64;  faces : (F, 3) int64
    polygon : (F,) int64
        The polygon of each triangle; a polygon's triangles are consecutive.
    keep_polygon_vectors : bool
        Return the polygons' Newell vectors (the crease-angle path needs them).
    lone_triangles : bool
        Take the shortcut for a polygon of one triangle (bitwise the same results;
        False: ``TERMSHADE_FAST_PATHS=0``, :mod:`termshade.speedups`).

    Returns
    -------
    valid : (F,) bool
        Triangle has a non-zero cross product and its polygon a non-zero
        Newell vector.
    face_normal : (F, 3) float64
        Unit Newell vector of each triangle's polygon (the sum of its
        triangles' cross products ``(P3 - P2) x (P1 - P2)``; interior
        diagonals cancel); zero when that sum is zero.
    centroid : (F, 3) float64
        Area centroid of the polygon (vertex mean where the area is zero).
    vertex_normal : (V, 3) float64
        Unit sum, for each vertex, of the Newell vectors of the polygons it
        belongs to, each polygon counted once; zero where the sum is.
    polygon_vector : (P, 3) or (0, 3) float64
        The Newell vectors of the P polygons, when ``keep_polygon_vectors``.
    center : (3,) float64;  radius : float
        Bounding-box centre of the vertices the faces use, and the distance
        of the farthest one from it (zeros when there are no faces).
    """
    nf = faces.shape[0]
    nv = vertices.shape[0]
    valid = np.empty(nf, np.bool_)  # first the triangle's own test
    face_normal = np.empty((nf, 3))
    centroid = np.empty((nf, 3))
    vertex_normal = np.zeros((nv, 3))
    used = np.zeros(nv, np.bool_)
    polygon_vector = np.zeros((nf if keep_polygon_vectors else 0, 3))
    p = 0  # polygon number
    e = 0  # its triangles: faces[s:e]
    while e < nf:
        s = e
        e = s + 1
        while e < nf and polygon[e] == polygon[s]:
            e += 1
        p += 1
        if e - s == 1 and lone_triangles:
            # a lone triangle (most of any mesh): the general loop below, without sums
            # over triangles and with the once-per-vertex test spelt out (bitwise the same)
            a, b, d = faces[s, 0], faces[s, 1], faces[s, 2]
            ux, uy, uz = (
                vertices[d, 0] - vertices[b, 0],
                vertices[d, 1] - vertices[b, 1],
                vertices[d, 2] - vertices[b, 2],
            )
            wx, wy, wz = (
                vertices[a, 0] - vertices[b, 0],
                vertices[a, 1] - vertices[b, 1],
                vertices[a, 2] - vertices[b, 2],
            )
            # "0.0 +" as in the sums below: -0.0 becomes +0.0 there too
            n0 = 0.0 + (uy * wz - uz * wy)
            n1 = 0.0 + (uz * wx - ux * wz)
            n2 = 0.0 + (ux * wy - uy * wx)
            t_area = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
            g0 = 0.0 + (vertices[a, 0] + vertices[b, 0] + vertices[d, 0]) / 3.0
            g1 = 0.0 + (vertices[a, 1] + vertices[b, 1] + vertices[d, 1]) / 3.0
            g2 = 0.0 + (vertices[a, 2] + vertices[b, 2] + vertices[d, 2]) / 3.0
            if t_area > 0.0:
                g0 = (0.0 + t_area * g0) / t_area
                g1 = (0.0 + t_area * g1) / t_area
                g2 = (0.0 + t_area * g2) / t_area
            u0 = u1 = u2 = 0.0
            if t_area > 0.0:  # the Newell vector is the cross product: its length is t_area
                u0, u1, u2 = n0 / t_area, n1 / t_area, n2 / t_area
            valid[s] = t_area > 0.0  # (then n is not zero either)
            face_normal[s, 0], face_normal[s, 1], face_normal[s, 2] = u0, u1, u2
            centroid[s, 0], centroid[s, 1], centroid[s, 2] = g0, g1, g2
            if keep_polygon_vectors:
                polygon_vector[p - 1, 0], polygon_vector[p - 1, 1], polygon_vector[p - 1, 2] = (
                    n0,
                    n1,
                    n2,
                )
            used[a] = True
            used[b] = True
            used[d] = True
            vertex_normal[a, 0] += n0
            vertex_normal[a, 1] += n1
            vertex_normal[a, 2] += n2
            if b != a:
                vertex_normal[b, 0] += n0
                vertex_normal[b, 1] += n1
                vertex_normal[b, 2] += n2
            if d != a and d != b:
                vertex_normal[d, 0] += n0
                vertex_normal[d, 1] += n1
                vertex_normal[d, 2] += n2
            continue
        n0 = n1 = n2 = 0.0  # Newell vector
        c0 = c1 = c2 = 0.0  # area-weighted centroid sum
        m0 = m1 = m2 = 0.0  # plain centroid sum
        area = 0.0
        for f in range(s, e):
            a, b, d = faces[f, 0], faces[f, 1], faces[f, 2]
            ux, uy, uz = (
                vertices[d, 0] - vertices[b, 0],
                vertices[d, 1] - vertices[b, 1],
                vertices[d, 2] - vertices[b, 2],
            )
            wx, wy, wz = (
                vertices[a, 0] - vertices[b, 0],
                vertices[a, 1] - vertices[b, 1],
                vertices[a, 2] - vertices[b, 2],
            )
            cx, cy, cz = uy * wz - uz * wy, uz * wx - ux * wz, ux * wy - uy * wx
            n0 += cx
            n1 += cy
            n2 += cz
            t_area = math.sqrt(cx * cx + cy * cy + cz * cz)
            valid[f] = t_area > 0.0
            area += t_area
            g0 = (vertices[a, 0] + vertices[b, 0] + vertices[d, 0]) / 3.0
            g1 = (vertices[a, 1] + vertices[b, 1] + vertices[d, 1]) / 3.0
            g2 = (vertices[a, 2] + vertices[b, 2] + vertices[d, 2]) / 3.0
            c0 += t_area * g0
            c1 += t_area * g1
            c2 += t_area * g2
            m0 += g0
            m1 += g1
            m2 += g2
            used[a] = True
            used[b] = True
            used[d] = True
        if area > 0.0:
            c0, c1, c2 = c0 / area, c1 / area, c2 / area
        else:
            c0, c1, c2 = m0 / (e - s), m1 / (e - s), m2 / (e - s)
        ok = n0 != 0.0 or n1 != 0.0 or n2 != 0.0
        u0 = u1 = u2 = 0.0
        length = math.sqrt(n0**2 + n1**2 + n2**2)  # 0 also when the squares underflow
        if length > 0.0:
            u0, u1, u2 = n0 / length, n1 / length, n2 / length
        if keep_polygon_vectors:
            polygon_vector[p - 1, 0], polygon_vector[p - 1, 1], polygon_vector[p - 1, 2] = (
                n0,
                n1,
                n2,
            )
        for f in range(s, e):
            valid[f] = ok and valid[f]
            face_normal[f, 0], face_normal[f, 1], face_normal[f, 2] = u0, u1, u2
            centroid[f, 0], centroid[f, 1], centroid[f, 2] = c0, c1, c2
            for k in range(3):  # add the Newell vector once per distinct vertex
                v = faces[f, k]
                seen = False
                for g in range(s, f + 1):
                    for m in range(3 if g < f else k):
                        if faces[g, m] == v:
                            seen = True
                if not seen:
                    vertex_normal[v, 0] += n0
                    vertex_normal[v, 1] += n1
                    vertex_normal[v, 2] += n2
    lo0 = lo1 = lo2 = np.inf
    hi0 = hi1 = hi2 = -np.inf
    for v in range(nv):
        length = math.sqrt(
            vertex_normal[v, 0] ** 2 + vertex_normal[v, 1] ** 2 + vertex_normal[v, 2] ** 2
        )
        if length > 0.0:
            vertex_normal[v, 0] /= length
            vertex_normal[v, 1] /= length
            vertex_normal[v, 2] /= length
        if used[v]:
            lo0, hi0 = min(lo0, vertices[v, 0]), max(hi0, vertices[v, 0])
            lo1, hi1 = min(lo1, vertices[v, 1]), max(hi1, vertices[v, 1])
            lo2, hi2 = min(lo2, vertices[v, 2]), max(hi2, vertices[v, 2])
    polygon_vector = polygon_vector[:p]
    center = np.zeros(3)
    if not lo0 <= hi0:
        return valid, face_normal, centroid, vertex_normal, polygon_vector, center, 0.0
    center[0], center[1], center[2] = (lo0 + hi0) / 2.0, (lo1 + hi1) / 2.0, (lo2 + hi2) / 2.0
    r2 = 0.0
    for v in range(nv):
        if used[v]:
            r2 = max(
                r2,
                (vertices[v, 0] - center[0]) ** 2
                + (vertices[v, 1] - center[1]) ** 2
                + (vertices[v, 2] - center[2]) ** 2,
            )
    return valid, face_normal, centroid, vertex_normal, polygon_vector, center, math.sqrt(r2)


@njit(cache=True)
def _crease_corner_normals(faces, poly_of_face, poly_vec, n_vertices, cos_limit):
    """Per-corner normals: sum of the polygons at the corner's vertex within the crease.

    Returns (F, 3, 3) un-normalised sums.
    """
    nf = faces.shape[0]
    # vertex -> incident polygons (CSR; a polygon may repeat, counted once below)
    count = np.zeros(n_vertices + 1, np.int64)
    for f in range(nf):
        for k in range(3):
            count[faces[f, k] + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    inc = np.empty(nf * 3, np.int64)
    for f in range(nf):
        for k in range(3):
            v = faces[f, k]
            inc[fill[v]] = poly_of_face[f]
            fill[v] += 1
    unit = np.zeros_like(poly_vec)
    for p in range(poly_vec.shape[0]):
        length = math.sqrt((poly_vec[p] ** 2).sum())
        if length > 0.0:
            unit[p] = poly_vec[p] / length
    out = np.zeros((nf, 3, 3))
    for f in range(nf):
        own = poly_of_face[f]
        for k in range(3):
            v = faces[f, k]
            seen = inc[start[v] : start[v + 1]]
            for a in range(seen.shape[0]):
                q = seen[a]
                dup = False
                for b in range(a):
                    if seen[b] == q:
                        dup = True
                        break
                if dup:
                    continue
                # "more than the angle" splits: faces at exactly the angle stay smooth
                # (cos 90 deg is 6e-17, not 0, in floating point)
                if (unit[own] * unit[q]).sum() >= cos_limit - 1e-12:
                    out[f, k] += poly_vec[q]
    return out


#: Coordinates up to this magnitude (and down to its inverse) are used as they are.
UNIT_RANGE = 2.0**64


def coordinate_unit(vertices: np.ndarray) -> float:
    """The power of two :attr:`RenderMesh.unit` for these coordinates (1 when ordinary)."""
    if not len(vertices):
        return 1.0
    big = float(np.abs(vertices).max())
    if not (0.0 < big < math.inf) or 1.0 / UNIT_RANGE <= big <= UNIT_RANGE:
        return 1.0
    # big * unit in [0.5, 1); the exponent is kept where both unit and 1 / unit are
    # normal finite doubles (big near the largest double is then scaled into [1, 2))
    return math.ldexp(1.0, -min(max(math.frexp(big)[1], -1021), 1023))


#: Most normal keys :func:`_chained_shading_vertices` looks through at one vertex.
MAX_KEYS_PER_VERTEX = 32


def shading_vertices(
    triangles: np.ndarray, corner_key: np.ndarray, n_vertices: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Shading vertices: one per distinct (file vertex, normal key) of the corners,
    numbered in the order the triangles first use them.

    Numbering by first use keeps a triangle's corners near each other in
    memory (the rasteriser gathers them per triangle). Face order, and so every
    result, is unchanged.

    Parameters
    ----------
    triangles : ndarray, shape (F, 3), int64
        File vertex indices.
    corner_key : ndarray, shape (F * 3,), int64
        Which normal each corner uses (a file normal or the crease class), >= 0.
    n_vertices : int

    Returns
    -------
    tris : ndarray, shape (F, 3), int64
        Corners as shading vertex indices.
    vertex, key : ndarray, shape (S,), int64
        File vertex and normal key of each shading vertex.
    """
    tris, vertex, key, ok = _chained_shading_vertices(
        triangles, corner_key, n_vertices, MAX_KEYS_PER_VERTEX
    )
    if ok:
        return tris, vertex, key
    return _sorted_shading_vertices(triangles, corner_key)


def _sorted_shading_vertices(
    triangles: np.ndarray, corner_key: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`shading_vertices` by sorting: O(n log n) however many keys a vertex has
    (a fan of triangles with a normal each around one vertex stays fast)."""
    stride = np.int64(corner_key.max()) + 1 if len(corner_key) else 1
    pairs, first, label = np.unique(
        triangles.reshape(-1) * stride + corner_key, return_index=True, return_inverse=True
    )
    order = np.argsort(first, kind="stable")  # classes by first use
    number = np.empty(len(order), np.int64)
    number[order] = np.arange(len(order))
    tris = number[label.reshape(-1)].reshape(triangles.shape)
    return tris, pairs[order] // stride, pairs[order] % stride


@njit(cache=True, nogil=True)
def _chained_shading_vertices(triangles, corner_key, n_vertices, max_keys):
    """:func:`shading_vertices` in one pass: each file vertex keeps a chain of its
    shading vertices. ``ok`` is False (and the rest unusable) when a vertex has
    more than ``max_keys`` of them: the chains would make it quadratic."""
    nf = triangles.shape[0]
    head = np.full(n_vertices, -1, np.int64)  # first shading vertex of a file vertex
    chain = np.empty(3 * nf, np.int64)  # the next one of the same file vertex
    vertex = np.empty(3 * nf, np.int64)
    key = np.empty(3 * nf, np.int64)
    tris = np.empty((nf, 3), np.int64)
    s = 0
    for f in range(nf):
        for c in range(3):
            v = triangles[f, c]
            k = corner_key[3 * f + c]
            j = head[v]
            last = -1
            walked = 0
            while j >= 0 and key[j] != k:
                last = j
                j = chain[j]
                walked += 1
                if walked > max_keys:
                    return tris, vertex[:0], key[:0], False
            if j < 0:
                j = s
                s += 1
                vertex[j], key[j], chain[j] = v, k, -1
                if last < 0:
                    head[v] = j
                else:
                    chain[last] = j
            tris[f, c] = j
    return tris, vertex[:s], key[:s], True


@njit(cache=True, nogil=True)
def _by_first_use(vertices, vertex, normals, triangles):
    """Relabel shading vertices in the order triangles first use them; drop unused ones.

    A triangle's corners then tend to be near each other in memory (the
    rasteriser gathers them per triangle). Face order, and so every result, is
    unchanged.

    Parameters
    ----------
    vertices : (V, 3) float64
        File vertex positions.
    vertex : (S,) int64;  normals : (S, 3) float64;  triangles : (F, 3) int64
        Shading vertices (file vertex, unit normal) and the triangles' indices into them.

    Returns
    -------
    positions : (K, 3) float64;  vertex : (K,) int64;  normals : (K, 3) float64
        The K used shading vertices, in first-use order.
    triangles : (F, 3) int64
        Indices into them.
    """
    n = vertex.shape[0]
    new_index = np.full(n, -1, np.int64)
    order = np.empty(n, np.int64)
    out = np.empty_like(triangles)
    k = 0
    for f in range(triangles.shape[0]):
        for c in range(3):
            v = triangles[f, c]
            if new_index[v] < 0:
                new_index[v] = k
                order[k] = v
                k += 1
            out[f, c] = new_index[v]
    positions = np.empty((k, 3))
    used_vertex = np.empty(k, np.int64)
    used_normals = np.empty((k, 3))
    for j in range(k):
        v = order[j]
        w = vertex[v]
        used_vertex[j] = w
        for c in range(3):
            positions[j, c] = vertices[w, c]
            used_normals[j, c] = normals[v, c]
    return positions, used_vertex, used_normals, out


def build_render_mesh(mesh: Mesh, crease_angle: float = 180.0) -> RenderMesh:
    """Compute everything the renderer needs that does not change per frame.

    Computed anew on each call; :func:`termshade.pipeline.cached_render_mesh`
    keeps one per mesh and crease angle.
    """
    verts, faces = mesh.vertices, mesh.faces
    unit = coordinate_unit(verts)
    if unit != 1.0:
        verts = verts * unit  # exact: a power of two
    file_normals = mesh.normals is not None and mesh.face_normals is not None
    smooth = not file_normals and crease_angle >= 180.0
    valid, face_normal, centroid, vertex_normal, polygon_vector, center, radius = _face_kernel(
        verts,
        faces,
        np.ascontiguousarray(mesh.polygon, dtype=np.int64),
        not file_normals and crease_angle < 180.0,
        speedups.on(speedups.FAST_PATHS),
    )
    if mesh.normals is not None and mesh.face_normals is not None:  # file_normals
        tris, vertex, key = shading_vertices(faces, mesh.face_normals.reshape(-1), len(verts))
        normals = unit_rows(mesh.normals)[key]
    elif smooth:  # one normal per file vertex: a faster kernel
        positions, vertex, normals, tris = _by_first_use(
            np.ascontiguousarray(verts), np.arange(len(verts)), vertex_normal, faces
        )
    else:
        starts = np.append(_polygon_starts(mesh.polygon), len(faces))
        poly_of_face = np.repeat(np.arange(len(starts) - 1), np.diff(starts))
        corner = _crease_corner_normals(
            faces, poly_of_face, polygon_vector, len(verts), math.cos(math.radians(crease_angle))
        )
        corner = unit_rows(corner.reshape(-1, 3))
        _, key = np.unique(np.round(corner, 12), axis=0, return_inverse=True)
        tris, vertex, _ = shading_vertices(faces, key.reshape(-1).astype(np.int64), len(verts))
        normals = np.empty((len(vertex), 3))
        normals[tris.reshape(-1)] = corner
    if not smooth:
        positions = verts[vertex]
    face_material = (
        mesh.face_material
        if len(mesh.face_material) == len(faces)
        else np.full(len(faces), -1, np.int32)
    )
    return RenderMesh(
        positions=positions,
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


def edge_owners(triangles: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Polygon-edge bits with each edge shared by several triangles kept once.

    Parameters
    ----------
    triangles : ndarray, shape (F, 3), int64
    edges : ndarray, shape (F,), uint8
        Bit k: edge corner k -> corner k+1 is a polygon edge.

    Returns
    -------
    ndarray, shape (F,), uint8
        The same bits, cleared on every occurrence of an edge but the first
        (in face order), so a wireframe draws each edge once.
    """
    f = len(triangles)
    a = triangles.reshape(-1)
    b = np.roll(triangles, -1, axis=1).reshape(-1)
    bit = ((edges[:, None] >> np.arange(3)) & 1).reshape(-1).astype(bool)
    n = np.int64(max(int(triangles.max(initial=0)) + 1, 1))
    key = np.minimum(a, b) * n + np.maximum(a, b)
    key = np.where(bit, key, -1 - np.arange(3 * f))  # non-edges never collide
    _, first = np.unique(key, return_index=True)
    keep = np.zeros(3 * f, bool)
    keep[first] = True
    keep &= bit
    return (keep.reshape(f, 3) * np.array([1, 2, 4])).sum(axis=1).astype(np.uint8)
