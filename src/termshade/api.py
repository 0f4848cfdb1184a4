"""The Python API of docs/spec/scene.md: ``load_scene``, ``make_scene``, ``render``, ``save``."""

from __future__ import annotations

import os
import threading
import warnings
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from termshade import kernels, speedups
from termshade.pipeline import Frame, render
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
    scene = read_scene_file(path)
    for w in scene.warnings:  # deprecated keys; the CLI prints them instead
        warnings.warn(w, DeprecationWarning, stacklevel=2)
    return with_mesh(scene)


def make_scene(source: str | None = None, **tables: Any) -> Scene:
    """Build a scene in code, with the same keys and checks as a scene file.

    Examples
    --------
    >>> scene = make_scene("sphere", settings={"shading": "gouraud"},
    ...                    lights=[{"type": "directional", "direction": [0, 0, -1]}])
    """
    data = dict(tables)
    if source is not None:
        data["model"] = {**data.get("model", {}), "source": source}
    renamed: list[tuple[str, str]] = []
    scene = scene_from_dict(data, renamed=renamed)
    for old, new in renamed:
        warnings.warn(
            f"make_scene: '{old}' is deprecated; use '{new}'", DeprecationWarning, stacklevel=2
        )
    return with_mesh(scene)


def save(frame: Frame, path: str | os.PathLike[str], **text_options: Any) -> None:
    """Write ``frame`` to ``path``: ``.png`` (RGBA, alpha = mask), ``.npy`` (float colour)
    or ``.txt``."""
    from termshade.output.present import save as save_frame

    save_frame(frame, path, **text_options)


def rehearsal(job: Callable[[Scene], object], scene: Scene) -> threading.Thread | None:
    """Start ``job`` on a one-triangle copy of ``scene`` on a daemon thread, when the
    frame will run on numba (None otherwise: the plain path has nothing to load, and
    with ``TERMSHADE_REHEARSAL=0`` nothing is rehearsed, see :mod:`termshade.speedups`).

    A rehearsal that takes the path of the real frame (at a tiny size) loads
    that frame's kernels from numba's cache while the calling thread is busy
    in the first ones: the kernels that prepare a mesh release the GIL. Errors
    in the rehearsal are dropped; the real frame meets them again.
    """
    from termshade.io.builtin import triangle

    if not speedups.on(speedups.REHEARSAL):
        return None
    if scene.mesh is None or not kernels.compiled(len(scene.mesh.faces), kernels.PLAIN_MAX_RENDER):
        return None
    small = replace(scene, mesh=triangle())
    return in_background(lambda: kernels.on_numba(lambda: job(small)))


__all__ = ["Frame", "Scene", "load_scene", "make_scene", "render", "save"]
