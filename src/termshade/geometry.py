"""Mesh preparation for rendering: face normals, vertex normals, shading vertices.

Done once per mesh (and crease angle), in object space. Rendering a
prepared mesh again with another camera, light or material re-computes
nothing here.

Spec section 4: the face normal of a polygon is its Newell normal (equal to
the sum of its triangles' cross products ``(P3 - P2) x (P1 - P2)``); vertex
normals come from the file where every corner has one, else they are the
normalised sum of the un-normalised normals of the faces around the vertex,
optionally only of those within the crease angle of the corner's own face.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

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


def triangle_cross(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Un-normalised face normals ``n' = (P3 - P2) x (P1 - P2)``, shape (F, 3).

    Their length is twice the triangle's area.
    """
    p1, p2, p3 = (vertices[faces[:, k]] for k in range(3))
    return np.cross(p3 - p2, p1 - p2)


def unit_rows(a: np.ndarray) -> np.ndarray:
    """Rows of ``a`` (N, 3) scaled to unit length; zero rows stay zero."""
    length = np.linalg.norm(a, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(length > 0, a / np.where(length > 0, length, 1), 0.0)


def _polygon_starts(polygon: np.ndarray) -> np.ndarray:
    return np.flatnonzero(np.r_[True, polygon[1:] != polygon[:-1]]) if len(polygon) else polygon


def polygon_normals(cross: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Newell vector of each triangle's polygon, repeated per triangle, shape (F, 3).

    For any triangulation of a polygon, the sum of its triangles' cross
    products equals the polygon's Newell vector (interior diagonals cancel).
    """
    starts = _polygon_starts(polygon)
    if len(starts) == len(polygon):
        return cross
    sums = np.add.reduceat(cross, starts, axis=0)
    return sums[np.repeat(np.arange(len(starts)), np.diff(np.r_[starts, len(polygon)]))]


def polygon_centroids(vertices: np.ndarray, faces: np.ndarray, cross: np.ndarray,
                      polygon: np.ndarray) -> np.ndarray:
    """Area centroid of each triangle's polygon, repeated per triangle, shape (F, 3)."""
    tri_centroid = vertices[faces].mean(axis=1)
    starts = _polygon_starts(polygon)
    if len(starts) == len(polygon):
        return tri_centroid
    area = np.linalg.norm(cross, axis=1)
    counts = np.diff(np.r_[starts, len(polygon)])
    weight = np.add.reduceat(area, starts)
    weighted = np.add.reduceat(tri_centroid * area[:, None], starts, axis=0)
    plain = np.add.reduceat(tri_centroid, starts, axis=0) / counts[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        cen = np.where(weight[:, None] > 0, weighted / np.where(weight > 0, weight, 1)[:, None],
                       plain)
    return cen[np.repeat(np.arange(len(starts)), counts)]


def _polygon_corners(faces: np.ndarray, polygon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct (polygon, vertex) pairs: the corners of each file polygon."""
    pv = np.stack([np.repeat(polygon, 3), faces.reshape(-1)], axis=1)
    if len(_polygon_starts(polygon)) == len(polygon):
        return pv[:, 0], pv[:, 1]
    pv = np.unique(pv, axis=0)
    return pv[:, 0], pv[:, 1]


def smooth_normals(n_vertices: int, faces: np.ndarray, polygon: np.ndarray,
                   newell: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals, shape (V, 3), unit (zero where undefined).

    Each polygon adds its Newell vector (twice its area times its normal)
    once to each of its vertices.
    """
    starts = _polygon_starts(polygon)
    poly_vec = newell[starts]
    poly_of_corner, vert = _polygon_corners(faces, polygon)
    poly_index = np.searchsorted(polygon[starts], poly_of_corner)
    acc = np.stack([np.bincount(vert, weights=poly_vec[poly_index, k], minlength=n_vertices)
                    for k in range(3)], axis=1)
    return unit_rows(acc)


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
            seen = inc[start[v]:start[v + 1]]
            for a in range(seen.shape[0]):
                q = seen[a]
                dup = False
                for b in range(a):
                    if seen[b] == q:
                        dup = True
                        break
                if dup:
                    continue
                if (unit[own] * unit[q]).sum() >= cos_limit:
                    out[f, k] += poly_vec[q]
    return out


def _shading_vertices(vertices: np.ndarray, faces: np.ndarray,
                      corner_key: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split file vertices where corners of one vertex have different normals.

    Parameters
    ----------
    corner_key : ndarray, shape (F * 3,), int64
        An id of the normal used at each corner.

    Returns
    -------
    vertex : ndarray, shape (S,), int64
        File vertex of each shading vertex, in file order.
    triangles : ndarray, shape (F, 3), int64
        Corners re-indexed to shading vertices.
    """
    corner_vertex = faces.reshape(-1)
    stride = np.int64(corner_key.max()) + 1 if len(corner_key) else 1
    keys, inverse = np.unique(corner_vertex * stride + corner_key, return_inverse=True)
    return keys // stride, inverse.reshape(faces.shape)


#: Coordinates up to this magnitude (and down to its inverse) are used as they are.
UNIT_RANGE = 2.0 ** 64


def coordinate_unit(vertices: np.ndarray) -> float:
    """The power of two :attr:`RenderMesh.unit` for these coordinates (1 when ordinary)."""
    if not len(vertices):
        return 1.0
    big = float(np.abs(vertices).max())
    if not (0.0 < big < math.inf) or 1.0 / UNIT_RANGE <= big <= UNIT_RANGE:
        return 1.0
    return math.ldexp(1.0, -math.frexp(big)[1])  # big * unit in [0.5, 1)


def prepare(mesh: Mesh, crease_angle: float = 180.0) -> RenderMesh:
    """Compute everything the renderer needs that does not change per frame."""
    verts, faces = mesh.vertices, mesh.faces
    unit = coordinate_unit(verts)
    if unit != 1.0:
        verts = verts * unit  # exact: a power of two
    cross = triangle_cross(verts, faces)
    newell = polygon_normals(cross, mesh.polygon)
    valid = (np.linalg.norm(cross, axis=1) > 0) & (np.linalg.norm(newell, axis=1) > 0)
    face_normal = unit_rows(newell)
    centroid = polygon_centroids(verts, faces, cross, mesh.polygon)
    if mesh.normals is not None and mesh.face_normals is not None:
        vertex, tris = _shading_vertices(verts, faces, mesh.face_normals.reshape(-1))
        key_normals = unit_rows(mesh.normals)
        normal_of = np.empty(len(vertex), np.int64)
        normal_of[tris.reshape(-1)] = mesh.face_normals.reshape(-1)
        normals = key_normals[normal_of]
    elif crease_angle >= 180.0:
        vertex, tris = np.arange(len(verts)), faces
        normals = smooth_normals(len(verts), faces, mesh.polygon, newell)
    else:
        starts = _polygon_starts(mesh.polygon)
        poly_of_face = np.searchsorted(mesh.polygon[starts], mesh.polygon)
        corner = _crease_corner_normals(faces, poly_of_face, newell[starts], len(verts),
                                        math.cos(math.radians(crease_angle)))
        corner = unit_rows(corner.reshape(-1, 3))
        _, key = np.unique(np.round(corner, 12), axis=0, return_inverse=True)
        vertex, tris = _shading_vertices(verts, faces, key.reshape(-1))
        normals = np.empty((len(vertex), 3))
        normals[tris.reshape(-1)] = corner
    used = np.zeros(len(verts), bool)
    used[faces.reshape(-1)] = True
    pts = verts[used] if used.any() else np.zeros((1, 3))
    center = (pts.min(axis=0) + pts.max(axis=0)) / 2
    radius = float(np.sqrt(((pts - center) ** 2).sum(axis=1).max()))
    face_material = mesh.face_material if len(mesh.face_material) == len(faces) \
        else np.full(len(faces), -1, np.int32)
    return RenderMesh(
        positions=np.ascontiguousarray(verts[vertex]), normals=np.ascontiguousarray(normals),
        triangles=np.ascontiguousarray(tris, dtype=np.int64), vertex=vertex,
        face_normal=face_normal, face_centroid=centroid, valid=valid,
        edges=mesh.edges, face_material=face_material.astype(np.int32), polygon=mesh.polygon,
        materials=mesh.materials, center=center, radius=radius, unit=unit)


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
    key = np.where(bit, key, -1 - np.arange(3 * f))   # non-edges never collide
    _, first = np.unique(key, return_index=True)
    keep = np.zeros(3 * f, bool)
    keep[first] = True
    keep &= bit
    return (keep.reshape(f, 3) * np.array([1, 2, 4])).sum(axis=1).astype(np.uint8)
