"""The numpy rasteriser (termshade.plain.raster) gives the numba kernels' pixels.

Every test draws the same input with both and compares: the face buffer and
the fragment counts must be identical, depth and barycentrics equal to float32
rounding.
"""

from __future__ import annotations

import importlib
import importlib.util
import subprocess
import sys
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from termshade import camera
from termshade import raster as kernel
from termshade.api import make_scene
from termshade.io.builtin import BUILTIN_NAMES
from termshade.mesh import Mesh
from termshade.plain import raster as plain

render_module = importlib.import_module("termshade.pipeline")  # the module, not termshade.render
MODELS = Path("/work/shared/models")
RTOL = 1e-5


# ---------------------------------------------------------------- helpers


def buffers(width, height):
    return (
        np.full((height, width), -1, np.int32),
        np.zeros((height, width, 3), np.float32),
        np.full((height, width), np.inf, np.float32),
        np.zeros((height, width), np.int32),
    )


def assert_same_visibility(a, b):
    """a, b: (face, bary, depth[, counts]) from the kernel and from numpy."""
    np.testing.assert_array_equal(a[0], b[0])
    covered = a[0] >= 0
    np.testing.assert_array_equal(np.isinf(a[2]), np.isinf(b[2]))
    np.testing.assert_allclose(b[2][covered], a[2][covered], rtol=RTOL)
    if a[1] is not None:
        np.testing.assert_allclose(b[1][covered], a[1][covered], rtol=RTOL, atol=1e-6)
    for extra_a, extra_b in zip(a[3:], b[3:], strict=True):
        np.testing.assert_array_equal(extra_a, extra_b)


def rasterize_both(
    positions,
    triangles,
    width,
    height,
    *,
    valid=None,
    mv=None,
    perspective=False,
    sx=1.0,
    sy=1.0,
    near=0.1,
    far=100.0,
    cull=False,
):
    """Run both rasterisers on fresh buffers; returns (kernel result, numpy result)."""
    positions = np.asarray(positions, np.float64).reshape(-1, 3)
    triangles = np.asarray(triangles, np.int64).reshape(-1, 3)
    valid = np.ones(len(triangles), bool) if valid is None else np.asarray(valid, bool)
    mv = np.eye(4) if mv is None else mv
    out = []
    for module in (kernel, plain):
        face, bary, depth, counts = buffers(width, height)
        module.rasterize(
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
            face,
            bary,
            depth,
            counts,
        )
        out.append((face, bary, depth, counts))
    return out


def pixel_positions(points, width, height, depth=5.0):
    """View-space points that an orthographic camera with sx = sy = 1 shows at the given
    pixel coordinates (x right, y down) and eye depths."""
    p = np.asarray(points, np.float64).reshape(-1, 2)
    d = np.broadcast_to(np.asarray(depth, np.float64), (len(p),))
    return np.column_stack([2 * p[:, 0] / width - 1, 1 - 2 * p[:, 1] / height, -d])


def draw_pixels(tris_px, width, height, depth=5.0, **kw):
    pos = pixel_positions(tris_px, width, height, depth)
    k, p = rasterize_both(pos, np.arange(len(pos)).reshape(-1, 3), width, height, **kw)
    assert_same_visibility(k, p)
    return k


@contextmanager
def backend(name, monkeypatch):
    """Within the block the pipeline rasterises with ``name``: "numba" or "plain"."""
    from termshade import kernels

    with kernels.forced(name):
        yield


def visibility_both(scene, width, height, monkeypatch, **kw):
    """The pipeline's visibility with the kernels, then with the numpy functions."""
    counts = np.zeros((height, width), np.int32)
    with backend("numba", monkeypatch):
        a = render_module.visibility(scene, width, height, counts=counts, **kw)
    with backend("plain", monkeypatch):
        counts_plain = np.zeros((height, width), np.int32)
        b = render_module.visibility(scene, width, height, counts=counts_plain, **kw)
    lines = scene.settings.mode in ("wire", "cull")
    assert_same_visibility(
        (a.face, None if lines else a.bary, a.depth, counts),
        (b.face, None if lines else b.bary, b.depth, counts_plain),
    )
    return a


# ---------------------------------------------------------------- the module


def test_constants_match_the_kernels():
    assert (plain.SUB_BITS, plain.SUB, plain.HALF, plain.GUARD) == (
        kernel.SUB_BITS,
        kernel.SUB,
        kernel.HALF,
        kernel.GUARD,
    )


def test_module_imports_no_numba():
    path = Path(plain.__file__)
    code = (
        "import importlib.util, sys\n"
        f"spec = importlib.util.spec_from_file_location('plain_raster', {str(path)!r})\n"
        "module = importlib.util.module_from_spec(spec)\n"
        "spec.loader.exec_module(module)\n"
        "print('numba' in sys.modules, hasattr(module, 'rasterize'))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True"]
    assert importlib.util.find_spec("termshade.plain") is not None


def test_to_view_is_the_kernels_bit_for_bit():
    rng = np.random.default_rng(0)
    p = rng.normal(size=(1000, 3)) * 10
    mv = rng.normal(size=(4, 4))
    np.testing.assert_array_equal(plain.to_view(p, mv), kernel.to_view(p, mv))


# ---------------------------------------------------------------- hand-made framebuffers


def test_one_pixel_image():
    k = draw_pixels([(0, 0), (1, 0), (0, 1)], 1, 1)
    assert k[0][0, 0] == -1  # the centre lies on the hypotenuse, a bottom-right edge
    k = draw_pixels([(0, 0), (1, 0), (0, 1), (1, 0), (1, 1), (0, 1)], 1, 1)
    assert k[0][0, 0] == 1 and k[3][0, 0] == 1


def test_seven_by_three_image():
    tris = [(0, 0), (7, 0), (0, 3), (7, 0), (7, 3), (0, 3), (1, 0.5), (6.5, 1.5), (2, 3)]
    k = draw_pixels(tris, 7, 3, depth=np.repeat([5.0, 5.0, 4.0], 3))
    assert (k[0] >= 0).all() and (k[0] == 2).any()


def test_shared_edges_cover_each_pixel_once():
    # a 6 x 6 square of four triangles around its centre and along diagonals through centres
    c = (3.0, 3.0)
    corners = [(0, 0), (6, 0), (6, 6), (0, 6)]
    tris = []
    for a in range(4):
        tris += [c, corners[a], corners[(a + 1) % 4]]
    k = draw_pixels(tris, 6, 6)
    np.testing.assert_array_equal(k[3], 1)


def test_top_left_ties_on_half_pixel_edges():
    # edges through pixel centres in every direction
    tris = [
        (0.5, 0.5),
        (4.5, 0.5),
        (0.5, 4.5),
        (4.5, 0.5),
        (4.5, 4.5),
        (0.5, 4.5),
        (2.5, 0.5),
        (4.5, 2.5),
        (2.5, 4.5),
        (2.5, 0.5),
        (0.5, 2.5),
        (2.5, 4.5),
    ]
    draw_pixels(tris, 6, 6, depth=np.repeat([5, 5, 4, 4], 3))


def test_equal_depth_overlap_keeps_the_first():
    tri = [(0, 0), (8, 0), (0, 8)]
    k = draw_pixels(tri * 3, 8, 8)
    assert set(np.unique(k[0])) == {-1, 0} and k[3].max() == 3


@pytest.mark.parametrize("block", [1 << 15, 1, 2])
def test_degenerate_triangles(block, monkeypatch):
    monkeypatch.setattr(plain, "BLOCK", block)  # blocks of faces, some all invalid
    tris = [
        (1, 1),
        (5, 5),
        (9, 9),  # collinear
        (2, 2),
        (2, 2),
        (6, 1),  # two equal corners
        (3, 3),
        (3, 3),
        (3, 3),  # a point
        (0, 0),
        (8, 0),
        (0, 8),
    ]  # a real one, marked invalid below
    pos = pixel_positions(tris, 10, 10)
    k, p = rasterize_both(pos, np.arange(12).reshape(4, 3), 10, 10, valid=[1, 1, 1, 0])
    assert_same_visibility(k, p)
    assert (k[0] == -1).all()


@pytest.mark.parametrize("cull", [False, True])
def test_culling_by_winding(cull):
    tris = [(0, 0), (0, 6), (6, 0), (6, 6), (0, 6), (6, 0)]  # one of each winding
    k = draw_pixels(tris, 6, 6, cull=cull)
    assert (k[0] >= 0).sum() > 0


def test_far_plane_cuts_fragments():
    tris = [(0, 0), (10, 0), (0, 10), (10, 10), (0, 10), (10, 0)]
    depths = [90.0, 110.0, 95.0, 120.0, 130.0, 125.0]  # the second triangle beyond far
    k = draw_pixels(tris, 10, 10, depth=depths, far=100.0)
    assert (k[0] == 0).any() and (k[0] == -1).any() and not (k[0] == 1).any()


def test_far_plane_at_float32_rounding_boundaries():
    # The kernel compares the float32 depth with the float64 far plane. far = 100.000005
    # rounds up to the float32 just above 100, which is beyond it; corners just beyond
    # far = 100.0000001 skip the triangle although their float32 depth would be 100.
    up = float(np.nextafter(np.float32(100.0), np.float32(200.0)))
    tris = [(0, 0), (4, 0), (0, 4)]
    for far, d in (
        (100.000005, up),
        (100.000005, 100.0),
        (100.0000001, 100.0000002),
        (100.0000001, 100.0),
    ):
        k = draw_pixels(tris, 4, 4, depth=d, far=far)
        assert (k[0] == 0).any() == (d <= far)


def perspective_args(width, height, fov=60.0):
    sy = 1.0 / np.tan(np.radians(fov) / 2)
    return dict(perspective=True, sx=sy * height / width, sy=sy, near=0.5, far=100.0)


@pytest.mark.parametrize("cull", [False, True])
def test_triangles_crossing_the_near_plane(cull):
    # a ground plane under the camera reaching behind it, and a wall cut by the near plane
    pos = [
        (-10, -1, -10),
        (10, -1, -10),
        (0, -1, 10),
        (-3, -2, 1),
        (3, -2, 1),
        (0, 3, -3),
        (-1, 0.5, -0.2),
        (1, 0.6, -0.1),
        (0, -0.5, -3),
        (-2, -2, 3),
        (2, -2, 3),
        (0, 2, 4),
    ]  # entirely behind: nothing
    tri = np.arange(12).reshape(4, 3)
    for order in (tri, tri[:, ::-1]):
        k, p = rasterize_both(pos, order, 48, 32, cull=cull, **perspective_args(48, 32))
        assert_same_visibility(k, p)
    assert (k[0] >= 0).sum() > 300


def test_shared_edge_crossing_the_near_plane_has_no_gap():
    pos = [(-4, -1, -6), (4, -1, -6), (4, -1, 3), (-4, -1, 3)]
    k, p = rasterize_both(pos, [[0, 2, 1], [0, 3, 2]], 40, 30, **perspective_args(40, 30))
    assert_same_visibility(k, p)
    assert k[3].max() == 1 and (k[3] == 1).sum() > 200


@pytest.mark.parametrize("scale", [1e3, 1e7, 1e30])
@pytest.mark.parametrize("perspective", [False, True])
def test_huge_coordinates_are_clipped_at_the_guard_band(scale, perspective):
    pos = np.array(
        [
            (-1, -1, -5),
            (1, -1, -5),
            (0, 1, -5),
            (-scale, -scale, -6),
            (scale, -0.5, -6),
            (0.2, scale, -6),
            (-scale, 0.3, -7),
            (0.1, 0.2, -7),
            (0.4, -scale, -4),
        ],
        float,
    )
    args = perspective_args(33, 21) if perspective else dict(sx=1.0, sy=1.0)
    for cull in (False, True):
        k, p = rasterize_both(pos, np.arange(9).reshape(3, 3), 33, 21, cull=cull, **args)
        assert_same_visibility(k, p)
    assert (k[0] >= 0).any()


@pytest.mark.parametrize("big", [1.7976931348623157e308, 1e308, 5e-324, 2.2250738585072014e-308])
@pytest.mark.parametrize("mode", ["shade", "wire"])
@pytest.mark.parametrize("normalize", [False, True])
@pytest.mark.parametrize("threaded", [False, True])
def test_coordinates_at_the_ends_of_float64(big, mode, normalize, threaded, monkeypatch):
    # not normalised, such coordinates overflow to inf or underflow to 0 on the way to
    # clip space: the twin computes on (IEEE, no FloatingPointError) and agrees with
    # the kernels pixel for pixel; also where the first passes run on two threads
    # (blocks of one vertex), which must take the caller's numpy error settings
    if threaded:
        monkeypatch.setattr(plain, "BLOCK", 1)
        monkeypatch.setattr(plain, "THREADED_FROM", 1)
        monkeypatch.setattr(plain, "cpu_count", lambda: 2)
    pos = [[-big, -big, 0.0], [big, -big, 0.0], [0.0, big, 0.0]]
    scene = make_scene(
        "triangle",
        model={"normalize": normalize, "rotate": [0, 0, 0]},
        camera={"position": [0, 0, 3.5]},
        settings={"mode": mode, "cull": False},
    )
    mesh = Mesh(
        vertices=np.array(pos),
        faces=np.array([[0, 1, 2]]),
        polygon=np.zeros(1, np.int64),
        edges=np.full(1, 7, np.uint8),
    )
    scene = replace(scene, mesh=mesh)
    # (the line modes' spacing estimate takes a norm that underflows to 0, harmlessly)
    with np.errstate(all="raise", under="ignore" if mode == "wire" else "raise"):
        vis = visibility_both(scene, 24, 16, monkeypatch)
    if normalize and big > 1e-300:
        assert (vis.face >= 0).sum() > 20  # the triangle is drawn


def test_near_plane_crossings_bit_for_bit():
    # corners up to 3e7 in front of and behind the camera: many faces cut at the near
    # plane, where the cut's depth is set to ``near`` exactly
    rng = np.random.default_rng(1)
    for _ in range(200):
        d = rng.uniform(-30, 30, 60) * 10 ** rng.uniform(0, 6, 60)
        pos = np.column_stack([rng.uniform(-5, 5, 60), rng.uniform(-3, 3, 60), -d])
        k, p = rasterize_both(pos, np.arange(60).reshape(20, 3), 40, 30, **perspective_args(40, 30))
        np.testing.assert_array_equal(k[0], p[0])
        np.testing.assert_array_equal(k[2], p[2])


def fan_triangles(scene, width, height):
    """How many screen triangles plain.raster cuts out of faces clipped in ``scene``."""
    scene = render_module.framed(scene, width, height, 1.0)  # the camera for the size
    rm = render_module.cached_render_mesh(scene.mesh, scene.model.crease_angle)
    mv = render_module.placement(scene, rm).mv
    p = camera.projection(scene.camera, width, height)
    view = plain.view_space(rm.positions, mv)
    verts = plain.screen_vertices(view, p.perspective, p.sx, p.sy, p.near, width, height)
    _, cut = plain.whole_triangles(verts, rm.triangles, rm.valid, p.far, False)
    fans = plain.clipped_triangles(
        view, rm.triangles, cut, p.perspective, p.sx, p.sy, p.near, False, width, height
    )
    return len(fans.face)


@pytest.mark.parametrize(
    "source, position, near",
    [
        ("sphere", (0.1, 0.2, 0.3), 0.3),
        ("sphere", (0.0, 0.0, 1.2), 0.5),
        ("torus", (0.95, 0.05, 0.1), 0.2),
        ("torus", (0.3, 0.4, 0.2), 0.3),
        ("teapot", (0.2, 0.3, 0.9), 0.5),
        ("cube", (0.3, 0.2, 0.4), 0.2),
    ],
)
def test_camera_in_or_near_a_mesh(source, position, near, monkeypatch):
    # a wide view from inside or just outside: faces cut by the near plane are in view
    scene = make_scene(source, camera={"position": list(position), "near": near, "fov": 100})
    assert fan_triangles(scene, 80, 48) > 0
    for cull in (False, True):
        for mode in ("fill", "wire", "cull"):
            s = replace(scene, settings=replace(scene.settings, cull=cull, mode=mode))
            vis = visibility_both(s, 80, 48, monkeypatch)
            assert cull or mode == "cull" or (vis.face >= 0).sum() > 100  # inside: back faces


@pytest.mark.slow
@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(
    st.integers(1, 12),
    st.integers(1, 12),
    st.integers(1, 6),
    st.booleans(),
    st.booleans(),
    st.data(),
)
def test_random_triangles(width, height, n, perspective, cull, data):
    # corners on a 1/4-pixel grid (many centres on edges) or anywhere, near and far
    grid = data.draw(st.booleans())
    coord = (
        st.integers(-8, 4 * 14).map(lambda v: v / 4)
        if grid
        else st.floats(-30, 45, allow_nan=False)
    )
    pts = data.draw(st.lists(st.tuples(coord, coord), min_size=3 * n, max_size=3 * n))
    depth = data.draw(
        st.lists(
            st.sampled_from([0.05, 0.5, 1.0, 3.0, 5.0, 99.0, 150.0]) | st.floats(0.01, 200),
            min_size=3 * n,
            max_size=3 * n,
        )
    )
    pos = pixel_positions(pts, width, height, depth)
    if perspective:  # the same picture at depth 1, then moved along the rays to its depth
        args = dict(perspective=True, sx=1.0, sy=1.0, near=0.5, far=100.0)
        pos[:, :2] *= np.asarray(depth)[:, None]
    else:
        args = dict(sx=1.0, sy=1.0, near=0.5, far=100.0)
    tri = np.arange(3 * n).reshape(n, 3)
    k, p = rasterize_both(pos, tri, width, height, cull=cull, **args)
    assert_same_visibility(k, p)


# ---------------------------------------------------------------- meshes


SIZES = [(80, 48), (320, 192), (640, 480), (37, 23), (321, 191)]


def scene_cases():
    out = []
    for source in [*BUILTIN_NAMES, "stanford-bunny", "suzanne", "teapot.obj", "linux-mascot-tux"]:
        shared = source not in BUILTIN_NAMES
        marks = (
            [pytest.mark.skipif(not MODELS.is_dir(), reason="no /work/shared/models")]
            if shared
            else []
        )
        for projection in ("perspective", "orthographic"):
            out.append(pytest.param(source, projection, marks=marks, id=f"{source}-{projection}"))
    return out


_SCENES: dict = {}


def scene_for(source, projection):
    if (source, projection) not in _SCENES:
        path = (
            source
            if source in BUILTIN_NAMES
            else str(MODELS / (source if source.endswith(".obj") else source + ".obj"))
        )
        _SCENES[source, projection] = make_scene(path, camera={"projection": projection})
    return _SCENES[source, projection]


@pytest.mark.parametrize("source, projection", scene_cases())
def test_meshes_fill_and_shade(source, projection, monkeypatch):
    scene = scene_for(source, projection)
    for mode in ("fill", "shade"):
        for cull in (False, True):
            s = replace(scene, settings=replace(scene.settings, mode=mode, cull=cull))
            for width, height in SIZES:
                vis = visibility_both(s, width, height, monkeypatch)
                assert (vis.face >= 0).sum() > 0.02 * width * height


@pytest.mark.parametrize("source, projection", scene_cases())
def test_meshes_wire_and_cull(source, projection, monkeypatch):
    scene = scene_for(source, projection)
    for mode in ("wire", "cull"):
        s = replace(scene, settings=replace(scene.settings, mode=mode))
        for width, height in SIZES:
            vis = visibility_both(s, width, height, monkeypatch)
            assert (vis.face >= 0).sum() > min(width, height)


@pytest.mark.parametrize("source", ["teapot", "torus"])
def test_meshes_turned_and_close(source, monkeypatch):
    for k, rotate in enumerate([(30, 40, 0), (-70, 10, 120), (90, 0, 0)]):
        scene = make_scene(
            source, model={"rotate": list(rotate)}, camera={"position": [0.3 * k, 0.5, 1.6 + k]}
        )
        for mode in ("fill", "wire", "cull"):
            s = replace(scene, settings=replace(scene.settings, mode=mode))
            visibility_both(s, 161, 97, monkeypatch)


def test_small_batches_give_the_same_pixels(monkeypatch):
    # triangles and fragments split into many batches: ties and the depth test across them
    monkeypatch.setattr(plain, "BLOCK", 5)
    monkeypatch.setattr(plain, "ROWS_PER_BATCH", 3)
    monkeypatch.setattr(plain, "FRAGMENTS_PER_BATCH", 5)
    draw_pixels([(0, 0), (8, 0), (0, 8)] * 4, 8, 8)
    draw_pixels(
        [(0, 0), (8, 0), (0, 8), (8, 8), (0, 8), (8, 0)] * 2, 8, 8, depth=[5, 5, 5, 4, 6, 5] * 2
    )
    for mode in ("fill", "wire"):
        scene = make_scene("teapot", settings={"mode": mode, "cull": False})
        visibility_both(scene, 57, 31, monkeypatch)


@pytest.mark.parametrize("block", [1 << 15, 97])
@pytest.mark.parametrize("case", ["teapot", "inside", "near"])
def test_same_bits_as_the_kernel(case, block, monkeypatch):
    """Not only within rounding: the same float operations in the same order give the
    kernel's depth and barycentrics bit for bit (also where faces are clipped), whatever
    the blocks of vertices and faces of the first passes."""
    monkeypatch.setattr(plain, "BLOCK", block)
    if case == "near":
        pos = [
            (-10, -1, -10),
            (10, -1, -10),
            (0, -1, 1e17),
            (-1, 0.5, -0.2),
            (1, 0.6, -0.1),
            (0, -0.5, -3),
        ]
        k, p = rasterize_both(pos, [[0, 1, 2], [3, 4, 5]], 48, 32, **perspective_args(48, 32))
        np.testing.assert_array_equal(k[2], p[2])
        np.testing.assert_array_equal(k[1][k[0] >= 0], p[1][k[0] >= 0])
        return
    camera = {"position": [0.2, 0.3, 0.9], "near": 0.05} if case == "inside" else {}
    scene = make_scene("teapot", camera=camera, settings={"cull": False})
    same_bits_both(scene, 123, 77, monkeypatch)


def same_bits_both(scene, width, height, monkeypatch):
    """The kernel's and the twin's visibility of ``scene``: the same faces, depths and
    barycentrics, bit for bit."""
    with backend("numba", monkeypatch):
        a = render_module.visibility(scene, width, height)
    with backend("plain", monkeypatch):
        b = render_module.visibility(scene, width, height)
    np.testing.assert_array_equal(a.face, b.face)
    np.testing.assert_array_equal(a.depth, b.depth)
    np.testing.assert_array_equal(a.bary[a.face >= 0], b.bary[a.face >= 0])


@pytest.mark.parametrize("threads", ["1", "0"])
def test_first_passes_on_two_threads_give_the_same_bits(threads, monkeypatch):
    # blocks of 61 vertices or faces, the halves on two threads (or one): the teapot seen
    # from inside (faces clipped) and from outside, the kernel's depths and barycentrics
    monkeypatch.setattr(plain, "BLOCK", 61)
    monkeypatch.setattr(plain, "cpu_count", lambda: 2)
    monkeypatch.setenv("TERMSHADE_RASTER_THREADS", threads)
    calls = []
    run_all = plain.run_all
    monkeypatch.setattr(plain, "run_all", lambda jobs: calls.append(len(jobs)) or run_all(jobs))
    for cam in ({"position": [0.2, 0.3, 0.9], "near": 0.05}, {}):
        scene = make_scene("teapot", camera=cam, settings={"cull": False})
        same_bits_both(scene, 97, 61, monkeypatch)
    assert (len(calls) > 0) == (threads == "1") and set(calls) <= {2}


# ---------------------------------------------------------------- lines


def draw_edges_both(positions, triangles, edges, width, height, *, front_only=False, **kw):
    args = dict(perspective=False, sx=1.0, sy=1.0, near=0.1, far=100.0) | kw
    out = []
    for module in (kernel, plain):
        face = np.full((height, width), -1, np.int32)
        depth = np.full((height, width), np.inf, np.float32)
        module.draw_edges(
            np.asarray(positions, float),
            np.asarray(triangles, np.int64),
            np.asarray(edges, np.uint8),
            np.eye(4),
            args["perspective"],
            args["sx"],
            args["sy"],
            args["near"],
            args["far"],
            front_only,
            face,
            depth,
        )
        out.append((face, None, depth))
    assert_same_visibility(*out)
    return out[0]


@pytest.mark.parametrize("front_only", [False, True])
def test_edges_of_hand_made_triangles(front_only):
    tris = [
        (0.5, 0.5),
        (6.5, 0.5),
        (0.5, 4.5),
        (7, 5),
        (1, 5),
        (7, 0),
        (3.3, -2),
        (3.3, 9),
        (-4, 2.5),
    ]
    pos = pixel_positions(tris, 8, 6, depth=np.arange(9) + 1.0)
    draw_edges_both(pos, np.arange(9).reshape(3, 3), [7, 5, 2], 8, 6, front_only=front_only)


@pytest.mark.parametrize("front_only", [False, True])
def test_edges_crossing_the_near_plane(front_only):
    pos = [
        (-10, -1, -10),
        (10, -1, -10),
        (0, -1, 10),
        (-1, 0.5, -0.2),
        (1, 0.6, -0.1),
        (0, -0.5, -3),
        (-2, -2, 3),
        (2, -2, 3),
        (0, 2, 4),
    ]
    tri = np.arange(9).reshape(3, 3)
    face, _, _ = draw_edges_both(
        pos,
        np.vstack([tri, tri[:, ::-1]]),
        [7, 7, 7, 7, 3, 5],
        48,
        32,
        front_only=front_only,
        **perspective_args(48, 32),
    )
    assert (face >= 0).sum() > 20


@settings(max_examples=200, deadline=None, derandomize=True, database=None)
@given(
    st.integers(1, 12),
    st.integers(1, 12),
    st.integers(1, 5),
    st.booleans(),
    st.booleans(),
    st.data(),
)
def test_random_edges(width, height, n, perspective, front_only, data):
    coord = st.floats(-20, 30, allow_nan=False)
    pts = data.draw(st.lists(st.tuples(coord, coord), min_size=3 * n, max_size=3 * n))
    depth = np.array(data.draw(st.lists(st.floats(0.05, 150), min_size=3 * n, max_size=3 * n)))
    bits = data.draw(st.lists(st.integers(0, 7), min_size=n, max_size=n))
    pos = pixel_positions(pts, width, height, depth)
    if perspective:
        pos[:, :2] *= depth[:, None]
    draw_edges_both(
        pos,
        np.arange(3 * n).reshape(n, 3),
        bits,
        width,
        height,
        front_only=front_only,
        perspective=perspective,
        near=0.5,
    )


def test_line_pixels_by_hand():
    """(0.5, 0.5) -> (4.5, 2.5): 5 steps, x = 0.5 + 4 k/5, y = 0.5 + 2 k/5; and
    (-2.5, 0.5) -> (3.5, 0.5) clipped at x = 0 (t0 = 5/12): 4 steps of 7/8 pixel from x = 0."""
    s, i, j = plain.line_pixels([0.5, -2.5], [0.5, 0.5], [4.5, 3.5], [2.5, 0.5], 6, 4)
    first = list(zip(i[s == 0].tolist(), j[s == 0].tolist(), strict=True))
    assert first == [(0, 0), (1, 0), (2, 1), (2, 1), (3, 2), (4, 2)]
    assert set(zip(i[s == 1].tolist(), j[s == 1].tolist(), strict=True)) == {
        (0, 0),
        (1, 0),
        (2, 0),
        (3, 0),
    }
    assert np.all(np.diff(s) >= 0)  # in segment order


@pytest.mark.parametrize("kernel_module", ["numba", "plain"])
def test_line_pixels_are_the_pixels_draw_edges_draws(kernel_module):
    """Segments given in view space of an orthographic 8x4 image with sx = 1/4, sy = 1/2
    (screen X = x + 4, Y = 2 - y, exact): draw_edges marks exactly line_pixels' pixels."""
    impl = kernel if kernel_module == "numba" else plain
    rng = np.random.default_rng(11)
    for _ in range(40):
        a, b = rng.uniform(-6, 6, 2), rng.uniform(-4, 4, 2)
        positions = np.array([[a[0] - 4, 2 - a[1], -1.0], [b[0] - 4, 2 - b[1], -1.0]])
        face = np.full((4, 8), -1, np.int32)
        impl.draw_edges(
            positions,
            np.array([[0, 1, 1]]),
            np.array([1], np.uint8),
            np.eye(4),
            False,
            0.25,
            0.5,
            0.1,
            100.0,
            False,
            face,
            np.full((4, 8), np.inf, np.float32),
        )
        _, i, j = plain.line_pixels([a[0]], [a[1]], [b[0]], [b[1]], 8, 4)
        want = np.zeros((4, 8), bool)
        want[j, i] = True
        assert np.array_equal(face >= 0, want), (a, b)
