"""Overlays: hedgehog normals, light marker, depth ramp, normals as colours."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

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
    assert 2 <= front.sum() // 2 <= 3   # a cube shows two or three faces


def test_cube_normals_drawn_on_screen_as_parallel_line_groups():
    """Orthographic camera: parallel 3D lines stay parallel on screen; the picture has them."""
    scene = termshade.make_scene("cube", settings={"shading": "flat"},
                                 camera={"projection": "orthographic"},
                                 model={"rotate": [25.0, 35.0, 0.0]})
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
    for p, q in zip(a, b):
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
    scene = termshade.make_scene("teapot", lights=[{"type": "point", "position": [1.2, 0.8, 1.0],
                                                    "orbit": False}])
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
    assert cli.main(["render", "cube", "--shading", "flat", "--size", "80x60", "-o",
                     str(plain)]) == 0
    assert cli.main(["render", "cube", "--shading", "flat", "--size", "80x60", "--show",
                     "normals", "--show", "light", "-o", str(shown)]) == 0
    from PIL import Image
    a, b = np.asarray(Image.open(plain)), np.asarray(Image.open(shown))
    assert a.shape == b.shape and (a != b).any()
    assert cli.main(["render", "cube", "--show", "depth", "--cols", "30", "--rows", "10",
                     "--color", "never"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 10
