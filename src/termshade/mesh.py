"""The mesh as loaded: positions, triangles and the file's normals and materials.

A :class:`Mesh` is what every loader returns and what the rest of the
pipeline reads. It keeps the file's vertices in the file's order (nothing is
merged, but for STL's corners: :func:`termshade.io._weld.weld`) and its faces in the file's order,
polygons split into triangles.
"""

from __future__ import annotations

from dataclasses import field

import numpy as np

from termshade.classcache import dataclass
from termshade.material import Material

__all__ = ["Material", "Mesh", "triangle_mesh"]


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh in object space.

    Attributes
    ----------
    vertices : ndarray, shape (V, 3), float64
        Positions, in the file's order.
    faces : ndarray, shape (F, 3), int64
        Triangles as indices into ``vertices``, counter-clockwise seen from
        outside. Polygons of the file are split into consecutive triangles.
    polygon : ndarray, shape (F,), int64
        For each triangle, the index of the file face (polygon) it comes from.
        Non-decreasing; equal to ``arange(F)`` for an all-triangle mesh.
    edges : ndarray, shape (F,), uint8
        Bit i set when the triangle's edge from corner i to corner (i+1) % 3
        is an edge of its polygon (not a diagonal added by the split).
        ``7`` for every triangle of an all-triangle mesh.
    normals : ndarray, shape (N, 3), float64, or None
        The file's normal list (OBJ ``vn``), not necessarily unit length.
    face_normals : ndarray, shape (F, 3), int64, or None
        For each triangle corner, an index into ``normals``. Set only when
        every corner of every face has a normal in the file.
    materials : tuple of Material
        The file's materials (MTL), possibly empty.
    face_material : ndarray, shape (F,), int32
        Index into ``materials`` per triangle; -1 means the scene's material.
    name : str
        A short name for display (file name or built-in model name).
    warnings : tuple of str
        Problems that did not stop loading (e.g. a missing MTL file), each a
        one-line ``FILE:LINE: what`` message for the CLI to print.
    companions : tuple of str
        The other files the reader looked at, found or not (an OBJ's MTL
        files): a copy of the mesh kept on disk (:mod:`termshade.io.meshcache`)
        holds while they and the file are unchanged.
    """

    vertices: np.ndarray
    faces: np.ndarray
    polygon: np.ndarray
    edges: np.ndarray
    normals: np.ndarray | None = None
    face_normals: np.ndarray | None = None
    materials: tuple[Material, ...] = ()
    face_material: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    name: str = "mesh"
    warnings: tuple[str, ...] = ()
    companions: tuple[str, ...] = ()

    @property
    def n_triangles(self) -> int:
        return int(self.faces.shape[0])

    @property
    def n_polygons(self) -> int:
        return int(self.polygon[-1]) + 1 if len(self.polygon) else 0


def triangle_mesh(
    vertices: np.ndarray,
    faces: np.ndarray,
    *,
    name: str = "mesh",
    normals: np.ndarray | None = None,
    face_normals: np.ndarray | None = None,
) -> Mesh:
    """Build a :class:`Mesh` whose faces are all triangles.

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
    faces : array_like, shape (F, 3), integer
    normals : array_like, shape (N, 3), optional
    face_normals : array_like, shape (F, 3), integer, optional
    """
    faces = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    n = faces.shape[0]
    return Mesh(
        vertices=np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3),
        faces=faces,
        polygon=np.arange(n, dtype=np.int64),
        edges=np.full(n, 7, dtype=np.uint8),
        normals=(
            None if normals is None else np.ascontiguousarray(normals, np.float64).reshape(-1, 3)
        ),
        face_normals=(
            None
            if face_normals is None
            else np.ascontiguousarray(face_normals, np.int64).reshape(-1, 3)
        ),
        face_material=np.full(n, -1, dtype=np.int32),
        name=name,
    )
