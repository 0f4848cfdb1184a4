"""Extreme but valid scenes: each renders sensibly or fails with a clear error.

"Sensibly" is checked, not only "no exception": colours are finite, the mask
covers what the geometry says it must (nothing, everything, exactly one
triangle, the same pixels as a unit-size model), and where the lighting
equation gives an exact value for a pixel, the pixel has it.
"""

from __future__ import annotations

import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

import termshade
from termshade.errors import MeshError, SceneError
from termshade.io import builtin_mesh, read_mesh
from termshade.mesh import Material, triangle_mesh
from termshade.pipeline import render
from termshade.scene import Camera, Light, ModelSpec, RenderSettings, Scene

W, H = 48, 32
FIXED = (0.0, 0.0, 3.5)  # these tests pin the camera the numbers are worked out for


def scene_of(
    mesh,
    *,
    normalize=True,
    camera=Camera(position=FIXED),
    lights=None,
    material=None,
    ambient=None,
    **render_settings,
) -> Scene:
    return Scene(
        model=ModelSpec(source="x", normalize=normalize, rotate=(0.0, 0.0, 0.0)),
        camera=camera,
        lights=lights or (Light(orbit=False),),
        material=material or Material(),
        settings=RenderSettings(**render_settings),
        ambient=(0.15, 0.15, 0.15) if ambient is None else ambient,
        mesh=mesh,
    )


def frame_ok(frame, width=W, height=H):
    assert frame.color.shape == (height, width, 3)
    assert np.isfinite(frame.color).all()
    assert np.array_equal(frame.mask, frame.face >= 0)
    assert np.isfinite(frame.depth[frame.mask]).all()
    assert np.isinf(frame.depth[~frame.mask]).all()
    return frame


def sphere():
    return builtin_mesh("sphere")


def scaled(mesh, factor):
    return replace(mesh, vertices=mesh.vertices * factor)


SHADINGS = ["flat", "gouraud", "phong"]

# ------------------------------------------------------------------ camera


@pytest.mark.parametrize("shading", SHADINGS)
def test_camera_inside_the_mesh(shading):
    cam = Camera(position=(0.0, 0.0, 0.2), target=(0.0, 0.0, -1.0))
    # from inside a closed convex mesh every face is a back face
    culled = frame_ok(render(scene_of(sphere(), camera=cam, shading=shading), W, H))
    assert not culled.mask.any()
    # without culling, the inside surrounds the camera: every pixel is covered
    seen = frame_ok(render(scene_of(sphere(), camera=cam, shading=shading, cull=False), W, H))
    assert seen.mask.all()
    assert (seen.depth > 0.1).all() and (seen.depth < 1.3).all()


def test_near_and_far_planes_cut_the_model():
    full = frame_ok(render(scene_of(sphere(), cull=False), W, H))
    # the unit sphere spans eye depths 2.5 .. 4.5
    slab = frame_ok(
        render(
            scene_of(sphere(), camera=Camera(position=FIXED, near=3.2, far=3.6), cull=False), W, H
        )
    )
    assert slab.mask.any() and slab.mask.sum() <= full.mask.sum()
    d = slab.depth[slab.mask]
    assert (d >= 3.2 - 1e-5).all() and (d <= 3.6 + 1e-5).all()
    assert not slab.mask[H // 2, W // 2]  # the centre line meets the sphere at 2.5 and 4.5 only
    # the near plane cuts off the front cap: the hole shows the back inside, further away
    cut = frame_ok(
        render(scene_of(sphere(), camera=Camera(position=FIXED, near=3.2), cull=False), W, H)
    )
    assert np.array_equal(cut.mask, full.mask)
    assert cut.depth[H // 2, W // 2] > 4.4 and full.depth[H // 2, W // 2] < 2.6
    assert (cut.depth[cut.mask] >= 3.2 - 1e-5).all()
    # with culling the hole is empty: only back faces are behind it
    culled = frame_ok(render(scene_of(sphere(), camera=Camera(position=FIXED, near=3.2)), W, H))
    assert not culled.mask[H // 2, W // 2]
    # the far plane keeps only the front cap
    cap = frame_ok(render(scene_of(sphere(), camera=Camera(position=FIXED, far=2.8)), W, H))
    assert cap.mask[H // 2, W // 2] and 0 < cap.mask.sum() < full.mask.sum()
    assert (cap.depth[cap.mask] <= 2.8 + 1e-5).all()
    # a slab in front of the whole model shows nothing
    empty = frame_ok(
        render(scene_of(sphere(), camera=Camera(position=FIXED, near=0.5, far=2.0)), W, H)
    )
    assert not empty.mask.any()


def test_camera_degenerate_is_a_scene_error():
    with pytest.raises(SceneError, match="camera.target: equals camera.position"):
        render(
            scene_of(sphere(), camera=Camera(position=(0.0, 0.0, 0.0), target=(0.0, 0.0, 0.0))),
            W,
            H,
        )
    with pytest.raises(SceneError, match="camera.up: parallel"):
        render(scene_of(sphere(), camera=Camera(up=(0.0, 0.0, 1.0))), W, H)


@pytest.mark.parametrize("fov", [1e-9, 179.0])
def test_extreme_field_of_view(fov):
    frame = frame_ok(render(scene_of(sphere(), camera=Camera(position=FIXED, fov=fov)), W, H))
    if fov == 179.0:
        assert frame.mask.sum() <= 4  # far below a pixel: tan(89.5 deg) = 115
    else:
        assert frame.mask.all()  # the middle of the sphere fills the picture


# ------------------------------------------------------------------ lights


@pytest.mark.parametrize("shading", SHADINGS)
def test_light_inside_the_mesh_gives_ambient_only(shading):
    mat = Material(color=(1.0, 0.5, 0.25), k=0.8, specular_coefficient=0.5, exponent=10.0)
    scene = scene_of(
        sphere(),
        lights=(Light(type="point", position=(0.0, 0.0, 0.0), orbit=False),),
        material=mat,
        shading=shading,
    )
    frame = frame_ok(render(scene, W, H))
    assert frame.mask.sum() > 100
    expected = np.float32(0.15) * np.array([0.8, 0.4, 0.2], np.float32)
    assert np.allclose(frame.color[frame.mask], expected, rtol=1e-6, atol=0)


@pytest.mark.parametrize("shading", SHADINGS)
@pytest.mark.parametrize("where", ["vertex", "centroid", "edge"])
def test_light_exactly_on_the_surface(shading, where):
    cube = builtin_mesh("cube")
    v = cube.vertices
    tri = cube.faces[0]
    point = {
        "vertex": v[tri[0]],
        "centroid": v[tri].mean(axis=0),
        "edge": (v[tri[0]] + v[tri[1]]) / 2,
    }[where]
    light = Light(type="point", position=tuple(float(x) for x in point), orbit=False)
    cam = Camera(
        position=tuple(float(x) for x in 3 * point / np.linalg.norm(point) + [0.3, 0.2, 0])
    )
    frame = frame_ok(
        render(scene_of(cube, normalize=False, camera=cam, lights=(light,), shading=shading), W, H)
    )
    assert frame.mask.any()
    assert (frame.color[frame.mask] >= 0).all()


@pytest.mark.parametrize("specular", ["phong", "blinn"])
def test_light_at_the_eye(specular):
    eye = (0.0, 0.0, 3.5)
    scene = scene_of(
        sphere(),
        lights=(Light(type="point", position=eye, orbit=False),),
        ambient=(0.0, 0.0, 0.0),
        shading="phong",
        specular_model=specular,
        material=Material(color=(1.0, 1.0, 1.0), specular_coefficient=0.5, exponent=20.0),
    )
    frame = frame_ok(render(scene, W, H))
    # a head light: brightest at the centre, lit wherever the viewer sees the surface
    lum = frame.color.sum(axis=2)
    assert (lum[frame.mask] > 0).all()
    assert lum[H // 2, W // 2] >= lum[frame.mask].max() - 1e-3
    # q = v, nearly n: diffuse about 1 and a highlight about 0.5 per channel
    assert 3 * 1.3 < lum[H // 2, W // 2] <= 3 * 1.5 + 1e-5


def _back_facing_triangle():
    # seen from +z it is clockwise: its normal points away from the viewer (-z)
    return triangle_mesh([[-1.0, -1.0, 0.0], [0.0, 1.0, 0.0], [1.0, -1.0, 0.0]], [[0, 1, 2]])


@pytest.mark.parametrize("shading", SHADINGS)
def test_blinn_q_plus_v_zero(shading):
    """Orthographic viewer along +z, light from -z: q = -v exactly, on a back face."""
    mesh = _back_facing_triangle()
    light = Light(type="directional", direction=(0.0, 0.0, 1.0), orbit=False)  # q = (0, 0, -1)
    cam = Camera(projection="orthographic", position=(0.0, 0.0, 5.0), height=3.0)
    mat = Material(color=(1.0, 1.0, 1.0), k=1.0, specular_coefficient=0.9, exponent=1.0)
    scene = scene_of(
        mesh,
        normalize=False,
        camera=cam,
        lights=(light,),
        material=mat,
        ambient=(0.0, 0.0, 0.0),
        shading=shading,
        specular_model="blinn",
        cull=False,
    )
    frame = frame_ok(render(scene, W, H))
    assert frame.mask.sum() > 50
    # q . n = 1, the highlight is 0 (docs/spec/shading.md §1: h undefined where q + v = 0)
    assert np.allclose(frame.color[frame.mask], 1.0, atol=1e-6)


@pytest.mark.parametrize("specular", ["phong", "blinn"])
@pytest.mark.parametrize("exponent", [0.0, 10_000.0])
def test_exponent_extremes(exponent, specular):
    """A face tilted 10 degrees from the viewer, light along the view: exact intensities."""
    a = math.radians(10.0)
    n = np.array([0.0, math.sin(a), math.cos(a)])
    # a triangle in the plane through the origin with normal n
    u = np.array([1.0, 0.0, 0.0])
    w = np.cross(n, u)
    verts = np.array([-u - w, u - w, w * 1.5])
    mesh = triangle_mesh(verts, [[0, 1, 2]])
    cam = Camera(projection="orthographic", position=(0.0, 0.0, 5.0), height=4.0)
    light = Light(type="directional", direction=(0.0, 0.0, -1.0), orbit=False)  # q = v = +z
    mat = Material(color=(1.0, 1.0, 1.0), k=1.0, specular_coefficient=0.5, exponent=exponent)
    scene = scene_of(
        mesh,
        normalize=False,
        camera=cam,
        lights=(light,),
        material=mat,
        ambient=(0.0, 0.0, 0.0),
        shading="phong",
        specular_model=specular,
    )
    frame = frame_ok(render(scene, W, H))
    qn = math.cos(a)
    base = qn  # diffuse
    if exponent == 0.0:
        expected = base + 0.5  # S = max(., 0) ** 0 = 1 on a lit face
    else:
        cosine = math.cos(2 * a) if specular == "phong" else math.cos(a / 1.0 * 1.0)
        expected = base + 0.5 * max(cosine, 0.0) ** exponent  # underflows to 0
    assert frame.mask.sum() > 50
    assert np.allclose(frame.color[frame.mask], expected, atol=1e-5)


# ------------------------------------------------------------ coordinates


def _unit_mask():
    return render(scene_of(sphere()), W, H).mask


@pytest.mark.parametrize("factor", [1e30, 1e-30, 1e150, 1e-150, 1e300, 1e-300])
@pytest.mark.parametrize("shading", SHADINGS)
def test_huge_and_tiny_coordinates_normalized(factor, shading):
    """normalize = true: the picture is the one of the unit-size model."""
    frame = frame_ok(render(scene_of(scaled(sphere(), factor), shading=shading), W, H))
    ref = render(scene_of(sphere(), shading=shading), W, H)
    differ = (frame.mask != ref.mask).sum()
    assert differ <= 2, f"{differ} pixels differ from the unit sphere"
    both = frame.mask & ref.mask
    assert np.allclose(frame.color[both], ref.color[both], atol=2e-3)


@pytest.mark.parametrize("factor", [1e30, 1e-30])
def test_huge_and_tiny_coordinates_not_normalized(factor):
    frame = frame_ok(render(scene_of(scaled(sphere(), factor), normalize=False), W, H))
    # 1e30: the camera is inside (all back faces, and beyond far); 1e-30: far below a pixel
    assert frame.mask.sum() <= 1
    if factor > 1:
        frame = frame_ok(
            render(scene_of(scaled(sphere(), factor), normalize=False, cull=False), W, H)
        )
        assert not frame.mask.any()  # every surface point is far beyond camera.far


def test_huge_coordinates_from_a_file(tmp_path):
    path = tmp_path / "big.obj"
    path.write_text("v -1e300 -1e300 0\nv 1e300 -1e300 0\nv 0 1e300 0\nf 1 2 3\n")
    mesh = read_mesh(path)
    frame = frame_ok(render(scene_of(mesh), W, H))
    assert frame.mask.sum() > 50


# ---------------------------------------------------------- degenerate


@pytest.mark.parametrize("mode", ["shade", "fill", "wire", "cull"])
@pytest.mark.parametrize("normalize", [True, False])
def test_all_degenerate_mesh(mode, normalize):
    verts = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [0, 0, 0]], float)
    mesh = triangle_mesh(verts, [[0, 1, 2], [0, 0, 0], [1, 1, 3], [0, 3, 0]])
    frame = frame_ok(render(scene_of(mesh, normalize=normalize, mode=mode), W, H))
    if mode in ("shade", "fill"):
        assert not frame.mask.any()  # zero-area faces cover nothing


@pytest.mark.parametrize(
    "text",
    [
        "v 0 0 0\nf 1 1 1\n",
        "v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 3\n",
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
    ],
)
@pytest.mark.parametrize("shading", SHADINGS)
def test_single_point_and_single_degenerate_face(tmp_path, text, shading):
    path = tmp_path / "p.obj"
    path.write_text(text)
    mesh = read_mesh(path)
    for normalize in (True, False):
        frame = frame_ok(render(scene_of(mesh, normalize=normalize, shading=shading), W, H))
        assert not frame.mask.any()
        assert np.allclose(frame.color, 0.0)


MILLION_VERTS = [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]]


@pytest.fixture(scope="module")
def million():
    return triangle_mesh(MILLION_VERTS, np.tile([0, 1, 2], (1_000_000, 1)))


def test_one_million_identical_triangles(million):
    # a small image: every triangle is rasterised, so the cost is 10^6 x its pixels
    one = triangle_mesh(MILLION_VERTS, [[0, 1, 2]])
    for shading in ("flat", "phong"):
        frame = frame_ok(render(scene_of(million, shading=shading), 12, 8), 12, 8)
        ref = render(scene_of(one, shading=shading), 12, 8)
        assert np.array_equal(frame.mask, ref.mask) and frame.mask.sum() >= 6
        assert np.array_equal(frame.color, ref.color)


def test_identical_triangles_first_drawn_stays(million):
    frame = render(scene_of(million), 12, 8)
    assert frame.mask.any()
    assert (frame.face[frame.mask] == 0).all()


# ------------------------------------------------------------ image size


@pytest.mark.parametrize("size", [(0, 0), (0, 5), (5, 0)])
def test_zero_size_images(size):
    frame = render(scene_of(sphere()), *size)
    assert frame.color.shape == (size[1], size[0], 3) and frame.mask.shape == (size[1], size[0])


@pytest.mark.parametrize("mode", ["shade", "fill", "wire", "cull"])
def test_one_by_one_image(mode):
    frame = frame_ok(render(scene_of(sphere(), mode=mode), 1, 1), 1, 1)
    if mode in ("shade", "fill"):
        assert frame.mask[0, 0]  # the sphere covers the centre of the picture


def test_negative_image_size_is_a_scene_error():
    with pytest.raises(SceneError, match="must not be negative"):
        render(scene_of(sphere()), -1, 10)


@pytest.mark.parametrize("size", [(100_000, 100_000), (16384, 16384), (10**12, 1)])
def test_huge_images_are_refused_before_allocating(size):
    with pytest.raises(SceneError, match="too large"):
        render(scene_of(sphere()), *size)


def test_cli_huge_text_size_is_one_line_error():
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "termshade",
            "render",
            "cube",
            "--cols",
            "1000000",
            "--rows",
            "1000000",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and out.stderr.startswith("termshade: error: ")
    assert "out of range (1 to 4096)" in out.stderr


def test_scene_file_values_at_their_limits(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(
        '[model]\nsource = "sphere"\nscale = 1e-300\n[camera]\nposition = [0, 0, 3.5]\nnear = 1e-300\n'
        "far = 1e300\nfov = 1e-300\n[material]\nexponent = 1000000\n"
        '[[lights]]\ntype = "point"\nposition = [1e300, 0, 0]\ncolor = [1e30, 1e30, 1e30]\n'
    )
    with np.errstate(over="ignore"):
        frame = frame_ok(render(termshade.load_scene(path), W, H))
    # the sphere is 1e-300 in size but the view is narrower still: at the sphere's
    # distance 3.5 it spans 3.5 tan(0.5e-300 deg) = 3e-302, so the sphere fills it
    assert frame.mask.all()
    path.write_text(
        '[model]\nsource = "sphere"\n[camera]\nposition = [0, 0, 3.5]\nnear = 1e-300\nfar = 1e300\n'
        "[material]\nexponent = 1000000\nspecular_coefficient = 1.0\n"
        '[[lights]]\ntype = "point"\nposition = [0, 0, 5]\ncolor = [1e30, 1e30, 1e30]\n'
    )
    frame = frame_ok(render(termshade.load_scene(path), W, H))
    assert frame.mask.sum() > 100 and frame.color.max() > 1e29


@pytest.mark.parametrize(
    "distance",
    [
        1e150,
        1e300,
    ],
)
def test_far_point_light_acts_as_a_directional_light(distance):
    point = scene_of(
        sphere(),
        lights=(Light(type="point", position=(distance, 0.0, 0.0), orbit=False),),
        specular_model="none",
    )
    parallel = scene_of(
        sphere(),
        lights=(Light(type="directional", direction=(-1.0, 0.0, 0.0), orbit=False),),
        specular_model="none",
    )
    a, b = frame_ok(render(point, W, H)), render(parallel, W, H)
    assert np.array_equal(a.mask, b.mask)
    assert np.allclose(a.color, b.color, atol=1e-5)


def test_mesh_error_for_file_is_clear(tmp_path):
    path = tmp_path / "x.ply"
    path.write_text(
        "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\n"
        "property float y\nproperty float z\nend_header\n0 0 0\n"
    )
    with pytest.raises(MeshError, match="claims 1000000000"):
        read_mesh(path)


def test_wire_with_huge_coordinates_not_normalized():
    mode = "wire"
    x0, x1 = np.frombuffer(b"Z\xc6\x8a\xd8\xf0\xb4\xffX", "<f4")  # the STL's float32 values
    mesh = triangle_mesh([[x0, 0.0, 0.0], [x1, 0.0, 0.0], [0.0, 0.0, 0.0]], [[0, 1, 2]])
    scene = Scene(
        model=ModelSpec(source="x", normalize=False),
        lights=(Light(orbit=False),),
        settings=RenderSettings(mode=mode, cull=False),
        mesh=mesh,
    )
    frame_ok(render(scene, 24, 12, pixel_aspect=2.0), 24, 12)


@pytest.mark.parametrize("big", [1.7976931348623157e308, 1e308, 5e-324, 2.2250738585072014e-308])
@pytest.mark.parametrize("normalize", [True, False])
def test_coordinates_at_the_ends_of_float64(big, normalize):
    mesh = triangle_mesh([[-big, -big, 0.0], [big, -big, 0.0], [0.0, big, 0.0]], [[0, 1, 2]])
    with np.errstate(all="raise"):  # no overflow to inf or NaN anywhere on the way
        frame = frame_ok(render(scene_of(mesh, normalize=normalize), W, H))
    if normalize and big > 1e-300:
        assert frame.mask.sum() > 50
