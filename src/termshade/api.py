"""The Python API of docs/spec/scene.md: ``load_scene``, ``make_scene``, ``render``, ``save``."""

from __future__ import annotations

import os
import threading
import warnings
import weakref
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from termshade import framing, kernels, speedups
from termshade.mesh import Mesh
from termshade.pipeline import Frame, render
from termshade.scene import Scene
from termshade.scenefile import read_scene_file, scene_from_dict
from termshade.threads import in_background


def with_mesh(scene: Scene) -> Scene:
    """``scene`` with its mesh loaded from ``scene.model.source`` (once), and, when the
    mesh's file was read before (:mod:`termshade.io.meshcache`), the renderer's
    preparation of it kept then (:func:`keep_prepared`)."""
    if scene.mesh is not None:
        return scene
    from termshade.io import load_mesh

    params = {"sides": scene.model.sides} if scene.model.source == "prism" else {}
    mesh = load_mesh(scene.model.source, **params)
    _seed_prepared(mesh, scene.model.crease_angle)
    return replace(scene, mesh=mesh)


def _prepared_name(crease_angle: float) -> str:
    return "render_mesh_" + f"{crease_angle!r}".replace(".", "_").replace("-", "m")


def _seed_prepared(mesh: Mesh, crease_angle: float) -> None:
    from termshade.geometry import render_mesh_from_arrays
    from termshade.io import meshcache
    from termshade.pipeline import remember_render_mesh

    arrays = meshcache.prepared(mesh, _prepared_name(crease_angle))
    rm = None if arrays is None else render_mesh_from_arrays(mesh, arrays)
    if rm is not None:
        remember_render_mesh(mesh, crease_angle, rm)
        _KEPT.add(mesh)
        framing.take_notes(rm, meshcache.notes(mesh, _notes_name(crease_angle)))


def _notes_name(crease_angle: float) -> str:
    return _prepared_name(crease_angle).replace("render_mesh_", "framing_", 1)


_KEPT: weakref.WeakSet[Mesh] = weakref.WeakSet()


def keep_prepared(scene: Scene) -> None:
    """Keep the renderer's preparation of ``scene``'s mesh (shading vertices, normals,
    bounds: :class:`termshade.geometry.RenderMesh`) beside the mesh's kept copy, so that
    the next run that opens the file skips it too; nothing when it is not prepared yet,
    was loaded so, or the mesh was not read through the cache. The framed cameras made
    for it are kept too, when new (:func:`termshade.framing.new_notes`; the scan: 20-40
    ms of a first frame). Front ends call this once a frame is drawn (the 1.1 M-triangle
    scan-like bunny: 0.25 s of its first frame)."""
    from termshade.geometry import render_mesh_arrays
    from termshade.io import meshcache
    from termshade.pipeline import known_render_mesh

    mesh, crease = scene.mesh, scene.model.crease_angle
    rm = None if mesh is None else known_render_mesh(mesh, crease)
    if mesh is None or rm is None:
        return
    if mesh not in _KEPT:
        meshcache.keep_prepared(mesh, _prepared_name(crease), render_mesh_arrays(rm))
        _KEPT.add(mesh)
    notes = framing.new_notes(rm)
    if notes is not None:
        meshcache.keep_notes(mesh, _notes_name(crease), notes)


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
