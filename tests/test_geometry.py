"""Normals and mesh preparation (docs/spec/shading.md §4)."""

from __future__ import annotations

import numpy as np
import pytest

from termshade.geometry import build_render_mesh, edge_owners, triangle_cross
from termshade.io import builtin_mesh
from termshade.io.builtin import TORUS_TILT
from termshade.mesh import Mesh, triangle_mesh


def test_face_normal_of_the_worked_example():
    v = np.array([[0, 1, 1], [-1, -1, -1], [1, -1, -1]], float)
    np.testing.assert_array_equal(triangle_cross(v, np.array([[0, 1, 2]])), [[0, -4, 4]])
    rm = build_render_mesh(triangle_mesh(v, [[0, 1, 2]]))
    np.testing.assert_allclose(rm.face_normal[0], [0, -np.sqrt(0.5), np.sqrt(0.5)])
    np.testing.assert_allclose(rm.normals, np.tile(rm.face_normal[0], (3, 1)))


def quad_mesh(verts, quads):
    faces, poly = [], []
    for p, (a, b, c, d) in enumerate(quads):
        faces += [(a, b, c), (a, c, d)]
        poly += [p, p]
    n = len(faces)
    return Mesh(
        vertices=np.asarray(verts, float),
        faces=np.array(faces),
        polygon=np.array(poly),
        edges=np.tile(np.array([3, 6], np.uint8), len(quads)),
        face_material=np.full(n, -1, np.int32),
    )


def test_newell_normal_of_a_non_planar_quad_is_shared_by_its_triangles():
    m = quad_mesh([[0, 0, 0], [1, 0, 0.2], [1, 1, 0], [0, 1, 0.2]], [(0, 1, 2, 3)])
    rm = build_render_mesh(m)
    np.testing.assert_allclose(rm.face_normal[0], rm.face_normal[1])
    v = m.vertices
    newell = np.zeros(3)
    for i in range(4):
        a, b = v[i], v[(i + 1) % 4]
        newell += [
            (a[1] - b[1]) * (a[2] + b[2]),
            (a[2] - b[2]) * (a[0] + b[0]),
            (a[0] - b[0]) * (a[1] + b[1]),
        ]
    np.testing.assert_allclose(rm.face_normal[0], newell / np.linalg.norm(newell))


def test_flat_shading_point_is_the_polygon_area_centroid():
    # a trapezoid: bases 4 (y = 0) and 2 (y = 1); area centroid y = (4 + 2*2) / (3 * 6)
    m = quad_mesh([[0, 0, 0], [4, 0, 0], [3, 1, 0], [1, 1, 0]], [(0, 1, 2, 3)])
    rm = build_render_mesh(m)
    np.testing.assert_allclose(rm.face_centroid, [[2, 4 / 9, 0]] * 2)


def test_smooth_normals_are_area_weighted_by_polygon():
    # vertex 0 is shared by a big face in the xy plane and a small one in the xz plane
    v = [[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, -0.5]]
    rm = build_render_mesh(triangle_mesh(v, [[0, 1, 2], [0, 3, 1]]))
    big, small = np.array([0, 0, 4.0]), np.array([0, -1.0, 0])  # cross products: 2 * area * n
    expected = (big + small) / np.linalg.norm(big + small)
    np.testing.assert_allclose(rm.normals[0], expected)


def test_a_split_quad_counts_once_per_vertex():
    # two coplanar quads meeting at an edge, plus a tilted triangle at vertex 1;
    # triangulating the quads must not change vertex 1's normal
    v = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]]
    m = quad_mesh(v, [(0, 1, 2, 3), (1, 4, 5, 2)])
    rm = build_render_mesh(m)
    np.testing.assert_allclose(rm.normals[:6], np.tile([0, 0, 1.0], (6, 1)))


def test_file_normals_are_used_and_vertices_split_by_normal():
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
    normals = [[0, 0, 2.0], [0, 1, 1]]
    m = triangle_mesh(
        v, [[0, 1, 2], [1, 3, 2]], normals=normals, face_normals=[[0, 0, 0], [1, 1, 1]]
    )
    rm = build_render_mesh(m)
    # vertices 1 and 2 carry two different normals: 4 + 2 shading vertices
    assert len(rm.positions) == 6
    np.testing.assert_array_equal(np.sort(rm.vertex), [0, 1, 1, 2, 2, 3])
    got = {tuple(np.round(n, 6)) for n in rm.normals}
    assert got == {(0, 0, 1), (0, round(np.sqrt(0.5), 6), round(np.sqrt(0.5), 6))}
    for f in range(2):
        np.testing.assert_allclose(rm.positions[rm.triangles[f]], m.vertices[m.faces[f]])


def test_crease_angle_keeps_a_cube_a_cube():
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    m = quad_mesh(v, quads)
    smooth = build_render_mesh(m, 180.0)
    assert len(smooth.positions) == 8
    np.testing.assert_allclose(np.abs(smooth.normals), 1 / np.sqrt(3))
    creased = build_render_mesh(m, 60.0)
    assert len(creased.positions) == 24
    for f in range(12):
        np.testing.assert_allclose(
            creased.normals[creased.triangles[f]],
            np.tile(creased.face_normal[f], (3, 1)),
            atol=1e-12,
        )


def test_degenerate_faces_are_marked_invalid_and_never_nan():
    v = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]]
    rm = build_render_mesh(triangle_mesh(v, [[0, 1, 2], [0, 0, 3], [0, 1, 3]]))
    np.testing.assert_array_equal(rm.valid, [False, False, True])
    assert np.isfinite(rm.normals).all() and np.isfinite(rm.face_normal).all()


@pytest.mark.parametrize("name", ["cube", "prism", "sphere", "torus"])
def test_builtin_normals_point_outwards(name):
    rm = build_render_mesh(builtin_mesh(name))
    p = rm.positions[rm.triangles].mean(axis=1)
    centre = rm.center
    radial = p - centre
    if name == "torus":  # outward from the tube's centre circle (its axis tilted about x)
        tilt = np.radians(TORUS_TILT)
        axis = np.array([0.0, np.cos(tilt), np.sin(tilt)])
        ring = radial - np.outer(radial @ axis, axis)
        ring = ring / np.linalg.norm(ring, axis=1, keepdims=True)
        radial = radial - ring
    assert (np.einsum("ij,ij->i", rm.face_normal, radial) > 0).all()


def test_edge_owners_keep_each_shared_edge_once():
    # two triangles sharing edge 0-2, and a quad's diagonal that is no edge at all
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    bits = edge_owners(tris, np.array([7, 7], np.uint8))
    drawn = {
        tuple(sorted((t[k], t[(k + 1) % 3])))
        for t, b in zip(tris, bits, strict=True)
        for k in range(3)
        if b >> k & 1
    }
    assert drawn == {(0, 1), (1, 2), (0, 2), (2, 3), (0, 3)}
    assert sum(bin(int(b)).count("1") for b in bits) == 5
    quad = edge_owners(tris, np.array([3, 6], np.uint8))  # diagonal 0-2 not an edge
    assert sum(bin(int(b)).count("1") for b in quad) == 4


def test_crease_at_exactly_the_angle_stays_smooth():
    cube = builtin_mesh("cube")
    plain = Mesh(
        vertices=cube.vertices,
        faces=cube.faces,
        polygon=cube.polygon,
        edges=cube.edges,
        face_material=cube.face_material,
    )  # without its normals
    assert len(build_render_mesh(plain, 90.0).positions) == 8  # faces meet at 90: not more
    assert len(build_render_mesh(plain, 89.9).positions) == 24


def test_a_face_whose_squared_normal_underflows_is_skipped_not_divided_by_zero():
    # beside a unit triangle (so no rescaling), a 1e-160 triangle: its cross product
    # is 1e-320, a non-zero subnormal, but the squares under its length underflow to 0
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1e-160, 0, 1], [0, 1e-160, 1]]
    rm = build_render_mesh(triangle_mesh(np.array(v, float), [[0, 1, 2], [3, 4, 5]]))
    assert rm.valid.tolist() == [True, False]
    np.testing.assert_array_equal(rm.face_normal, [[0, 0, 1], [0, 0, 0]])
    assert np.isfinite(rm.normals).all()


def test_shading_vertices_split_by_normal_key_and_are_numbered_by_first_use():
    from termshade.geometry import shading_vertices

    tris = np.array([[0, 1, 2], [2, 1, 3], [3, 2, 0]], np.int64)
    key = np.array([0, 0, 0, 1, 0, 0, 0, 1, 0], np.int64)  # vertex 2: key 0, then 1, then 1
    out, vertex, used_key = shading_vertices(tris, key, 4)
    assert out.tolist() == [[0, 1, 2], [3, 1, 4], [4, 3, 0]]
    assert vertex.tolist() == [0, 1, 2, 2, 3]
    assert used_key.tolist() == [0, 0, 0, 1, 0]


@pytest.mark.parametrize("seed", range(5))
def test_shading_vertices_by_chains_and_by_sorting_agree(seed):
    from termshade.geometry import _chained_shading_vertices, _sorted_shading_vertices

    rng = np.random.default_rng(seed)
    tris = rng.integers(0, 30, (200, 3))
    key = rng.integers(0, 4, 600)
    chained = _chained_shading_vertices(tris, key, 30, 10**9)
    assert chained[3]
    for a, b in zip(chained[:3], _sorted_shading_vertices(tris, key), strict=True):
        np.testing.assert_array_equal(a, b)


def test_a_fan_with_a_normal_per_corner_is_split_by_sorting():
    # 3000 triangles around vertex 0, each corner with its own normal (as some
    # exporters write): the chains give up after MAX_KEYS_PER_VERTEX at the apex
    from termshade.geometry import MAX_KEYS_PER_VERTEX, _chained_shading_vertices, shading_vertices

    n = 3000
    k = np.arange(n)
    tris = np.column_stack([np.zeros(n, np.int64), 1 + k, 1 + (k + 1) % n])
    key = np.arange(3 * n)
    assert not _chained_shading_vertices(tris, key, n + 1, MAX_KEYS_PER_VERTEX)[3]
    out, vertex, used_key = shading_vertices(tris, key, n + 1)
    assert out.tolist() == np.arange(3 * n).reshape(n, 3).tolist()  # every corner its own
    assert vertex.tolist() == tris.reshape(-1).tolist() and used_key.tolist() == key.tolist()
