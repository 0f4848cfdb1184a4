"""The numpy polygon splitter gives the numba kernel's triangles, bit for bit."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from termshade import kernels
from termshade.io import _triangulate as kernel
from termshade.io.builtin import builtin_mesh
from termshade.plain import triangulate as plain

_HERE = Path(__file__).resolve()
MODELS = next(
    (p / "shared" / "models" for p in _HERE.parents[2:4] if (p / "shared" / "models").is_dir()),
    _HERE.parents[2] / "shared" / "models",
)

SQUARE = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
DART = [(0, 0, 0), (2, 1, 0), (4, 0, 0), (2, 3, 0)]  # reflex corner 1


def packed(polygons):
    """face_start, cv and a distinct cn for a list of corner tuples."""
    sizes = [len(p) for p in polygons]
    face_start = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    cv = np.array([i for p in polygons for i in p], np.int64)
    return face_start, cv, 1000 + 3 * cv


def both(vertices, face_start, cv, cn):
    """Kernel and twin results, asserted identical (values, dtypes, shapes)."""
    vertices = np.ascontiguousarray(vertices, np.float64)
    want = kernel.triangulate(vertices, face_start, cv, cn)
    got = plain.triangulate(vertices, face_start, cv, cn)
    for name, w, g in zip(("faces", "polygon", "edges", "face_normals"), want, got, strict=True):
        assert g.dtype == w.dtype and g.shape == w.shape, name
        assert np.array_equal(g, w), name
    return got


def same_as_kernel(vertices, polygons):
    return both(vertices, *packed(polygons))


def test_convex_quad_is_the_fan_from_corner_0():
    faces, polygon, edges, fn = same_as_kernel(SQUARE, [(0, 1, 2, 3)])
    assert faces.tolist() == [[0, 1, 2], [0, 2, 3]]
    assert edges.tolist() == [3, 6] and polygon.tolist() == [0, 0]
    assert fn.tolist() == [[1000, 1003, 1006], [1000, 1006, 1009]]


@pytest.mark.parametrize("shift", range(4))
def test_concave_quad_clips_at_the_first_ear(shift):
    corners = tuple((np.arange(4) + shift) % 4)
    faces, _, edges, _ = same_as_kernel(DART, [corners])
    assert 1 in faces[0] and 1 in faces[1]  # the diagonal from the reflex corner
    assert edges.tolist() == [3, 3]


def test_concave_quads_mirrored_and_with_opposite_winding():
    polygons = [(0, 1, 2, 3), (0, 3, 2, 1), (3, 2, 1, 0)]
    same_as_kernel(DART, polygons)
    same_as_kernel(np.array(DART) * (1, -1, 1), polygons)


def test_pentagons_convex_and_concave():
    convex = [(np.cos(a), np.sin(a), 0.0) for a in np.linspace(0, 2 * np.pi, 6)[:-1]]
    star = [
        (np.cos(a) * r, np.sin(a) * r, 0.3)
        for a, r in zip(np.linspace(0, 2 * np.pi, 11)[:-1], [1, 0.4] * 5, strict=True)
    ]
    faces, _, edges, _ = same_as_kernel(convex, [tuple(range(5))])
    assert faces.tolist() == [[0, 1, 2], [0, 2, 3], [0, 3, 4]] and edges.tolist() == [3, 2, 6]
    same_as_kernel(star, [tuple(range(10)), tuple(range(9, -1, -1))])


def test_repeated_collinear_and_degenerate_polygons():
    v = [(0, 0, 0), (1, 0, 0), (2, 0, 0), (2, 1, 0), (0, 1, 0), (1, 1, 0), (1, 0.5, 0)]
    polygons = [
        (0, 1, 2, 3, 4),  # a straight corner
        (0, 0, 1, 3),  # a repeated corner
        (0, 1, 3, 3, 4, 4),  # two repeated corners
        (0, 1, 2),  # a triangle on a line
        (0, 1, 2, 1),  # all on a line: zero Newell normal
        (0, 0, 0, 0),  # a point
        (0, 2, 3, 6, 4),  # a reflex corner at 6
        (0, 2, 6, 3, 5, 4),  # reflex corner between collinear ones
        (0, 6, 2, 6, 3, 4),  # a repeated reflex corner
    ]
    same_as_kernel(v, polygons)


def test_non_planar_polygons():
    rng = np.random.default_rng(5)
    for m in (4, 5, 6, 9):
        flat = np.column_stack(
            [
                np.cos(np.arange(m) * 2 * np.pi / m),
                np.sin(np.arange(m) * 2 * np.pi / m),
                np.zeros(m),
            ]
        )
        for bump in (0.1, 1.0, 5.0):
            v = flat + rng.normal(size=flat.shape) * bump
            same_as_kernel(v, [tuple(range(m)), tuple(range(m - 1, -1, -1))])


def test_huge_tiny_and_non_finite_coordinates():
    for scale in (1e-310, 1e-200, 1e200, 1e307):
        same_as_kernel(np.array(DART) * scale, [(0, 1, 2, 3), (1, 2, 3, 0, 0)])
    for bad in (np.inf, -np.inf, np.nan):
        v = np.array(DART + [(1.0, 1.0, 0.0)])
        v[4, 2] = bad
        same_as_kernel(v, [(0, 1, 2, 3), (0, 1, 4, 2, 3), (0, 4, 1, 2)])


def test_no_faces_and_an_offset_face_start():
    face_start = np.zeros(1, np.int64)
    empty = np.zeros(0, np.int64)
    both(np.zeros((0, 3)), face_start, empty, empty)
    face_start, cv, cn = packed([(9, 9), (0, 1, 2, 3), (3, 2, 1, 0)])  # skip two corners
    both(DART, face_start[1:], cv, cn)


def test_split_polygons_triangles_only():
    face_start, cv, cn = packed([(0, 1, 2), (0, 2, 3)])
    results = []
    for backend in ("numba", "plain"):
        with kernels.forced(backend):
            results.append(kernel.split_polygons(np.array(SQUARE, float), face_start, cv, cn))
    for w, g in zip(*results, strict=True):
        assert np.array_equal(w, g) and w.dtype == g.dtype


coordinate = st.one_of(st.integers(-3, 3).map(float), st.floats(-10, 10, allow_nan=False, width=64))


@st.composite
def polygon_meshes(draw):
    """A few vertices (on a small grid or anywhere, maybe flat) and polygons over them."""
    nv = draw(st.integers(3, 12))
    v = np.array(
        draw(st.lists(st.tuples(coordinate, coordinate, coordinate), min_size=nv, max_size=nv))
    )
    if draw(st.booleans()):
        v[:, 2] = 0.5 * v[:, 0] - v[:, 1]  # planar
    v *= draw(st.sampled_from([1.0, 1e-300, 1e300]))
    corner = st.integers(0, nv - 1)
    polygons = draw(st.lists(st.lists(corner, min_size=3, max_size=9), min_size=1, max_size=8))
    return v, polygons


@settings(max_examples=400, deadline=None)
@given(polygon_meshes())
def test_random_polygons_match_the_kernel(mesh):
    v, polygons = mesh
    same_as_kernel(v, polygons)


def test_many_random_planar_polygons_match_the_kernel():
    rng = np.random.default_rng(11)
    for m in (4, 5, 6, 8, 13):
        n = 400
        v = rng.integers(-4, 5, size=(n * m, 3)).astype(float)
        v[: n * m // 2, 2] = v[: n * m // 2, 0]  # half of them planar
        polygons = [tuple(range(i * m, (i + 1) * m)) for i in range(n)]
        same_as_kernel(v, polygons)


def kernel_ear_clip(xy, eps):
    m = len(xy)
    out, bits = np.empty((m - 2, 3), np.int64), np.empty(m - 2, np.uint8)
    kernel.ear_clip(np.array(xy, np.float64).reshape(m, 2), m, eps, out, bits)
    return [tuple(t) for t in out.tolist()], bits.tolist()


point = st.tuples(st.integers(-3, 3).map(float), st.integers(-3, 3).map(float))


@settings(max_examples=400, deadline=None)
@given(st.lists(point, min_size=4, max_size=9), st.sampled_from([0.0, 1e-12, 0.5, 2.0]))
def test_ear_clip_of_any_corners_matches_the_kernel(xy, eps):
    """Either winding, repeated and collinear corners: every branch of the clipper."""
    assert plain.ear_clip(xy, eps) == kernel_ear_clip(xy, eps)


@pytest.mark.parametrize(
    "xy",
    [
        [(0, 0), (0, 1), (1, 1), (1, 0)],  # clockwise: no ear, tied turns
        [(0, 0), (0, 2), (2, 2), (3, 1), (2, 0)],  # clockwise pentagon
        [(0, 0), (1, 0), (2, 0), (3, 0), (1, 0)],  # all on a line
    ],
)
def test_ear_clip_without_ears_matches_the_kernel(xy):
    for eps in (0.0, 0.5):
        assert plain.ear_clip(xy, eps) == kernel_ear_clip(xy, eps)


def test_quad_clipping_at_once_matches_the_ear_clipper():
    """All 2-D quads on a 4 x 4 grid, either winding: ear, straight corner, sharpest turn."""
    g = np.arange(4.0)
    pts = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    rng = np.random.default_rng(2)
    quads = pts[rng.integers(0, len(pts), size=(20000, 4))]  # (n, 4, 2)
    for eps in (0.0, 0.5):
        k = plain._quad_corner(quads[:, :, 0].T, quads[:, :, 1].T, np.full(len(quads), eps))
        for quad, corner in zip(quads.tolist(), k.tolist(), strict=True):
            triangles, bits = plain.ear_clip([tuple(p) for p in quad], eps)
            assert triangles == [
                ((corner + 3) % 4, corner, (corner + 1) % 4),
                ((corner + 1) % 4, (corner + 2) % 4, (corner + 3) % 4),
            ]
            assert bits == [3, 3]


def test_borderline_winding_is_summed_with_math_atan2():
    """Turnings within a few ulp of 2 pi +- 1: np.arctan2's last bits must not decide."""
    rng = np.random.default_rng(0)
    m, n = 6, 4000
    angles = rng.uniform(0.5, 1.2, size=(m - 1, n))
    angles = np.vstack([angles, 2 * np.pi + rng.choice([1.0, -1.0], n) - angles.sum(0)])
    r = rng.uniform(0.5, 2.0, size=angles.shape)
    c, d = np.sin(angles) * r, np.cos(angles) * r
    want = [
        abs(sum(math.atan2(*cd) for cd in zip(c[:, i], d[:, i], strict=True)) - 2 * math.pi) < 1.0
        for i in range(n)
    ]
    assert plain._winds_once(c, d).tolist() == want


def read_polygons(path: Path):
    """Vertices, face_start, cv and cn (or cv) of an OBJ file's faces, by a small parser."""
    vertices, corners, normals, sizes = [], [], [], []
    nv = nvn = 0
    for line in path.read_text().splitlines():
        parts = line.split()
        if parts[:1] == ["v"]:
            vertices.append([float(x) for x in parts[1:4]])
            nv += 1
        elif parts[:1] == ["vn"]:
            nvn += 1
        elif parts[:1] == ["f"]:
            sizes.append(len(parts) - 1)
            for c in parts[1:]:
                fields = c.split("/")
                i = int(fields[0])
                corners.append(i - 1 if i > 0 else nv + i)
                k = int(fields[2]) if len(fields) > 2 and fields[2] else 0
                normals.append(k - 1 if k > 0 else nvn + k)
    face_start = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    cv = np.array(corners, np.int64)
    cn = np.array(normals, np.int64) if nvn else cv
    return np.array(vertices, np.float64), face_start, cv, cn


@pytest.mark.parametrize("name", ["suzanne.obj", "linux-mascot-tux.obj", "teapot.obj"])
def test_shared_meshes(name):
    path = MODELS / name
    if not path.exists():
        pytest.skip(f"{path} not available")
    vertices, face_start, cv, cn = read_polygons(path)
    faces, polygon, _, _ = both(vertices, face_start, cv, cn)
    assert len(faces) == int(np.sum(np.diff(face_start) - 2))


def fan_polygons(mesh):
    """The polygons a fan-split mesh came from: corner and normal indices per polygon."""
    starts = np.flatnonzero(np.r_[True, mesh.polygon[1:] != mesh.polygon[:-1]])
    ends = np.r_[starts[1:], len(mesh.faces)]
    normals = mesh.face_normals if mesh.face_normals is not None else mesh.faces
    cv, cn = [], []
    for a, b in zip(starts, ends, strict=True):
        cv.append([*mesh.faces[a, :2], *mesh.faces[a:b, 2]])
        cn.append([*normals[a, :2], *normals[a:b, 2]])
    face_start = np.concatenate([[0], np.cumsum([len(c) for c in cv])]).astype(np.int64)
    return face_start, np.concatenate(cv).astype(np.int64), np.concatenate(cn).astype(np.int64)


@pytest.mark.parametrize("name", ["cube", "prism", "sphere", "torus", "triangle"])
def test_builtins_split_by_the_kernel_are_their_own_fans(name):
    """The built-ins fan their polygons themselves; the kernel would split them the same."""
    mesh = builtin_mesh(name)
    face_start, cv, cn = fan_polygons(mesh)
    faces, polygon, edges, fn = both(mesh.vertices, face_start, cv, cn)
    assert np.array_equal(faces, mesh.faces) and np.array_equal(edges, mesh.edges)
    assert np.array_equal(polygon, mesh.polygon)
    if mesh.face_normals is not None:
        assert np.array_equal(fn, mesh.face_normals)


def grid_quads(n_side: int, bumpy: bool = True):
    """An n_side x n_side grid of quads over a wavy height field."""
    i, j = np.meshgrid(np.arange(n_side + 1), np.arange(n_side + 1), indexing="ij")
    z = np.sin(i * 0.3) * np.cos(j * 0.2) if bumpy else np.zeros(i.shape)
    vertices = np.column_stack([i.ravel(), j.ravel(), z.ravel()]).astype(np.float64)
    a = (np.arange(n_side)[:, None] * (n_side + 1) + np.arange(n_side)[None, :]).ravel()
    cv = np.column_stack([a, a + n_side + 1, a + n_side + 2, a + 1]).ravel().astype(np.int64)
    face_start = np.arange(0, cv.size + 1, 4, dtype=np.int64)
    return vertices, face_start, cv


def test_a_grid_of_quads_and_its_concave_twin():
    vertices, face_start, cv = grid_quads(60)
    both(vertices, face_start, cv, cv)
    vertices[::7, 0] += 1.7  # pushes some corners past a diagonal: concave quads
    both(vertices, face_start, cv, cv)


def test_imports_only_numpy_and_modules_that_need_no_compiling():
    """No numba and no kernel module; termshade.lighting and termshade.output.cells
    reach numba only through termshade.jit's njit (to be made lazy)."""
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(plain))
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert names - {"__future__"} == {"math", "numpy"}
