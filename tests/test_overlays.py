"""Overlays: hedgehog normals, light marker, depth ramp, normals as colours."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import termshade
from termshade import cli, overlays


def _groups(directions: np.ndarray, tol: float = 1e-6) -> list[list[int]]:
    groups: list[list[int]] = []
    for i, d in enumerate(directions):
        for g in groups:
            if abs(abs(float(d @ directions[g[0]])) - 1.0) < tol and d @ directions[g[0]] > 0:
                g.append(i)
                break
        else:
            groups.append([i])
    return groups


def test_cube_flat_normals_are_six_groups_of_parallel_lines():
    scene = termshade.make_scene("cube", settings={"shading": "flat"})
    start, end, front = overlays.hedgehog(scene)
    d = end - start
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    groups = _groups(d)
    assert len(groups) == 6 and all(len(g) == 2 for g in groups)
    # the six directions are the cube's axes, both ways: pairwise parallel or orthogonal
    axes = np.array([d[g[0]] for g in groups])
    dots = np.abs(axes @ axes.T)
    assert np.allclose(dots[dots > 0.5], 1.0) and np.allclose(dots[dots <= 0.5], 0.0, atol=1e-9)
    assert 2 <= front.sum() // 2 <= 3  # a cube shows two or three faces


def test_cube_normals_drawn_on_screen_as_parallel_line_groups():
    """Orthographic camera: parallel 3D lines stay parallel on screen; the picture has them."""
    scene = termshade.make_scene(
        "cube",
        settings={"shading": "flat"},
        camera={"projection": "orthographic"},
        model={"rotate": [25.0, 35.0, 0.0]},
    )
    w, h = 120, 90
    start, end, _ = overlays.hedgehog(scene)
    a, _ = overlays.project(scene, start, w, h)
    b, _ = overlays.project(scene, end, w, h)
    d2 = b - a
    d2 /= np.linalg.norm(d2, axis=1, keepdims=True)
    d3 = np.column_stack([d2, np.zeros(len(d2))])
    assert len(_groups(d3, 1e-9)) == 6
    plain = termshade.render(scene, w, h)
    shown = overlays.apply(plain, scene, ["normals"])
    changed = np.any(shown.color != plain.color, axis=2)
    assert changed.sum() > 30
    # the drawn pixels lie on the projected segments
    ys, xs = np.nonzero(changed)
    centres = np.column_stack([xs + 0.5, ys + 0.5])
    dist = np.full(len(centres), np.inf)
    for p, q in zip(a, b, strict=True):
        t = np.clip(((centres - p) @ (q - p)) / max((q - p) @ (q - p), 1e-12), 0, 1)
        dist = np.minimum(dist, np.linalg.norm(centres - (p + t[:, None] * (q - p)), axis=1))
    assert dist.max() < 2.0  # a pixel from the line at most (plus the root marker's cross)


def test_smooth_normals_are_vertex_normals():
    scene = termshade.make_scene("sphere", settings={"shading": "phong"})
    start, end, _ = overlays.hedgehog(scene, length=0.2)
    d = (end - start) / 0.2
    # sphere normals point away from the centre
    radial = start / np.linalg.norm(start, axis=1, keepdims=True)
    assert np.allclose((d * radial).sum(axis=1), 1.0, atol=1e-6)


def test_depth_ramp_and_normal_colors():
    scene = termshade.make_scene("cube", settings={"shading": "flat"})
    frame = termshade.render(scene, 64, 48)
    depth = overlays.apply(frame, scene, "depth")
    grey = depth.color[frame.mask]
    assert np.allclose(grey[:, 0], grey[:, 1]) and np.allclose(grey[:, 0], grey[:, 2])
    near = np.unravel_index(np.argmin(np.where(frame.mask, frame.depth, np.inf)), frame.mask.shape)
    far = np.unravel_index(np.argmax(np.where(frame.mask, frame.depth, -np.inf)), frame.mask.shape)
    assert depth.color[near][0] == 1.0 and abs(depth.color[far][0] - 0.2) < 1e-6
    nc = overlays.apply(frame, scene, "normal-colors")
    vis = overlays.visibility(scene, 64, 48)
    rm = vis.rm
    for f in np.unique(frame.face[frame.mask]):
        n = overlays.normal_to_world(vis.m, rm.face_normal[f])
        assert np.allclose(nc.color[frame.face == f], (n + 1) / 2, atol=1e-6)


def test_light_marker_where_the_light_is():
    scene = termshade.make_scene(
        "teapot", lights=[{"type": "point", "position": [1.2, 0.8, 1.0], "orbit": False}]
    )
    w, h = 80, 60
    frame = termshade.render(scene, w, h)
    shown = overlays.apply(frame, scene, ["light"])
    (xy,) = overlays.light_screen(scene, w, h)
    x, y = int(xy[0]), int(xy[1])
    assert np.allclose(shown.color[y, x], overlays.LIGHT_COLOR)
    assert shown.mask[y, x]
    changed = np.any(shown.color != frame.color, axis=2)
    ys, xs = np.nonzero(changed)
    assert abs(xs.mean() - x) < 3 and abs(ys.mean() - y) < 3


def test_render_show_cli(tmp_path, capsys):
    plain, shown = tmp_path / "a.png", tmp_path / "b.png"
    assert (
        cli.main(["render", "cube", "--shading", "flat", "--size", "80x60", "-o", str(plain)]) == 0
    )
    assert (
        cli.main(
            [
                "render",
                "cube",
                "--shading",
                "flat",
                "--size",
                "80x60",
                "--show",
                "normals",
                "--show",
                "light",
                "-o",
                str(shown),
            ]
        )
        == 0
    )
    from PIL import Image

    a, b = np.asarray(Image.open(plain)), np.asarray(Image.open(shown))
    assert a.shape == b.shape and (a != b).any()
    assert (
        cli.main(
            [
                "render",
                "cube",
                "--show",
                "depth",
                "--cols",
                "30",
                "--rows",
                "10",
                "--color",
                "never",
            ]
        )
        == 0
    )
    assert len(capsys.readouterr().out.splitlines()) == 10


SHOW_SETS = [
    ["normals"],
    ["light"],
    ["depth"],
    ["normal-colors"],
    ["normal-colors", "normals", "light"],
]


@pytest.mark.parametrize(
    "model, settings",
    [("teapot", {"shading": "phong"}), ("cube", {"shading": "flat", "mode": "wire"})],
)
def test_the_frame_alone_gives_what_frame_and_scene_gave(model, settings):
    """apply(frame, shows) reads the frame's setup; apply(frame, scene, shows, time=t)
    rebuilds it from the scene: the same pictures."""
    scene = termshade.make_scene(model, settings=settings)
    frame = termshade.render(scene, 70, 28, time=0.7, pixel_aspect=2.0)
    for shows in SHOW_SETS:
        new = overlays.apply(frame, shows)
        old = overlays.apply(frame, scene, shows, time=0.7)
        assert np.array_equal(new.color, old.color) and np.array_equal(new.mask, old.mask)
        assert new.setup is frame.setup


def test_light_marker_moves_with_the_frames_time():
    scene = termshade.make_scene(
        "cube",
        lights=[{"type": "point", "position": [2.0, 0.5, 0.0], "orbit": True, "orbit_period": 4.0}],
    )
    marks = []
    for t in (0.0, 1.0):
        frame = termshade.render(scene, 60, 40, time=t)
        shown = overlays.apply(frame, ["light"])
        (xy,) = overlays.light_screen(scene, 60, 40, time=t)
        assert np.allclose(shown.color[int(xy[1]), int(xy[0])], overlays.LIGHT_COLOR)
        marks.append(xy)
    assert np.abs(marks[0] - marks[1]).max() > 5  # a quarter turn apart


def test_apply_needs_a_setup_or_a_scene():
    frame = termshade.render(termshade.make_scene("cube"), 16, 12)
    bare = replace(frame, setup=None)
    with pytest.raises(ValueError, match="no setup"):
        overlays.apply(bare, ["depth"])
    assert np.array_equal(
        overlays.apply(bare, termshade.make_scene("cube"), ["depth"]).color,
        overlays.apply(frame, ["depth"]).color,
    )
    with pytest.raises(TypeError):
        overlays.apply(frame, ["depth"], time=1.0)


def test_overlays_rasterise_nothing_of_a_shaded_frame(raster_calls):
    scene = termshade.make_scene("teapot", settings={"shading": "gouraud"})
    frame = termshade.render(scene, 48, 36)
    assert raster_calls == ["rasterize"]
    overlays.apply(frame, ["normal-colors", "normals", "light", "depth"])
    assert raster_calls == ["rasterize"]


def test_normal_colors_of_a_line_mode_rasterise_the_triangles_once(raster_calls):
    frame = termshade.render(termshade.make_scene("cube", settings={"mode": "cull"}), 48, 36)
    assert raster_calls == ["draw_edges"]
    a = overlays.apply(frame, ["normal-colors"])
    b = overlays.apply(frame, ["normal-colors"])
    assert raster_calls == ["draw_edges", "rasterize"] and np.array_equal(a.color, b.color)


def test_normals_are_drawn_with_the_line_routine_in_order():
    """Two segments by hand on a blank 6x4 frame: (0.5, 0.5) -> (4.5, 2.5) samples
    t = k/5 at x = 0.5 + 4t, y = 0.5 + 2t: pixels (0, 0) (1, 0) (2, 1) (3, 2) (4, 2);
    (4.5, 0.5) -> (0.5, 2.5), drawn later, crosses it at (2, 1) (its samples: x = 4.5 -
    4t: (4, 0) (3, 0) (2, 1) (1, 2) (0, 2)) and covers that pixel with its colour."""
    img = np.zeros((4, 6, 3), np.float32)
    mask = np.zeros((4, 6), bool)
    red, blue = np.array([1, 0, 0], np.float32), np.array([0, 0, 1], np.float32)
    overlays._lines(
        img,
        mask,
        np.array([[0.5, 0.5], [4.5, 0.5]]),
        np.array([[4.5, 2.5], [0.5, 2.5]]),
        np.array([red, blue]),
    )
    want_red = {(0, 0), (1, 0), (3, 2), (4, 2)}
    want_blue = {(4, 0), (3, 0), (2, 1), (1, 2), (0, 2)}
    got_red = {(x, y) for y, x in zip(*np.nonzero(np.all(img == red, axis=2)), strict=True)}
    got_blue = {(x, y) for y, x in zip(*np.nonzero(np.all(img == blue, axis=2)), strict=True)}
    assert got_red == want_red and got_blue == want_blue
    assert mask.sum() == len(want_red | want_blue)


def test_dense_normals_are_spread_so_they_read_as_lines():
    scene = termshade.make_scene("teapot")
    plain = termshade.render(scene, 160, 96)
    shown = overlays.apply(plain, ["normals"])
    added = shown.mask & np.any(shown.color != plain.color, axis=2)
    # at most one normal per 4x4-pixel square: a light sprinkle, not a mat
    assert 0 < added.sum() < 0.35 * plain.mask.sum()


def test_spread_keeps_the_first_point_of_each_square():
    xy = np.array([[0.5, 0.5], [1.0, 1.0], [5.0, 0.5], [0.2, 4.1]])
    assert overlays.spread(np.array([1, 0, 2, 3]), xy, 4.0).tolist() == [1, 2, 3]


def test_a_light_off_screen_is_drawn_whole_at_the_border():
    from termshade.scene import Light

    def marker_pixels(position):
        scene = termshade.make_scene("cube")
        scene = replace(scene, lights=(Light(position=position, orbit=False),))
        plain = termshade.render(scene, 120, 90)
        shown = overlays.apply(plain, ["light"])
        return int(
            (np.any(shown.color != plain.color, axis=2) & ~plain.mask).sum()
            + (np.any(shown.color != plain.color, axis=2) & plain.mask).sum()
        )

    inside = marker_pixels((0.0, 0.0, 6.0))  # in front of the camera, near the middle
    outside = marker_pixels((60.0, 0.0, 4.0))  # far to the right: pulled to the border
    assert outside >= inside > 0
