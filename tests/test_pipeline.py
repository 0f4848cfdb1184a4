"""What a frame tells about its render: the visibility buffer (face, barycentrics) and
the setup (matrices, camera, lights, prepared mesh), on tiny framebuffers."""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction as Fr

import numpy as np
import pytest

import termshade
from conftest import pixel_scene, pixels_to_world
from termshade import kernels, pipeline
from termshade.scene import Camera

KERNELS = ["numba", "plain"]


def corners(frame, face: int) -> np.ndarray:
    """World positions (3, 3) of the corners of ``face`` in the order of ``frame.bary``."""
    su = frame.setup
    return su.world_positions[su.mesh.triangles[face]]


def weights_by_vertex(frame, x: int, y: int, vertices) -> list[float]:
    """``frame.bary`` at pixel (x, y), reordered to the order of ``vertices`` (world)."""
    face = int(frame.face[y, x])
    assert face >= 0, (x, y)
    at = corners(frame, face)
    out = []
    for v in np.asarray(vertices, np.float64):
        (k,) = np.flatnonzero(np.all(np.isclose(at, v), axis=1))
        out.append(float(frame.bary[y, x, k]))
    return out


@pytest.mark.parametrize("choice", KERNELS)
def test_orthographic_barycentrics_by_hand(choice):
    """Corners at pixels A (0, 0), B (8, 0), C (0, 8): at the centre (X, Y) of a pixel
    b_B = X / 8, b_C = Y / 8, b_A = 1 - b_B - b_C (affine: the camera is orthographic)."""
    w = h = 8
    verts = pixels_to_world([(0, 0), (8, 0), (0, 8)], w, h)
    scene = pixel_scene(verts, [(0, 2, 1)], w, h)  # counter-clockwise on screen: front
    with kernels.forced(choice):
        frame = termshade.render(scene, w, h)
    assert frame.bary.shape == (h, w, 3) and frame.bary.dtype == np.float32
    assert frame.face.dtype == np.int32 and frame.face[7, 7] == -1
    # pixel (1, 2): centre (1.5, 2.5) -> b = (1/2, 3/16, 5/16), exact in float32
    assert weights_by_vertex(frame, 1, 2, verts) == [0.5, 0.1875, 0.3125]
    for j in range(h):
        for i in range(w):
            if i + j <= 6:  # centre strictly inside (on the diagonal: the top-left rule)
                bx, cx = Fr(2 * i + 1, 16), Fr(2 * j + 1, 16)
                want = [float(1 - bx - cx), float(bx), float(cx)]
                assert frame.face[j, i] == 0
                assert weights_by_vertex(frame, i, j, verts) == want, (i, j)
            elif i + j >= 8:
                assert frame.face[j, i] == -1


def perspective_scene():
    """Eye at the origin looking down -z, 90 degrees on a 4x4 image (sx = sy = 1):
    A (-1, -1, -1), B (2, -2, -2), C (-3, 3, -3) project to the pixels (0, 4), (4, 4),
    (0, 0) at eye depths 1, 2, 3."""
    verts = [(-1.0, -1.0, -1.0), (2.0, -2.0, -2.0), (-3.0, 3.0, -3.0)]
    scene = pixel_scene(verts, [(0, 1, 2)], 4, 4)
    cam = Camera(
        projection="perspective",
        position=(0.0, 0.0, 0.0),
        target=(0.0, 0.0, -1.0),
        fov=90.0,
        near=0.1,
        far=100.0,
    )
    return replace(scene, camera=cam), verts


@pytest.mark.parametrize("choice", KERNELS)
def test_perspective_correct_barycentrics_by_hand(choice):
    """Screen weights l = (1 - X/4 - (4-Y)/4, X/4, (4-Y)/4) divided by the depths 1, 2, 3
    and renormalised: pixel (0, 3) gives (36, 3, 2) / 41, pixel (1, 2) (4, 3, 2) / 9 at
    depth 16/9."""
    scene, verts = perspective_scene()
    with kernels.forced(choice):
        frame = termshade.render(scene, 4, 4)
    assert np.allclose(
        weights_by_vertex(frame, 0, 3, verts), [36 / 41, 3 / 41, 2 / 41], rtol=0, atol=1e-7
    )
    assert np.allclose(
        weights_by_vertex(frame, 1, 2, verts), [4 / 9, 3 / 9, 2 / 9], rtol=0, atol=1e-7
    )
    assert frame.depth[2, 1] == pytest.approx(16 / 9, abs=1e-6)


def test_the_setup_matrices_and_projection():
    scene, verts = perspective_scene()
    frame = termshade.render(scene, 4, 4, time=0.25, pixel_aspect=1.0)
    su = frame.setup
    assert (su.width, su.height, su.pixel_aspect, su.time) == (4, 4, 1.0, 0.25)
    for m in (su.model, su.view, su.model_view):
        assert m.shape == (4, 4) and m.dtype == np.float64 and not m.flags.writeable
    assert np.array_equal(su.model, np.eye(4)) and np.array_equal(su.view, np.eye(4))
    assert np.allclose(su.model_view, su.view @ su.model)
    assert su.projection.perspective and su.projection.sx == pytest.approx(1.0)
    assert np.array_equal(su.eye, [0.0, 0.0, 0.0])
    xy, depth = su.project(np.array(verts))
    assert np.allclose(xy, [(0, 4), (4, 4), (0, 0)]) and np.allclose(depth, [1, 2, 3])
    assert su.world_positions.shape == (3, 3) and su.world_normals.shape == (3, 3)
    n = np.cross(np.subtract(verts[1], verts[0]), np.subtract(verts[2], verts[0]))
    assert np.allclose(su.world_face_normals[0], n / np.linalg.norm(n))
    assert su.front.tolist() == [True]  # counter-clockwise seen from the eye
    ((light, position, direction),) = su.world_lights
    assert light.type == "directional" and np.array_equal(direction, [0.0, 0.0, -1.0])
    assert su.lights.vec.shape == (1, 3)


def test_a_framed_camera_is_the_framed_one():
    scene = termshade.make_scene("teapot")
    frame = termshade.render(scene, 40, 30, pixel_aspect=2.0)
    su = frame.setup
    assert su.camera.position is not None and scene.camera.position is None
    mv = su.model_view
    # the prepared mesh in view space through the setup equals the world mesh through view
    world = su.world_positions
    assert np.allclose(
        world @ su.view[:3, :3].T + su.view[:3, 3], su.mesh.positions @ mv[:3, :3].T + mv[:3, 3]
    )


@pytest.mark.parametrize("mode", ["wire", "cull"])
def test_line_modes_have_no_barycentrics_but_a_surface(mode):
    scene = termshade.make_scene("cube", settings={"mode": mode})
    fill = termshade.render(termshade.make_scene("cube", settings={"mode": "fill"}), 48, 36)
    frame = termshade.render(scene, 48, 36)
    assert frame.bary is None
    surface = frame.surface
    assert np.array_equal(surface.face, fill.face)
    covered = fill.face >= 0
    assert np.array_equal(surface.bary[covered], fill.bary[covered])
    assert frame.surface is surface  # rasterised once


def test_shade_mode_surface_is_the_frame_itself():
    frame = termshade.render(termshade.make_scene("cube"), 32, 24)
    assert frame.surface.face is frame.face and frame.surface.bary is frame.bary


def test_a_frame_made_by_hand_has_no_setup():
    frame = pipeline.Frame(
        np.zeros((2, 2, 3), np.float32),
        np.zeros((2, 2), bool),
        np.full((2, 2), np.inf, np.float32),
        np.full((2, 2), -1, np.int32),
    )
    assert frame.setup is None and frame.bary is None
    with pytest.raises(ValueError):
        _ = frame.surface


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
def test_front_of_some_faces_is_front_of_all(projection):
    su = termshade.render(
        termshade.make_scene("teapot", camera={"projection": projection}), 64, 48
    ).setup
    some = np.array([5, 3000, 1, 1, 6000])
    assert np.array_equal(su.front_of(some), su.front[some])
    assert 0.2 < su.front.mean() < 0.8 and not su.front.flags.writeable
