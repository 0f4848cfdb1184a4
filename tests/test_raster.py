"""Rasterisation on tiny framebuffers where every pixel is known (docs/spec/shading.md §5 and §6)."""

from __future__ import annotations

import math
from dataclasses import replace
from fractions import Fraction

import numpy as np
import pytest

from conftest import pixel_scene, pixels_to_world
from termshade.mesh import triangle_mesh
from termshade.pipeline import render
from termshade.scene import Camera, RenderSettings


def reference_coverage(tri, width, height):
    """Exact coverage by the top-left rule, in rational arithmetic.

    ``tri`` holds pixel coordinates (x right, y down) on the 1/256 grid.
    """
    pts = [(Fraction(x), Fraction(y)) for x, y in tri]
    (x0, y0), (x1, y1), (x2, y2) = pts
    area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)
    if area == 0:
        return np.zeros((height, width), bool)
    if area < 0:
        pts = [pts[0], pts[2], pts[1]]
    edges = [(pts[1], pts[2]), (pts[2], pts[0]), (pts[0], pts[1])]
    out = np.zeros((height, width), bool)
    for j in range(height):
        for i in range(width):
            px, py = Fraction(2 * i + 1, 2), Fraction(2 * j + 1, 2)
            inside = True
            for (ax, ay), (bx, by) in edges:
                e = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
                dx, dy = bx - ax, by - ay
                top_left = dy < 0 or (dy == 0 and dx > 0)
                if e < 0 or (e == 0 and not top_left):
                    inside = False
                    break
            out[j, i] = inside
    return out


def draw(tris_px, width, height, **kw):
    """Render triangles given in pixel coordinates; return the frame and fragment counts."""
    verts = pixels_to_world(np.asarray(tris_px, float).reshape(-1, 2), width, height)
    faces = np.arange(len(verts)).reshape(-1, 3)
    scene = pixel_scene(verts, faces, width, height, cull=kw.pop("cull", False))
    counts = np.zeros((height, width), np.int32)
    return render(scene, counts=counts, **kw), counts


def test_right_triangle_exact_coverage():
    frame, _ = draw([(0, 0), (4, 0), (0, 4)], 4, 4)
    # centres with x + y < 4 are inside; the hypotenuse (x + y = 4) is a bottom-right edge
    expected = np.array([[1, 1, 1, 0], [1, 1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0]], bool)
    np.testing.assert_array_equal(frame.mask, expected)


def test_top_and_left_edges_through_pixel_centres_are_included():
    # edges along x = 0.5 (left) and y = 0.5 (top) pass through pixel centres
    frame, _ = draw([(0.5, 0.5), (3.5, 0.5), (0.5, 3.5)], 4, 4)
    expected = reference_coverage([(0.5, 0.5), (3.5, 0.5), (0.5, 3.5)], 4, 4)
    np.testing.assert_array_equal(frame.mask, expected)
    assert frame.mask[0, 0] and frame.mask[0, 2] and frame.mask[2, 0]
    assert not frame.mask[0, 3] and not frame.mask[3, 0]  # vertices on the bottom-right edge


@pytest.mark.parametrize("seed", range(12))
def test_random_triangles_match_exact_reference(seed):
    rng = np.random.default_rng(seed)
    # vertices on the half-pixel grid, so many centres lie exactly on edges
    tri = rng.integers(-2, 20, size=(3, 2)) / 2.0
    frame, _ = draw(tri, 9, 8)
    np.testing.assert_array_equal(frame.mask, reference_coverage(tri, 9, 8))


def test_shared_diagonal_covers_each_pixel_once():
    # a square split along a diagonal through pixel centres
    quad = [(0, 0), (6, 0), (6, 6), (0, 0), (6, 6), (0, 6)]
    frame, counts = draw(quad, 6, 6)
    np.testing.assert_array_equal(counts, 1)
    assert frame.mask.all()


@pytest.mark.parametrize("seed", range(5))
def test_fan_of_triangles_has_no_holes_and_no_double_pixels(seed):
    rng = np.random.default_rng(seed)
    centre = (8.0, 8.0)
    angles = np.sort(rng.uniform(0, 2 * np.pi, 9))
    ring = [(8 + 7 * math.cos(a), 8 + 7 * math.sin(a)) for a in angles]
    tris = []
    for k in range(len(ring)):
        tris += [centre, ring[k], ring[(k + 1) % len(ring)]]
    frame, counts = draw(np.round(np.array(tris) * 4) / 4, 16, 16)
    assert counts.max() == 1
    polygon = np.zeros((16, 16), bool)
    for k in range(0, len(tris), 3):
        polygon |= reference_coverage(np.round(np.array(tris[k : k + 3]) * 4) / 4, 16, 16)
    np.testing.assert_array_equal(counts == 1, polygon)


def cube_mesh():
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [(a, b, c) for a, b, c, d in quads] + [(a, c, d) for a, b, c, d in quads]
    return triangle_mesh(v, faces)


def closed_scene(cull):
    scene = pixel_scene([[0, 0, 0]], [[0, 0, 0]], 40, 30, cull=cull)
    return replace(
        scene,
        mesh=cube_mesh(),
        model=replace(scene.model, rotate=(25.0, 35.0, 10.0), normalize=True),
        camera=Camera(position=(0.3, 0.2, 3.2), fov=50.0),
    )


def test_cube_is_counter_clockwise_from_outside():
    mesh = cube_mesh()
    p = mesh.vertices[mesh.faces]
    n = np.cross(p[:, 2] - p[:, 1], p[:, 0] - p[:, 1])
    assert (np.einsum("ij,ij->i", n, p.mean(axis=1)) > 0).all()


@pytest.mark.parametrize("cull, per_pixel", [(True, 1), (False, 2)])
def test_closed_convex_mesh_fragment_count(cull, per_pixel):
    scene = closed_scene(cull)
    counts = np.zeros((30, 40), np.int32)
    frame = render(scene, counts=counts)
    assert frame.mask.sum() > 200
    np.testing.assert_array_equal(counts[frame.mask], per_pixel)
    np.testing.assert_array_equal(counts[~frame.mask], 0)


def test_culling_drops_clockwise_triangles():
    ccw = [(0, 0), (0, 4), (4, 0)]  # counter-clockwise in world (y up) = front-facing
    cw = [(0, 0), (4, 0), (0, 4)]
    assert draw(ccw, 4, 4, cull=True)[0].mask.any()
    assert not draw(cw, 4, 4, cull=True)[0].mask.any()
    assert draw(cw, 4, 4, cull=False)[0].mask.any()


def test_nearest_fragment_wins_in_either_order():
    big = pixels_to_world([(0, 0), (0, 8), (8, 0)], 8, 8, z=0.0)
    small = pixels_to_world([(0, 0), (0, 4), (4, 0)], 8, 8, z=1.0)  # nearer the camera
    for order in ((big, small), (small, big)):
        scene = pixel_scene(np.vstack(order), [[0, 1, 2], [3, 4, 5]], 8, 8)
        frame = render(scene)
        near_face = 1 if order[0] is big else 0
        assert (frame.face[reference_coverage([(0, 0), (0, 4), (4, 0)], 8, 8)] == near_face).all()
        np.testing.assert_allclose(frame.depth[0, 0], 9.0)  # eye at z = 10


def test_depth_tie_keeps_the_first_drawn():
    tri = pixels_to_world([(0, 0), (0, 4), (4, 0)], 4, 4)
    scene = pixel_scene(np.vstack([tri, tri]), [[0, 1, 2], [3, 4, 5]], 4, 4)
    frame = render(scene)
    assert (frame.face[frame.mask] == 0).all()


def test_triangle_passing_behind_the_camera_is_clipped_at_the_near_plane():
    # a ground triangle y = -1 with one vertex behind the eye at the origin
    a, b, c = (-10.0, -1.0, -10.0), (10.0, -1.0, -10.0), (0.0, -1.0, 10.0)
    width, height, fov, near = 48, 32, 60.0, 0.5
    scene = pixel_scene(np.array([a, c, b]), [[0, 1, 2]], width, height, cull=False)
    scene = replace(
        scene,
        camera=Camera(
            position=(0.0, 0.0, 0.0), target=(0.0, 0.0, -1.0), fov=fov, near=near, far=100.0
        ),
    )
    frame = render(scene)
    # reference: cast the ray through each pixel centre onto the plane y = -1
    t = math.tan(math.radians(fov) / 2)
    expected = np.zeros((height, width), bool)
    depth = np.full((height, width), np.inf)

    def side(p, q, x, z):  # which side of the edge p -> q the point (x, z) is on (xz plane)
        return (q[0] - p[0]) * (z - p[2]) - (q[2] - p[2]) * (x - p[0])

    for j in range(height):
        for i in range(width):
            dx = ((i + 0.5) / width * 2 - 1) * t * width / height
            dy = (1 - (j + 0.5) / height * 2) * t
            if dy >= 0:
                continue
            s = -1.0 / dy  # ray (dx, dy, -1) * s reaches y = -1
            x, z = dx * s, -s
            # inside triangle a, b, c in the xz plane
            d1, d2, d3 = side(a, b, x, z), side(b, c, x, z), side(c, a, x, z)
            inside = (d1 >= 0 and d2 >= 0 and d3 >= 0) or (d1 <= 0 and d2 <= 0 and d3 <= 0)
            if inside and s >= near:
                expected[j, i] = True
                depth[j, i] = s
    assert expected.sum() > 300
    np.testing.assert_array_equal(frame.mask, expected)
    # vertices are snapped to 1/256 pixel; near the horizon that moves depth by ~0.1 %
    np.testing.assert_allclose(frame.depth[expected], depth[expected], rtol=2e-3)
    assert not frame.mask[: height // 2].any()  # nothing above the horizon


def test_triangle_entirely_behind_the_camera_draws_nothing():
    tri = np.array([(-1.0, -1.0, 5.0), (1.0, -1.0, 5.0), (0.0, 1.0, 5.0)])
    scene = pixel_scene(tri, [[0, 1, 2]], 8, 8, cull=False)
    scene = replace(scene, camera=Camera(position=(0.0, 0.0, 0.0), target=(0.0, 0.0, -1.0)))
    assert not render(scene).mask.any()


def test_zero_area_triangle_is_skipped():
    frame, counts = draw([(0, 0), (4, 4), (8, 8)], 8, 8)
    assert not frame.mask.any() and counts.sum() == 0
    assert np.isfinite(frame.color).all()


def test_wire_mode_draws_edges_only():
    scene = pixel_scene(pixels_to_world([(1, 1), (1, 9), (9, 1)], 12, 12), [[0, 1, 2]], 12, 12)
    frame = render(replace(scene, settings=RenderSettings(mode="wire")))
    filled = render(scene)
    assert frame.mask.sum() < filled.mask.sum()
    assert frame.mask[1, 1] and frame.mask[5, 1] and frame.mask[1, 5]
    assert not frame.mask[3, 3]  # inside the triangle, off the edges


def test_cull_mode_draws_front_faces_only():
    cw = pixels_to_world([(1, 1), (9, 1), (1, 9)], 12, 12)
    scene = pixel_scene(cw, [[0, 1, 2]], 12, 12)
    assert render(replace(scene, settings=RenderSettings(mode="wire"))).mask.any()
    assert not render(replace(scene, settings=RenderSettings(mode="cull"))).mask.any()


def test_zero_size_and_one_pixel_images():
    scene = closed_scene(True)
    assert render(scene, 0, 0).color.shape == (0, 0, 3)
    one = render(scene, 1, 1)
    assert one.mask.shape == (1, 1) and one.mask[0, 0]
