"""The Python API of docs/spec/scene.md: ``load_scene``, ``make_scene``, ``render``, ``save``."""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from termshade.render import Frame, render
from termshade.scene import Scene
from termshade.scenefile import read_scene_file, scene_from_dict
from termshade.threads import in_background


def with_mesh(scene: Scene) -> Scene:
    """``scene`` with its mesh loaded from ``scene.model.source`` (once)."""
    if scene.mesh is not None:
        return scene
    from termshade.io import load_mesh

    params = {"sides": scene.model.sides} if scene.model.source == "prism" else {}
    mesh = load_mesh(scene.model.source, **params)
    return replace(scene, mesh=mesh)


def load_scene(path: str | os.PathLike[str]) -> Scene:
    """Read a TOML scene file and load its mesh.

    Raises
    ------
    termshade.errors.SceneError, termshade.errors.MeshError
    """
    return with_mesh(read_scene_file(path))


def make_scene(source: str | None = None, **tables: Any) -> Scene:
    """Build a scene in code, with the same keys and checks as a scene file.

    Examples
    --------
    >>> scene = make_scene("sphere", render={"shading": "gouraud"},
    ...                    lights=[{"type": "directional", "direction": [0, 0, -1]}])
    """
    data = dict(tables)
    if source is not None:
        data["model"] = {**data.get("model", {}), "source": source}
    return with_mesh(scene_from_dict(data))


def save(frame: Frame, path: str | os.PathLike[str], **text_options: Any) -> None:
    """Write ``frame`` to ``path``: ``.png`` (RGBA, alpha = mask), ``.npy`` (float colour) or ``.txt``."""
    from termshade.output.files import write_frame

    write_frame(frame, path, **text_options)


def rehearsal(job: Callable[[Scene], object], scene: Scene) -> threading.Thread:
    """Start ``job`` on a one-triangle copy of ``scene`` on a daemon thread.

    A rehearsal that takes the path of the real frame (at a tiny size) loads
    that frame's kernels from numba's cache while the calling thread is busy
    in the first ones: the kernels that prepare a mesh release the GIL, and
    loading the rest takes 40-50 ms. Errors in the rehearsal are dropped; the
    real frame meets them again.
    """
    from termshade.io.builtin import triangle

    small = replace(scene, mesh=triangle())
    return in_background(lambda: job(small))


def warm_up() -> None:
    """Compile (or load) every rendering and encoding kernel, on a tiny scene.

    The viewer calls this on a cold cache, so that switching mode, shading or
    glyphs later never stalls for a compile.
    """
    from termshade.output.ansi import encode_diff, encode_full
    from termshade.output.cells import cells_ascii, cells_braille, cells_half
    from termshade.output.color import TRUECOLOR

    base = make_scene("cube")
    for mode, shading in (("wire", "phong"), ("cull", "phong"), ("fill", "phong"),
                          ("shade", "flat"), ("shade", "gouraud"), ("shade", "phong")):
        scene = replace(base, render=replace(base.render, mode=mode, shading=shading))
        frame = render(scene, 8, 8, pixel_aspect=2.0)
        for cells in (cells_ascii(frame.color, frame.mask), cells_half(frame.color, frame.mask),
                      cells_braille(frame.color, frame.mask)):
            for depth in (16, 256, TRUECOLOR):
                encode_diff(cells, cells, depth)
                encode_full(cells, depth)


__all__ = ["Frame", "Scene", "load_scene", "make_scene", "render", "save"]
