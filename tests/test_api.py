"""The Python API: load once, render many times."""

from __future__ import annotations

import importlib
import os
from dataclasses import replace

import numpy as np
import pytest

import termshade
from termshade import geometry
from termshade.scene import Camera, Light

pipeline = importlib.import_module("termshade.pipeline")


def test_rendering_again_reloads_and_reprepares_nothing(monkeypatch, tmp_path):
    path = tmp_path / "quad.obj"
    path.write_text("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n")
    calls = {"build_render_mesh": 0}
    real_build = geometry.build_render_mesh

    def counting_build(*args, **kwargs):
        calls["build_render_mesh"] += 1
        return real_build(*args, **kwargs)

    monkeypatch.setattr(geometry, "build_render_mesh", counting_build)
    scene = termshade.make_scene(str(path))
    path.unlink()  # any re-read would now fail
    frames = []
    for k in range(3):
        moved = replace(
            scene,
            camera=Camera(position=(0.5 * k, 0.0, 3.0)),
            lights=(Light(position=(k, 2.0, 3.0)),),
        )
        frames.append(termshade.render(moved, 32, 24))
    assert calls["build_render_mesh"] == 1
    assert not np.array_equal(frames[0].color, frames[2].color)


def test_frame_arrays_have_the_documented_types():
    scene = termshade.make_scene("sphere")
    frame = termshade.render(scene, width=40, height=30)
    assert frame.color.dtype == np.float32 and frame.color.shape == (30, 40, 3)
    assert frame.mask.dtype == bool and frame.mask.shape == (30, 40)
    assert frame.depth.dtype == np.float32 and frame.depth.shape == (30, 40)
    assert np.isinf(frame.depth[~frame.mask]).all()
    assert np.isfinite(frame.depth[frame.mask]).all()
    # row 0 is the top: a sphere lit from above-right is brighter in its upper half
    rows = np.nonzero(frame.mask.any(axis=1))[0]
    top, bottom = frame.color[rows[:3]].sum(), frame.color[rows[-3:]].sum()
    assert top > bottom


def test_render_uses_the_scene_image_size_by_default():
    scene = replace(termshade.make_scene("cube"), width=20, height=10)
    assert termshade.render(scene).color.shape == (10, 20, 3)


def test_save_writes_rgba_png_and_float_npy(tmp_path):
    from PIL import Image

    frame = termshade.render(termshade.make_scene("torus"), 48, 32)
    termshade.save(frame, tmp_path / "t.png")
    termshade.save(frame, tmp_path / "t.npy")
    img = Image.open(tmp_path / "t.png")
    assert img.mode == "RGBA" and img.size == (48, 32)
    alpha = np.asarray(img)[..., 3]
    np.testing.assert_array_equal(alpha == 255, frame.mask)
    np.testing.assert_array_equal(np.load(tmp_path / "t.npy"), frame.color)
    assert not list(tmp_path.glob(".*tmp"))  # no temporary file left behind


def test_orbiting_light_moves_with_time():
    scene = termshade.make_scene("sphere")
    a = termshade.render(scene, 40, 30, time=0.0)
    b = termshade.render(scene, 40, 30, time=2.0)
    c = termshade.render(scene, 40, 30, time=8.0)  # one full orbit (orbit_period 8 s)
    assert not np.array_equal(a.color, b.color)
    np.testing.assert_allclose(a.color, c.color, atol=1e-5)


def test_saved_files_get_the_usual_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        termshade.save(termshade.render(termshade.make_scene("cube"), 8, 8), tmp_path / "c.png")
    finally:
        os.umask(old)
    assert (tmp_path / "c.png").stat().st_mode & 0o777 == 0o644


def test_a_zero_or_non_finite_light_or_time_is_a_scene_error():
    from dataclasses import replace

    from termshade.errors import SceneError
    from termshade.scene import Light

    scene = termshade.make_scene("cube")
    zero = replace(scene, lights=(Light(type="directional", direction=(0.0, 0.0, 0.0)),))
    with pytest.raises(SceneError, match=r"lights\[0\].direction: must not be zero"):
        termshade.render(zero, 8, 8)
    with pytest.raises(SceneError, match="time inf: must be a finite number"):
        termshade.render(scene, 8, 8, time=float("inf"))
    tiny = replace(
        scene, lights=(Light(type="directional", direction=(0.0, 0.0, -1e-320), orbit=False),)
    )
    unit = replace(
        scene, lights=(Light(type="directional", direction=(0.0, 0.0, -1.0), orbit=False),)
    )
    np.testing.assert_array_equal(
        termshade.render(tiny, 16, 16).color, termshade.render(unit, 16, 16).color
    )
