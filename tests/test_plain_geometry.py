"""The numpy twin of mesh preparation (termshade.plain.geometry) against the kernels."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from termshade import geometry as kernel
from termshade.io import builtin_mesh, load_mesh
from termshade.mesh import Material, Mesh, triangle_mesh
from termshade.plain import geometry as plain

MODELS = Path("/work/shared/models")
BUILTINS = ["cube", "prism", "sphere", "torus", "teapot", "triangle"]
SHARED = ["stanford-bunny.obj", "suzanne.obj", "teapot.obj", "linux-mascot-tux.obj"]
CREASES = [0.0, 30.0, 90.0, 180.0]
INTEGER_FIELDS = ["triangles", "vertex", "valid", "edges", "face_material", "polygon"]
FLOAT_FIELDS = ["positions", "normals", "face_normal", "face_centroid", "center"]


def assert_same_render_mesh(a: kernel.RenderMesh, b: kernel.RenderMesh) -> None:
    """Integer arrays identical, float arrays bitwise equal (signs of zero included),
    everything C-contiguous as the kernels need it."""
    assert type(b) is kernel.RenderMesh
    for name in INTEGER_FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        np.testing.assert_array_equal(y, x, err_msg=name)
    for name in FLOAT_FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        assert y.dtype == np.float64 and x.shape == y.shape, name
        assert y.flags.c_contiguous, name
        np.testing.assert_array_equal(y.view(np.int64), x.view(np.int64), err_msg=name)
    assert b.triangles.flags.c_contiguous
    assert (b.radius, b.unit, b.materials) == (a.radius, a.unit, a.materials)
    assert isinstance(b.radius, float)


def without_normals(mesh: Mesh) -> Mesh:
    return replace(mesh, normals=None, face_normals=None)


@pytest.mark.parametrize("crease", CREASES)
@pytest.mark.parametrize("name", BUILTINS)
def test_builtins(name, crease):
    mesh = builtin_mesh(name)
    assert_same_render_mesh(
        kernel.build_render_mesh(mesh, crease), plain.build_render_mesh(mesh, crease)
    )
    bare = without_normals(mesh)  # polygons (quads, the prism's caps) without file normals
    assert_same_render_mesh(
        kernel.build_render_mesh(bare, crease), plain.build_render_mesh(bare, crease)
    )


@pytest.mark.parametrize("crease", [0.0, 30.0, 180.0])
@pytest.mark.parametrize("name", SHARED)
def test_shared_models(name, crease):
    path = MODELS / name
    if not path.exists():
        pytest.skip(f"{path} missing")
    mesh = load_mesh(path)
    assert_same_render_mesh(
        kernel.build_render_mesh(mesh, crease), plain.build_render_mesh(mesh, crease)
    )
    if mesh.normals is not None:  # suzanne and the tux have vn
        bare = without_normals(mesh)
        assert_same_render_mesh(
            kernel.build_render_mesh(bare, crease), plain.build_render_mesh(bare, crease)
        )


def polygon_mesh(vertices, faces, polygon) -> Mesh:
    n = len(faces)
    return Mesh(
        vertices=np.asarray(vertices, float),
        faces=np.asarray(faces, np.int64),
        polygon=np.asarray(polygon, np.int64),
        edges=np.full(n, 7, np.uint8),
        face_material=np.full(n, -1, np.int32),
    )


SQUARES = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0], [5, 5, 5]]
ODD_FACES = [[0, 1, 2], [0, 2, 3], [1, 1, 2], [0, 0, 0], [1, 4, 5], [1, 5, 2], [0, 1, 4]]

ODD_MESHES = {
    # zero-area triangles, a triangle with a repeated vertex, an unused vertex,
    # a degenerate polygon and a quad
    "degenerate": polygon_mesh(SQUARES, ODD_FACES, [0, 0, 1, 2, 3, 3, 4]),
    "huge": triangle_mesh(np.array(SQUARES, float) * 1e30, ODD_FACES),
    "tiny": triangle_mesh(np.array(SQUARES, float) * 1e-300, ODD_FACES),
    "empty": triangle_mesh(np.zeros((3, 3)), np.zeros((0, 3), int)),
    # a non-planar 6-gon as a fan, its last triangle degenerate (repeated vertex)
    "fan": polygon_mesh(
        [[0, 0, 0], [1, 0, 0], [1.5, 1, 0.1], [1, 2, 0], [0, 2, 0.2], [-0.5, 1, 0]],
        [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5], [0, 5, 0]],
        [0] * 5,
    ),
    "signed zeros": triangle_mesh(
        [[-0.0, 0.0, -0.0], [1.0, -0.0, 0.0], [-0.0, 1.0, -0.0], [0.0, 0.0, 1.0]],
        [[0, 1, 2], [0, 2, 3], [0, 3, 1]],
    ),
}


@pytest.mark.parametrize("crease", CREASES)
@pytest.mark.parametrize("name", list(ODD_MESHES))
def test_odd_meshes(name, crease):
    mesh = ODD_MESHES[name]
    assert_same_render_mesh(
        kernel.build_render_mesh(mesh, crease), plain.build_render_mesh(mesh, crease)
    )


def test_materials_and_file_normals_per_corner():
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
    mesh = replace(
        triangle_mesh(
            v,
            [[0, 1, 2], [1, 3, 2]],
            normals=[[0, 0, 2.0], [0, 1, 1]],
            face_normals=[[0, 0, 0], [1, 1, 1]],
        ),
        materials=(Material(color=(1.0, 0.0, 0.0)),),
        face_material=np.array([0, -1], np.int32),
    )
    rm = plain.build_render_mesh(mesh)
    assert_same_render_mesh(kernel.build_render_mesh(mesh), rm)
    assert len(rm.positions) == 6  # vertices 1 and 2 carry two normals each


def test_random_polygon_soup():
    rng = np.random.default_rng(7)
    verts = rng.normal(size=(60, 3))
    faces, polygon = [], []
    for p in range(150):  # fans of 1 to 5 triangles over random (possibly repeated) vertices
        corners = rng.integers(0, 60, size=rng.integers(3, 8))
        for k in range(1, len(corners) - 1):
            faces.append([corners[0], corners[k], corners[k + 1]])
            polygon.append(p)
    mesh = polygon_mesh(verts, faces, polygon)
    for crease in CREASES:
        assert_same_render_mesh(
            kernel.build_render_mesh(mesh, crease), plain.build_render_mesh(mesh, crease)
        )


def test_a_vertex_with_many_normals_takes_the_sorting_path():
    # a fan of 100 triangles around vertex 0, each corner with its own file normal:
    # more normals at one vertex than first_alike's rounds
    n = 100
    ring = np.column_stack(
        [np.cos(np.arange(n) * 2 * np.pi / n), np.sin(np.arange(n) * 2 * np.pi / n), np.zeros(n)]
    )
    verts = np.vstack([[0, 0, 0.5], ring])
    faces = np.column_stack([np.zeros(n, int), 1 + np.arange(n), 1 + (np.arange(n) + 1) % n])
    normals = np.random.default_rng(3).normal(size=(3 * n, 3))
    mesh = triangle_mesh(verts, faces, normals=normals, face_normals=np.arange(3 * n).reshape(n, 3))
    assert_same_render_mesh(kernel.build_render_mesh(mesh), plain.build_render_mesh(mesh))


def test_first_alike_sorting_fallback_agrees_with_the_rounds():
    rng = np.random.default_rng(5)
    group = rng.integers(0, 20, size=500)
    value = rng.integers(0, 9, size=500)
    rounds = plain.first_alike(group, 20, value)
    sorting = plain.first_alike(group, 20, value, max_rounds=1)
    np.testing.assert_array_equal(rounds, sorting)
    for i in range(500):  # the definition, item by item
        same = np.flatnonzero((group == group[i]) & (value == value[i]))
        assert rounds[i] == same[0]


def test_shading_vertices_like_the_kernel():
    rng = np.random.default_rng(11)
    faces = rng.integers(0, 40, size=(200, 3))
    key = rng.integers(0, 3, size=600)
    tris, vertex, k = kernel.shading_vertices(faces, key, 40)
    got, first = plain.shading_vertices(faces, 40, key)
    np.testing.assert_array_equal(got, tris)
    np.testing.assert_array_equal(faces.reshape(-1)[first], vertex)
    np.testing.assert_array_equal(key[first], k)


def test_unit_rows_like_the_kernel():
    a = np.random.default_rng(2).normal(size=(50, 3)) * 10.0 ** np.arange(-25, 25)[:, None]
    a[3] = 0.0
    a[4] = [-0.0, 0.0, -0.0]
    got = plain.unit_rows(a)
    np.testing.assert_array_equal(got.view(np.int64), kernel.unit_rows(a).view(np.int64))
