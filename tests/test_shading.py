"""Shading models (docs/spec/shading.md §7) and the worked example (docs/spec/shading.md §3)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import termshade
from conftest import pixels_to_world
from termshade.mesh import Material, triangle_mesh
from termshade.output.present import rgba8 as to_rgba8
from termshade.scene import Camera, Light

WORKED_LIGHT = [{"type": "directional", "direction": [0, 0, -1], "orbit": False}]


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("normalize", [False, True])
def test_worked_example_is_180_in_every_covered_pixel(shading, normalize):
    scene = termshade.make_scene(
        "triangle",
        ambient=0.0,
        lights=WORKED_LIGHT,
        model={"normalize": normalize, "rotate": [0, 0, 0]},
        material={"color": 1.0, "k": 1.0, "specular_coefficient": 0.0},
        settings={"shading": shading},
    )
    frame = termshade.render(scene, 96, 72)
    assert frame.mask.sum() > 300
    np.testing.assert_allclose(frame.color[frame.mask], 1 / math.sqrt(2), rtol=1e-6)
    rgba = to_rgba8(frame.color, frame.mask)
    assert (rgba[frame.mask][:, :3] == 180).all()
    assert (rgba[~frame.mask] == 0).all()


def test_worked_example_through_the_png_file(tmp_path):
    from PIL import Image

    scene = termshade.make_scene(
        "triangle",
        ambient=0.0,
        lights=WORKED_LIGHT,
        model={"normalize": False, "rotate": [0, 0, 0]},
        material={"color": 1.0, "specular_coefficient": 0.0},
    )
    path = tmp_path / "tri.png"
    termshade.save(termshade.render(scene, 64, 48), path)
    img = np.asarray(Image.open(path))
    assert img.shape == (48, 64, 4)
    covered = img[..., 3] == 255
    assert covered.sum() > 300 and (img[covered][:, :3] == 180).all()


def icosahedron(face_to_front: int = 0):
    """A unit icosahedron with radial normals, rotated so one face centre looks along +z."""
    t = (1 + 5**0.5) / 2
    v = np.array(
        [
            [-1, t, 0],
            [1, t, 0],
            [-1, -t, 0],
            [1, -t, 0],
            [0, -1, t],
            [0, 1, t],
            [0, -1, -t],
            [0, 1, -t],
            [t, 0, -1],
            [t, 0, 1],
            [-t, 0, -1],
            [-t, 0, 1],
        ],
        float,
    )
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    f = np.array(
        [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ]
    )
    c = v[f[face_to_front]].mean(axis=0)
    c /= np.linalg.norm(c)
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(c, z)
    s, cos = np.linalg.norm(axis), c @ z
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]]) / s
    rot = np.eye(3) + s * k + (1 - cos) * k @ k  # Rodrigues: c -> z
    v = v @ rot.T
    return triangle_mesh(v, f, normals=v, face_normals=f)


def low_poly_scene(shading):
    scene = termshade.make_scene(
        "triangle",
        ambient=0.0,
        lights=[{"type": "directional", "direction": [0, 0, -1], "orbit": False}],
        model={"normalize": False, "rotate": [0, 0, 0]},
        material={"color": 1.0, "k": 0.5, "specular_coefficient": 0.8, "exponent": 50.0},
        camera={"projection": "orthographic", "height": 2.4, "position": [0, 0, 5]},
        settings={"shading": shading},
    )
    return replace(scene, mesh=icosahedron())


def test_phong_shows_a_highlight_inside_a_face_that_gouraud_misses():
    # 121 pixels: the centre of pixel 60 is the image centre, where the face centre is
    phong = termshade.render(low_poly_scene("phong"), 121, 121)
    gouraud = termshade.render(low_poly_scene("gouraud"), 121, 121)
    front = phong.face[60, 60]
    assert front == 0 and gouraud.face[60, 60] == 0
    inside = phong.face == front
    # Phong: the mirror direction hits the face centre, I = 0.5 + 0.8 there
    assert phong.color[60, 60, 0] == pytest.approx(1.3, abs=1e-4)
    assert phong.color[inside].max() == pytest.approx(1.3, abs=1e-4)
    # Gouraud: the vertices see no highlight (r.v = cos 2*37.4 deg, ^50 ~ 0), so neither
    # does any pixel between them: at most the diffuse 0.5 * n.q of the vertices
    vertex_diffuse = 0.5 * icosahedron().normals[[0, 11, 5], 2].max()
    assert gouraud.color[inside].max() <= vertex_diffuse + 1e-4
    assert gouraud.color[inside].max() < 0.5


def test_flat_shading_gives_one_colour_per_face():
    frame = termshade.render(low_poly_scene("flat"), 120, 120)
    faces = np.unique(frame.face[frame.mask])
    assert len(faces) >= 5
    for f in faces:
        colours = frame.color[frame.face == f]
        assert (colours == colours[0]).all()
    # neighbouring faces differ (that is where Mach bands appear)
    assert len({tuple(frame.color[frame.face == f][0]) for f in faces}) >= 3


def test_flat_evaluates_at_the_centroid_with_the_face_normal():
    # point light close to a single square face: the centroid decides the colour
    verts = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    mesh = triangle_mesh(verts, [[0, 1, 2], [0, 2, 3]])
    scene = termshade.make_scene(
        "triangle",
        ambient=0.0,
        lights=[{"type": "point", "position": [1, 0, 1], "orbit": False}],
        model={"normalize": False, "rotate": [0, 0, 0]},
        material={"color": 1.0, "specular_coefficient": 0.0},
        settings={"shading": "flat"},
    )
    frame = termshade.render(replace(scene, mesh=mesh), 40, 40)
    tri_centroids = [verts[[0, 1, 2]].mean(0), verts[[0, 2, 3]].mean(0)]
    for f, c in enumerate(tri_centroids):
        q = np.array([1.0, 0.0, 1.0]) - c
        expected = q[2] / np.linalg.norm(q)
        np.testing.assert_allclose(frame.color[frame.face == f], expected, rtol=1e-6)


def test_gouraud_interpolates_unclamped_vertex_colours():
    # two vertices lit above 1.0: interpolated values stay above 1 and are not clamped
    scene = low_poly_scene("gouraud")
    scene = replace(
        scene,
        lights=(
            Light(type="directional", direction=(0, 0, -1), orbit=False, color=(3.0, 3.0, 3.0)),
        ),
    )
    frame = termshade.render(scene, 60, 60)
    assert frame.color.max() > 1.0


def test_phong_normal_is_renormalised():
    # on a sphere with radial normals Phong's diffuse equals n.q of the true sphere closely
    scene = replace(
        low_poly_scene("phong"), material=Material(color=(1, 1, 1), specular_coefficient=0.0)
    )
    scene = replace(
        scene,
        mesh=termshade.make_scene("sphere").mesh,
        camera=Camera(projection="orthographic", height=2.2, position=(0, 0, 5)),
    )
    frame = termshade.render(scene, 81, 81)
    # centre pixel: normal (0, 0, 1) on any tessellation after renormalising
    assert frame.color[40, 40, 0] == pytest.approx(1.0, abs=0.02)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_lights_add_up_and_no_light_leaves_the_ambient_term(shading):
    # I(A and B) = I(A) + I(B) - I(no light): the kernels sum the lights in their own loops
    a = Light(type="point", position=(2.0, 1.0, 3.0), orbit=False, color=(1.0, 0.5, 0.25))
    b = Light(type="directional", direction=(1.0, -1.0, -1.0), orbit=False, color=(0.2, 0.4, 1.0))
    scene = termshade.make_scene(
        "sphere",
        ambient=0.3,
        settings={"shading": shading},
        material={"color": [0.9, 0.6, 0.3], "k": 0.8, "specular_coefficient": 0.5},
    )
    frames = {
        name: termshade.render(replace(scene, lights=lights), 64, 64)
        for name, lights in (("ab", (a, b)), ("a", (a,)), ("b", (b,)), ("none", ()))
    }
    mask = frames["none"].mask
    np.testing.assert_allclose(
        frames["ab"].color[mask],
        (frames["a"].color + frames["b"].color - frames["none"].color)[mask],
        atol=1e-6,
    )
    np.testing.assert_allclose(
        frames["none"].color[mask],
        np.broadcast_to([0.3 * 0.8 * 0.9, 0.3 * 0.8 * 0.6, 0.3 * 0.8 * 0.3], (mask.sum(), 3)),
        rtol=1e-6,
    )
    assert (frames["ab"].color[mask] > frames["a"].color[mask] + 1e-3).any()


def test_gouraud_lights_a_shared_vertex_with_each_face_s_own_material(make_pixel_scene):
    # two triangles share an edge; red and blue faces under light along the view:
    # every pixel has exactly its own face's colour, also next to the shared vertices
    verts = pixels_to_world([(1, 1), (9, 1), (9, 9), (1, 9)], 10, 10)
    scene = make_pixel_scene(verts, [[0, 2, 1], [0, 3, 2]], 10, 10, shading="gouraud")
    scene = replace(scene, settings=replace(scene.settings, mode="shade"))
    mesh = replace(
        scene.mesh,
        materials=(
            Material(color=(1.0, 0.0, 0.0), specular_coefficient=0.0),
            Material(color=(0.0, 0.0, 1.0), specular_coefficient=0.0),
        ),
        face_material=np.array([0, 1], np.int32),
    )
    frame = termshade.render(replace(scene, mesh=mesh))
    for f, rgb in ((0, (1.0, 0.0, 0.0)), (1, (0.0, 0.0, 1.0))):
        assert (frame.face == f).sum() > 20
        np.testing.assert_allclose(
            frame.color[frame.face == f],
            np.broadcast_to(rgb, ((frame.face == f).sum(), 3)),
            atol=1e-6,
        )
