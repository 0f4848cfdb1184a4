"""The one front-face test: its primitives by hand, and the rasteriser (both kernels),
the line modes, the overlays and explain agreeing with it, edge-on triangles included."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import termshade
from conftest import pixel_scene
from termshade import facing, kernels, overlays
from termshade.explain import explain_face
from termshade.mesh import triangle_mesh
from termshade.scene import Camera

KERNELS = ["numba", "plain"]


def test_screen_area_sign_by_hand():
    # y down: (0, 0) -> (0, 4) -> (4, 0) turns counter-clockwise on screen, area -16: front
    assert not facing.screen_back(0, 0, 0, 4, 4, 0)
    assert facing.screen_back(0, 0, 4, 0, 0, 4)  # area +16: back
    assert facing.screen_back(0, 0, 2, 2, 5, 5)  # collinear, area 0: back
    # both at once, as arrays (the numpy form): corners k of the two triangles
    x0, y0, x1, y1, x2, y2 = ([0, 0], [0, 0], [0, 4], [4, 0], [4, 0], [0, 4])
    got = facing.screen_back(*(np.array(a, np.int64) for a in (x0, y0, x1, y1, x2, y2)))
    assert got.tolist() == [False, True]


def test_view_space_test_by_hand():
    # a = (0, 0, -2), b = (1, 0, -2), c = (0, 1, -2): n' = (0, 0, 1), -a . n' = 2 > 0: front
    front = (0.0, 0.0, -2.0, 1.0, 0.0, -2.0, 0.0, 1.0, -2.0)
    assert not facing.view_back(*front, True) and not facing.view_back(*front, False)
    back = front[:3] + front[6:] + front[3:6]
    assert facing.view_back(*back, True) and facing.view_back(*back, False)
    # the plane x = 0 contains the eye: seen edge-on, -a . n' = 0: back
    edge_on = (0.0, -1.0, -2.0, 0.0, 1.0, -2.0, 0.0, 0.0, -3.0)
    assert facing.view_back(*edge_on, True)


def edge_on_scene(tilt: float):
    """A triangle in (nearly) the plane x = 0, which holds the eye at (0, 0, 5): ``tilt``
    moves one corner by that much along x (a fraction of a 1/256 pixel)."""
    mesh = triangle_mesh([(0.0, -1.0, 0.0), (0.0, 1.0, 0.0), (tilt, 0.0, 1.0)], [(0, 1, 2)])
    scene = pixel_scene([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)], 32, 32)
    cam = Camera(
        projection="perspective",
        position=(0.0, 0.0, 5.0),
        target=(0.0, 0.0, 0.0),
        fov=40.0,
        near=0.1,
        far=100.0,
    )
    return replace(
        scene, mesh=mesh, camera=cam, settings=replace(scene.settings, mode="shade", shading="flat")
    )


@pytest.mark.parametrize("tilt", [0.0, -1e-9])
def test_a_triangle_seen_edge_on_is_back_facing_everywhere(tilt):
    """Edge-on, the snapped screen corners are collinear: back-facing for the rasteriser,
    the overlays and explain alike, also where the view-space numbers say a hair in front
    (tilt -1e-9: every (e - P) . n' > 0, the test the overlays used before)."""
    scene = edge_on_scene(tilt)
    p = np.array(scene.mesh.vertices, np.float64)
    nprime = np.cross(p[2] - p[1], p[0] - p[1])
    old_overlays = all(float((np.array([0.0, 0.0, 5.0]) - q) @ nprime) > 0 for q in p)
    assert old_overlays == (tilt < 0)
    frame = termshade.render(scene)
    assert frame.setup.front.tolist() == [False]
    assert not frame.mask.any()  # nothing to see, nothing drawn
    _, _, front = overlays.hedgehog(scene)
    assert not front.any()
    text, _ = explain_face(scene, 0)
    assert "back-facing: culled" in text


def random_soup(n: int, seed: int, near_plane: bool):
    """Triangles around the origin, some crossing the camera's near plane."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-1.0, 1.0, (n, 3))
    if near_plane:
        centres[: n // 4, 2] = rng.uniform(3.5, 4.5, n // 4)  # camera at z = 4
    v = centres[:, None, :] + rng.normal(0.0, 0.4, (n, 3, 3))
    return triangle_mesh(v.reshape(-1, 3), np.arange(3 * n).reshape(n, 3))


@pytest.mark.parametrize("choice", KERNELS)
@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
def test_the_rasteriser_culls_exactly_what_setup_front_calls_back(choice, projection):
    """Each triangle of a soup rendered alone, culling on and off: it covers pixels with
    culling on exactly when it covers any with culling off and the soup's Setup.front
    says front; the cull line mode draws its edges on the same condition (wire: always)."""
    soup = random_soup(60, 3, projection == "perspective")
    scene = termshade.make_scene("cube")
    cam = Camera(
        projection=projection,
        position=(0.0, 0.0, 4.0),
        target=(0.0, 0.0, 0.0),
        height=3.0,
        near=0.1,
        far=100.0,
    )
    scene = replace(scene, mesh=soup, camera=cam, model=replace(scene.model, normalize=False))
    w, h = 40, 30

    def covers(mesh, mode, cull=True) -> bool:
        one = replace(scene, mesh=mesh, settings=replace(scene.settings, mode=mode, cull=cull))
        return bool(termshade.render(one, w, h, line_spacing=0).mask.any())

    with kernels.forced(choice):
        front = termshade.render(scene, w, h).setup.front
        assert 10 < front.sum() < 50
        tris = np.asarray(soup.vertices, np.float64).reshape(-1, 3, 3)
        for f, corners in enumerate(tris):
            mesh = triangle_mesh(corners, [(0, 1, 2)])
            assert covers(mesh, "fill") == (covers(mesh, "fill", cull=False) and front[f]), f
            assert covers(mesh, "cull") == (covers(mesh, "wire") and front[f]), f
