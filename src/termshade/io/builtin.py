"""Built-in models, by name: analytic shapes, the Utah teapot, Tux and the spec's triangle.

Every closed model is counter-clockwise seen from outside. Quads and caps
are kept as polygons (``Mesh.polygon``/``Mesh.edges``) so that a wireframe
shows their edges and not the diagonals of the split. Analytic normals are
set where the shape has them (``normals`` + ``face_normals``); the teapot, Tux
and the triangle have none (the pipeline computes them). Tux is the one
built-in with materials of its own (``data/tux.mtl``); the teapot and Tux are
read from package data (``data/SOURCES.md`` gives their origin and licence).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence

import numpy as np

from termshade import DATA
from termshade.errors import MeshError
from termshade.mesh import Mesh

#: The names :func:`builtin_mesh` knows.
BUILTIN_NAMES = ("cube", "prism", "sphere", "torus", "teapot", "tux", "triangle")


def _from_polygons(
    name: str,
    vertices,
    polygons: Sequence[tuple[int, ...]],
    normals=None,
    corner_normals: Sequence[tuple[int, ...]] | None = None,
) -> Mesh:
    """A Mesh from convex polygons, each split as a fan from its first corner.

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
    polygons : list of tuple of int
        Corner vertex indices, counter-clockwise from outside.
    normals : array_like, shape (N, 3), optional
    corner_normals : list of tuple of int, optional
        Normal index per polygon corner (same shape as ``polygons``).
    """
    faces, fn, poly, edges = [], [], [], []
    for p, corners in enumerate(polygons):
        m = len(corners)
        for k in range(1, m - 1):
            faces.append((corners[0], corners[k], corners[k + 1]))
            if corner_normals is not None:
                cn = corner_normals[p]
                fn.append((cn[0], cn[k], cn[k + 1]))
            poly.append(p)
            edges.append(2 | (1 if k == 1 else 0) | (4 if k == m - 2 else 0))
    n = len(faces)
    return Mesh(
        vertices=np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3),
        faces=np.array(faces, dtype=np.int64).reshape(n, 3),
        polygon=np.array(poly, dtype=np.int64),
        edges=np.array(edges, dtype=np.uint8),
        normals=(
            None if normals is None else np.ascontiguousarray(normals, np.float64).reshape(-1, 3)
        ),
        face_normals=None if corner_normals is None else np.array(fn, dtype=np.int64).reshape(n, 3),
        face_material=np.full(n, -1, dtype=np.int32),
        name=name,
    )


def cube() -> Mesh:
    """Cube [-1, 1]^3: 8 shared vertices, 6 quads, one normal per side (6)."""
    vertices: list[tuple[int, ...]] = [
        ((k & 1) * 2 - 1, (k >> 1 & 1) * 2 - 1, (k >> 2 & 1) * 2 - 1) for k in range(8)
    ]
    polygons: list[tuple[int, ...]] = []
    corner_normals: list[tuple[int, ...]] = []
    normals: list[list[float]] = []
    for axis in range(3):
        b, c = (axis + 1) % 3, (axis + 2) % 3  # e_b x e_c = e_axis
        for sign in (-1, 1):
            corners = []
            for ub, uc in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = [0, 0, 0]
                p[axis], p[b], p[c] = sign, ub, uc
                corners.append(vertices.index(tuple(p)))
            if sign < 0:
                corners.reverse()
            n = [0.0, 0.0, 0.0]
            n[axis] = float(sign)
            corner_normals.append((len(normals),) * 4)
            normals.append(n)
            polygons.append(tuple(corners))
    return _from_polygons("cube", vertices, polygons, normals, corner_normals)


def _ring(n: int) -> tuple[np.ndarray, np.ndarray]:
    """cos and -sin of n equal angles: counter-clockwise seen from +y."""
    theta = 2.0 * np.pi * np.arange(n) / n
    return np.cos(theta), -np.sin(theta)


def prism(sides: int = 12) -> Mesh:
    """The lecture's cylinder: an n-sided prism, radius 1, y from -1 to 1.

    Side quads have radial vertex normals (smooth around, as in the lecture);
    the two cap n-gons share the positions and have axial normals.
    """
    x, z = _ring(sides)
    vertices = np.concatenate(
        [np.column_stack([x, -np.ones(sides), z]), np.column_stack([x, np.ones(sides), z])]
    )
    normals = np.concatenate(
        [np.column_stack([x, np.zeros(sides), z]), [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]]
    )
    polygons: list[tuple[int, ...]] = []
    corner_normals: list[tuple[int, ...]] = []
    for i in range(sides):
        j = (i + 1) % sides
        polygons.append((i, j, sides + j, sides + i))
        corner_normals.append((i, j, j, i))
    polygons.append(tuple(range(sides, 2 * sides)))
    corner_normals.append((sides,) * sides)
    polygons.append(tuple(range(sides - 1, -1, -1)))
    corner_normals.append((sides + 1,) * sides)
    return _from_polygons("prism", vertices, polygons, normals, corner_normals)


def sphere(segments: int = 24, rings: int = 12) -> Mesh:
    """Unit UV sphere; triangles at the poles, quads elsewhere; normals = positions."""
    x, z = _ring(segments)
    phi = np.pi * np.arange(1, rings) / rings
    rho, y = np.sin(phi), np.cos(phi)
    body = np.column_stack(
        [np.outer(rho, x).ravel(), np.repeat(y, segments), np.outer(rho, z).ravel()]
    )
    vertices = np.concatenate([[[0.0, 1.0, 0.0]], body, [[0.0, -1.0, 0.0]]])
    south = len(vertices) - 1

    def at(r: int, j: int) -> int:  # ring r in 1 .. rings-1 (top to bottom)
        return 1 + (r - 1) * segments + j % segments

    polygons: list[tuple[int, ...]] = [(at(1, j), at(1, j + 1), 0) for j in range(segments)]
    for r in range(1, rings - 1):
        polygons += [
            (at(r + 1, j), at(r + 1, j + 1), at(r, j + 1), at(r, j)) for j in range(segments)
        ]
    polygons += [(south, at(rings - 1, j + 1), at(rings - 1, j)) for j in range(segments)]
    return _from_polygons("sphere", vertices, polygons, vertices, polygons)


TORUS_TILT = 30.0
"""Degrees the built-in torus's axis leans from y towards +z (a turn about x): the default
camera looks along -z, and a torus around y itself was seen edge-on, its hole hidden."""


def torus(segments: int = 32, rings: int = 16, major: float = 1.0, minor: float = 0.4) -> Mesh:
    """Torus around the y axis turned :data:`TORUS_TILT` degrees about x (its top towards
    the viewer): ``segments`` around the ring, ``rings`` around the tube."""
    x, z = _ring(segments)
    phi = 2 * np.pi * np.arange(rings) / rings
    cphi, sphi = np.cos(phi), np.sin(phi)
    # vertex (i, j) = i * rings + j
    normals = np.stack(
        [np.outer(x, cphi), np.broadcast_to(sphi, (segments, rings)), np.outer(z, cphi)], axis=-1
    ).reshape(-1, 3)
    centres = np.repeat(np.column_stack([x, np.zeros(segments), z]) * major, rings, axis=0)
    vertices = centres + minor * normals
    c, s = np.cos(np.radians(TORUS_TILT)), np.sin(np.radians(TORUS_TILT))
    turn = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])  # (y, z) -> (c y - s z, ...)
    vertices, normals = vertices @ turn.T, normals @ turn.T

    def at(i: int, j: int) -> int:
        return (i % segments) * rings + j % rings

    polygons = [
        (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1))
        for i in range(segments)
        for j in range(rings)
    ]
    return _from_polygons("torus", vertices, polygons, normals, polygons)


def _package_obj(file: str, name: str) -> Mesh:
    """An OBJ file of the package's ``data/`` folder (with the MTL files beside it)."""
    from termshade.io import meshcache

    path = os.path.join(DATA, file)
    mesh = meshcache.lookup(path)
    if mesh is None:
        from termshade.io.obj import read_obj  # not needed for a kept copy

        mesh = meshcache.read(path, read_obj)
    return meshcache.adopt(_renamed(mesh, name), mesh)


def teapot() -> Mesh:
    """The Utah teapot (Newell 1975), from the package's ``data/teapot.obj``: 3644
    vertices, 6320 triangles and a normal per position, so that its 32 patches, which
    repeat the vertices of their shared edges, shade without seams
    (``docs/make_teapot_normals.py``)."""
    return _package_obj("teapot.obj", "teapot")


def tux() -> Mesh:
    """Tux (CC0), from ``data/tux.obj`` and ``data/tux.mtl``: 7998 triangles, 3 materials."""
    return _package_obj("tux.obj", "tux")


def triangle() -> Mesh:
    """The worked example of docs/spec/shading.md §3: P1 (0, 1, 1), P2 (-1, -1, -1),
    P3 (1, -1, -1)."""
    return _from_polygons("triangle", [(0, 1, 1), (-1, -1, -1), (1, -1, -1)], [(0, 1, 2)])


def _renamed(mesh: Mesh, name: str) -> Mesh:
    from dataclasses import replace

    return replace(mesh, name=name)


def _check_int(model: str, key: str, value, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise MeshError(f"{model}: {key} must be an integer, got {value!r}")
    if value < least:
        raise MeshError(f"{model}: {key} must be at least {least}, got {value}")
    return int(value)


def _check_float(model: str, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise MeshError(f"{model}: {key} must be a number, got {value!r}")
    if not math.isfinite(value) or value <= 0:
        raise MeshError(f"{model}: {key} must be a positive number, got {value}")
    return float(value)


# name -> (builder, {parameter: least integer value, or None for a positive float})
#: name -> (builder, parameter -> least int value, or None for a float)
_BUILDERS: dict[str, tuple[Callable[..., Mesh], dict[str, int | None]]] = {
    "cube": (cube, {}),
    "prism": (prism, {"sides": 3}),
    "sphere": (sphere, {"segments": 3, "rings": 2}),
    "torus": (torus, {"segments": 3, "rings": 3, "major": None, "minor": None}),
    "teapot": (teapot, {}),
    "tux": (tux, {}),
    "triangle": (triangle, {}),
}


def builtin_mesh(name: str, **params) -> Mesh:
    """A built-in model.

    Parameters
    ----------
    name : str
        One of :data:`BUILTIN_NAMES`.
    **params
        ``prism``: ``sides`` (int >= 3, default 12); ``sphere``: ``segments``
        (>= 3, 24), ``rings`` (>= 2, 12); ``torus``: ``segments`` (>= 3, 32),
        ``rings`` (>= 3, 16), ``major`` (1.0), ``minor`` (0.4, less than
        ``major``).

    Raises
    ------
    MeshError
        For an unknown name or parameter, or a parameter value out of range.
    """
    if name not in _BUILDERS:
        raise MeshError(f"unknown built-in model '{name}' (known: {', '.join(BUILTIN_NAMES)})")
    builder, allowed = _BUILDERS[name]
    checked = {}
    for key, value in params.items():
        if key not in allowed:
            known = ", ".join(allowed) or "none"
            raise MeshError(f"{name}: unknown parameter '{key}' (known: {known})")
        least = allowed[key]
        checked[key] = (
            _check_float(name, key, value) if least is None else _check_int(name, key, value, least)
        )
    if name == "torus" and checked.get("minor", 0.4) >= checked.get("major", 1.0):
        raise MeshError("torus: minor must be less than major")
    return builder(**checked)
