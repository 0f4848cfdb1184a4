"""Shared test helpers: tiny scenes where every pixel is known."""

from __future__ import annotations

import os
from dataclasses import replace

import numpy as np
import pytest

# The suite tests the compiled kernels (in this process and in the commands it
# starts); the plain numpy twins are tested against them explicitly
# (tests/test_plain_*.py, tests/test_kernels.py), and the cold start with its
# background compile in tests/test_warmup.py, which set these themselves.
os.environ.setdefault("TERMSHADE_KERNELS", "numba")  # TERMSHADE_KERNELS=plain pytest: the twins
os.environ.setdefault("TERMSHADE_COMPILE", "0")

from termshade.mesh import Material, triangle_mesh
from termshade.scene import Camera, Light, ModelSpec, RenderSettings, Scene


def pixel_scene(vertices, faces, width: int, height: int, **render) -> Scene:
    """An orthographic scene where world (x, y) maps to pixel (x + W/2, H/2 - y).

    The mesh is not normalised, so a vertex at pixel (X, Y) is given as
    world (X - W/2, H/2 - Y).
    """
    mesh = triangle_mesh(vertices, faces)
    return Scene(
        model=ModelSpec(source="test", normalize=False, rotate=(0.0, 0.0, 0.0)),
        camera=Camera(
            projection="orthographic",
            position=(0.0, 0.0, 10.0),
            height=float(height),
            near=0.1,
            far=100.0,
        ),
        lights=(Light(type="directional", direction=(0.0, 0.0, -1.0), orbit=False),),
        material=Material(color=(1.0, 1.0, 1.0), specular_coefficient=0.0),
        settings=RenderSettings(mode="fill", **render),
        ambient=(0.0, 0.0, 0.0),
        width=width,
        height=height,
        mesh=mesh,
    )


def pixels_to_world(points, width: int, height: int, z: float = 0.0) -> np.ndarray:
    """Pixel coordinates (X, Y) to the world coordinates of :func:`pixel_scene`."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.column_stack([p[:, 0] - width / 2, height / 2 - p[:, 1], np.full(len(p), z)])


def frame_from_pixels(h: int, w: int, pixels: dict[tuple[int, int], tuple[float, float, float]]):
    """Colour (h, w, 3) float32 and mask (h, w) bool with the given covered pixels."""
    color = np.zeros((h, w, 3), np.float32)
    mask = np.zeros((h, w), bool)
    for (y, x), rgb in pixels.items():
        color[y, x] = rgb
        mask[y, x] = True
    return color, mask


@pytest.fixture
def make_pixel_scene():
    return pixel_scene


__all__ = ["frame_from_pixels", "pixel_scene", "pixels_to_world", "raster_calls", "replace"]


@pytest.fixture
def raster_calls(monkeypatch):
    """A list that gets "rasterize" or "draw_edges" each time the pipeline runs one of
    the rasteriser's kernels (of either backend)."""
    from termshade import pipeline

    calls: list[str] = []
    real = pipeline._raster

    class Counting:
        def __init__(self, impl):
            self.impl = impl

        def rasterize(self, *args):
            calls.append("rasterize")
            return self.impl.rasterize(*args)

        def draw_edges(self, *args):
            calls.append("draw_edges")
            return self.impl.draw_edges(*args)

    monkeypatch.setattr(pipeline, "_raster", lambda rm: Counting(real(rm)))
    return calls
