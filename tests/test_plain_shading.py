"""The numpy twin of the shading kernel (termshade.plain.shading) against the kernel."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import termshade
from termshade.lighting import (
    LIGHT_DIRECTIONAL,
    LIGHT_NONE,
    LIGHT_POINT,
    SPEC_BLINN,
    SPEC_PHONG,
    Switches,
    Viewer,
)
from termshade.output.present import rgba8 as to_rgba8
from termshade.pipeline import material_tables, object_lights, visibility
from termshade.plain import geometry as plain_geometry
from termshade.plain import shading as plain
from termshade.scene import Light
from termshade.shading import FLAT, GOURAUD, PHONG, SHADING_CODES, UNLIT, MaterialTables, ShadedMesh
from termshade.shading import shade as kernel_shade

MODELS = Path("/work/shared/models")
BUILTINS = ["cube", "prism", "sphere", "torus", "teapot", "triangle"]
SHARED = ["stanford-bunny.obj", "suzanne.obj", "teapot.obj", "linux-mascot-tux.obj"]

POINT = Light(type="point", position=(3.0, 3.0, 4.0), color=(1.0, 0.9, 0.8))
DIRECTIONAL = Light(
    type="directional", direction=(-1.0, -0.5, -1.0), color=(0.4, 0.6, 1.0), orbit=False
)
BEHIND = Light(type="point", position=(-2.0, 1.0, -3.0), color=(0.5, 0.5, 0.3), orbit=False)
LIGHTS = {
    "point": (POINT,),
    "directional": (DIRECTIONAL,),
    "three": (POINT, DIRECTIONAL, BEHIND),
    "none": (),
}


def shade_args(scene, width, height, time=0.0):
    """The arguments render() passes to the kernel, for ``scene`` rasterised by numba."""
    vis = visibility(scene, width, height)
    rm, rs = vis.rm, scene.settings
    model = SHADING_CODES[rs.shading] if rs.mode == "shade" else UNLIT
    lights = object_lights(scene, vis.place, time)
    materials = MaterialTables(*material_tables(scene.material, rm.materials))
    return (
        vis.face,
        vis.bary,
        model,
        ShadedMesh.of(rm),
        materials,
        lights.table,
        lights.viewer,
        lights.switches,
        np.asarray(rs.background, np.float64),
    )


def both(scene, width=96, height=64, time=0.0):
    """Colour buffers (H, W, 3) of the kernel and of the twin, and the face buffer."""
    args = shade_args(scene, width, height, time)
    expected = np.full((height, width, 3), np.nan, np.float32)
    got = np.full((height, width, 3), np.nan, np.float32)
    kernel_shade(*args, expected)
    assert plain.shade(*args, got) is None  # in place, like the kernel
    return expected, got, args[0]


def assert_same_picture(expected, got, face, min_covered=50):
    assert (face >= 0).sum() >= min_covered  # the scene shows something
    assert not np.isnan(got).any()
    np.testing.assert_allclose(got, expected, rtol=1e-5, atol=1e-5)
    # the GL-reference tolerance in 8 bits: off by more than 2 on at most 0.2 % of pixels
    off = np.abs(to_rgba8(got, face >= 0).astype(int) - to_rgba8(expected, face >= 0)) > 2
    assert off.any(axis=2).mean() <= 0.002


def variant(
    scene,
    *,
    shading="phong",
    mode="shade",
    specular="phong",
    lights="point",
    orthographic=False,
    **render,
):
    out = replace(
        scene,
        settings=replace(
            scene.settings,
            mode=mode,
            shading=shading,
            specular_model=specular,
            background=(0.1, 0.2, 0.3),
            **render,
        ),
        lights=LIGHTS[lights],
    )
    if orthographic:
        out = replace(out, camera=replace(out.camera, projection="orthographic"))
    return out


@pytest.fixture(scope="module", params=BUILTINS)
def builtin(request):
    return termshade.make_scene(request.param)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("specular", ["phong", "blinn", "none"])
def test_builtins_every_model_and_specular(builtin, shading, specular):
    for lights in ("point", "directional", "three"):
        for orthographic in (False, True):
            scene = variant(
                builtin,
                shading=shading,
                specular=specular,
                lights=lights,
                orthographic=orthographic,
            )
            assert_same_picture(*both(scene, time=1.7))


@pytest.mark.parametrize("mode", ["fill", "wire", "cull"])
def test_unlit_modes(builtin, mode):
    assert_same_picture(*both(variant(builtin, mode=mode)), min_covered=10)


@pytest.mark.parametrize(
    "terms", [(a, d, s) for a in (True, False) for d in (True, False) for s in (True, False)]
)
@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_terms_switched_on_and_off(terms, shading):
    ambient_on, diffuse_on, specular_on = terms
    scene = variant(
        termshade.make_scene("teapot"),
        shading=shading,
        ambient_on=ambient_on,
        diffuse_on=diffuse_on,
        specular_on=specular_on,
        lights="three",
    )
    expected, got, face = both(scene)
    assert_same_picture(expected, got, face)
    if not (ambient_on or diffuse_on or specular_on):
        assert (got[face >= 0] == 0).all()


@pytest.mark.parametrize("exponent", [0.0, 1.0, 20.0, 20.5, 200.0, 5000.0])
@pytest.mark.parametrize("specular", ["phong", "blinn"])
def test_exponents_whole_fractional_and_beyond_squaring(exponent, specular):
    sc = termshade.make_scene("sphere")
    scene = replace(
        variant(sc, specular=specular), material=replace(sc.material, exponent=exponent)
    )
    assert_same_picture(*both(scene))


@pytest.mark.parametrize("time", [0.0, 1.0, 2.5, 4.0, 6.3])
def test_orbiting_light_over_time(time):
    scene = termshade.make_scene("torus")
    assert_same_picture(*both(scene, time=time))


@pytest.mark.parametrize("crease", [0.0, 30.0, 180.0])
@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_crease_angles(crease, shading):
    sc = termshade.make_scene("teapot")
    scene = replace(variant(sc, shading=shading), model=replace(sc.model, crease_angle=crease))
    assert_same_picture(*both(scene))


def test_no_lights_is_ambient_only():
    scene = variant(termshade.make_scene("cube"), lights="none")
    expected, got, face = both(scene)
    assert_same_picture(expected, got, face)
    rho = np.asarray(scene.material.color) * scene.material.k
    np.testing.assert_allclose(
        got[face >= 0], np.tile(np.asarray(scene.ambient) * rho, ((face >= 0).sum(), 1)), rtol=1e-6
    )


def test_culling_off_shows_back_faces_lit_as_they_are():
    sc = termshade.make_scene("teapot")
    scene = replace(variant(sc, cull=False), model=replace(sc.model, scale=3.0))  # cut open
    assert_same_picture(*both(scene, 128, 96))


@pytest.mark.parametrize("name", SHARED)
@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_shared_models(name, shading):
    path = MODELS / name
    if not path.exists():
        pytest.skip(f"{path} missing")
    sc = termshade.make_scene(str(path))
    for specular, lights in (("phong", "point"), ("blinn", "three")):
        assert_same_picture(
            *both(variant(sc, shading=shading, specular=specular, lights=lights), 128, 96)
        )


def test_several_materials_of_the_tux():
    path = MODELS / "linux-mascot-tux.obj"
    if not path.exists():
        pytest.skip(f"{path} missing")
    sc = termshade.make_scene(str(path))
    assert len(sc.mesh.materials) >= 2
    for shading in ("flat", "gouraud", "phong", "fill"):
        scene = variant(
            sc,
            shading=shading if shading != "fill" else "flat",
            mode="fill" if shading == "fill" else "shade",
        )
        expected, got, face = both(scene, 160, 120)
        assert_same_picture(expected, got, face)
        shown = np.unique(sc.mesh.face_material[face[face >= 0]])
        assert len(shown) >= 2  # the frame shows more than one material


def test_gouraud_vertex_shared_by_two_materials_gets_each_face_its_own():
    # two triangles share an edge; each has its own material (red, blue; no white highlight)
    from termshade.mesh import Material, Mesh

    v = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0], [0, -3, 0]], float)
    mesh = Mesh(
        vertices=v,
        faces=np.array([[0, 1, 2], [1, 0, 3]]),
        polygon=np.arange(2),
        edges=np.full(2, 7, np.uint8),
        face_material=np.array([0, 1], np.int32),
        materials=(
            Material(color=(1.0, 0.0, 0.0), specular_coefficient=0.0),
            Material(color=(0.0, 0.0, 1.0), specular_coefficient=0.0),
        ),
    )
    sc = termshade.make_scene("triangle")
    scene = replace(
        variant(sc, shading="gouraud"), mesh=mesh, model=replace(sc.model, rotate=(0.0, 0.0, 0.0))
    )
    expected, got, face = both(scene, 64, 64)
    assert_same_picture(expected, got, face)
    assert (got[face == 0][:, 2] == 0).all() and (got[face == 1][:, 0] == 0).all()


# --- the worked example, by hand and without the kernels -----------------------------------

WORKED_LIGHT = np.array([[LIGHT_DIRECTIONAL, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]])  # q = (0, 0, 1)


def worked_example_buffers(model):
    """The spec's worked example (section 3), prepared and shaded by the twins alone,
    on a hand-made 4 x 3 visibility buffer: 8 pixels on the triangle, 4 background."""
    mesh = termshade.make_scene("triangle").mesh
    rm = plain_geometry.build_render_mesh(mesh)
    face = np.array([[0, 0, 0, -1], [0, 0, 0, -1], [0, 0, -1, -1]], np.int32)
    bary = np.random.default_rng(1).dirichlet([1, 1, 1], size=(3, 4)).astype(np.float32)
    one = np.ones((1, 3))
    color = np.full((3, 4, 3), np.nan, np.float32)
    plain.shade(
        face,
        bary,
        model,
        ShadedMesh.of(rm),
        MaterialTables(one, np.zeros(1), np.ones(1), one),
        WORKED_LIGHT,
        Viewer(False, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
        Switches((0.0, 0.0, 0.0), True, SPEC_PHONG),
        np.zeros(3),
        color,
    )
    return face, color


@pytest.mark.parametrize("model", [FLAT, GOURAUD, PHONG])
def test_worked_example_is_0_7071_and_180_in_8_bits(model):
    # n' = (P3 - P2) x (P1 - P2) = (2, 0, 0) x (1, 2, 2) = (0, -4, 4); q = (0, 0, 1)
    # cos(theta) = q . n' / |n'| = 4 / sqrt(32) = 1 / sqrt(2); I_a = 0, I_Q = 1, kc = 1,
    # rho_s = 0: I = 0.7071 in every covered pixel, 255 * 0.7071 = 180.3 -> 180
    face, color = worked_example_buffers(model)
    covered = face >= 0
    np.testing.assert_allclose(color[covered], 4 / math.sqrt(32), rtol=1e-7)
    assert (to_rgba8(color, covered)[covered][:, :3] == 180).all()
    assert (color[~covered] == 0).all()


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_worked_example_through_the_numba_rasteriser(shading):
    scene = termshade.make_scene(
        "triangle",
        ambient=0.0,
        model={"normalize": False, "rotate": [0, 0, 0]},
        lights=[{"type": "directional", "direction": [0, 0, -1], "orbit": False}],
        material={"color": 1.0, "k": 1.0, "specular_coefficient": 0.0},
        settings={"shading": shading},
    )
    expected, got, face = both(scene, 96, 72)
    assert_same_picture(expected, got, face, min_covered=300)
    assert (to_rgba8(got, face >= 0)[face >= 0][:, :3] == 180).all()


# --- the pieces ---------------------------------------------------------------------------


def test_power_is_repeated_squaring_with_0_to_the_0_equal_1():
    x = np.array([0.0, 0.5, 0.9, 1.0, 0.3])
    assert (plain.power(np.zeros(3), 0.0) == 1.0).all()
    assert (plain.power(np.zeros(3), 0.5) == 0.0).all()
    for f in (1.0, 2.0, 7.0, 20.0, 4096.0, 20.5, 4097.0):
        np.testing.assert_allclose(plain.power(x, f), x**f, rtol=1e-13)
    # an exponent per sample: the same as one at a time
    fs = np.array([0.0, 3.0, 20.5, 7.0, 4097.0])
    want = np.array([plain.power(x[i : i + 1], fs[i])[0] for i in range(len(x))])
    np.testing.assert_array_equal(plain.power(x, fs), want)


def test_unit_vectors_without_over_or_underflow():
    a = np.array(
        [[3.0, 1e-200, 1e200, 0.0, np.inf], [4.0, 0.0, 1e200, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0, 1.0]]
    )
    u = plain.unit(a)
    np.testing.assert_allclose(u[:, 0], [0.6, 0.8, 0.0])
    np.testing.assert_allclose(u[:, 1], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(u[:, 2], [math.sqrt(0.5), math.sqrt(0.5), 0.0])
    assert (u[:, 3] == 0).all() and (u[:, 4] == 0).all()


def illuminate_one(p, n, lights, specular=SPEC_PHONG, perspective=True):
    return plain.illuminate(
        np.reshape(p, (3, 1)).astype(float),
        np.reshape(n, (3, 1)),
        np.array([[0.5], [0.5], [0.5]]),
        0.5,
        10.0,
        np.asarray(lights, float),
        Viewer(perspective, (0.0, 0.0, 5.0), (0.0, 0.0, 1.0)),
        Switches((0.1, 0.2, 0.3), True, specular),
    )[:, 0]


def test_a_point_light_at_the_surface_point_adds_nothing():
    at_p = [[LIGHT_POINT, 1.0, 2.0, 0.0, 1.0, 1.0, 1.0]]
    np.testing.assert_array_equal(
        illuminate_one([1.0, 2.0, 0.0], [0, 0, 1.0], at_p), [0.05, 0.1, 0.15]
    )


def test_a_face_turned_away_from_the_light_gets_ambient_only():
    behind = [[LIGHT_DIRECTIONAL, 0.0, 0.0, -1.0, 1.0, 1.0, 1.0]]
    for specular in (SPEC_PHONG, SPEC_BLINN):
        np.testing.assert_array_equal(
            illuminate_one([0, 0, 0], [0, 0, 1.0], behind, specular), [0.05, 0.1, 0.15]
        )


def test_the_placeholder_light_row_adds_nothing():
    none = [[LIGHT_NONE, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]]
    np.testing.assert_array_equal(illuminate_one([0, 0, 0], [0, 0, 1.0], none), [0.05, 0.1, 0.15])


def test_illuminate_by_hand_phong_and_blinn():
    # light straight above the normal, viewer 45 degrees off: q = n = z, v = (0, s, s)
    light = [[LIGHT_DIRECTIONAL, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]]
    s = math.sqrt(0.5)
    p = [0.0, -5.0, 0.0]  # v = unit(eye - p) = (0, 5, 5) / |.|
    # Phong: r = 2 (q.n) n - q = z, r.v = s; Blinn: h = (q + v)/|q + v|, n.h = cos 22.5
    diffuse = 0.5
    phong = 0.5 * s**10
    blinn = 0.5 * math.cos(math.pi / 8) ** 10
    ambient = np.array([0.05, 0.1, 0.15])
    np.testing.assert_allclose(
        illuminate_one(p, [0, 0, 1.0], light, SPEC_PHONG), ambient + diffuse + phong, rtol=1e-12
    )
    np.testing.assert_allclose(
        illuminate_one(p, [0, 0, 1.0], light, SPEC_BLINN), ambient + diffuse + blinn, rtol=1e-12
    )


@pytest.mark.parametrize("n_keys", [10, 10**7])  # dense marks, or sorting
def test_distinct(n_keys):
    keys = np.array([7, 3, 7, 9, 3, 0])
    values, index = plain.distinct(keys, n_keys)
    np.testing.assert_array_equal(values, [0, 3, 7, 9])
    np.testing.assert_array_equal(values[index], keys)


def test_non_contiguous_output_buffer():
    args = shade_args(termshade.make_scene("teapot"), 48, 32)
    expected = np.empty((32, 48, 3), np.float32)
    kernel_shade(*args, expected)
    big = np.full((32, 48, 6), np.nan, np.float32)
    plain.shade(*args, big[:, :, ::2])
    np.testing.assert_array_equal(big[:, :, ::2], expected)


def test_empty_frame():
    args = shade_args(termshade.make_scene("teapot"), 0, 0)
    color = np.empty((0, 0, 3), np.float32)
    plain.shade(*args, color)
