"""See inside the pipeline: normals, the light, the depth buffer, normals as colours.

``termshade render --show normals|light|depth|normal-colors`` (and the
viewer) draw what the renderer computes on the way to a picture:

- ``normals``: a "hedgehog" -- every face normal (flat shading, drawn from
  each triangle's centroid) or every vertex normal (Gouraud and Phong, drawn
  from each shading vertex) as a short line, over the shaded picture. All
  normals are drawn, as wire mode draws all edges: those of faces the viewer
  sees in yellow, those of back faces (culled) dimmed.
- ``light``: each light as a marker: a point light where it is; a
  directional light at the edge of the picture it comes from (a marker at
  ``target - 3 * direction``).
- ``depth``: the depth buffer as a grey ramp, white at the nearest visible
  point, dark grey at the farthest; the background stays black.
- ``normal-colors``: the normal used at each pixel (world space) as the
  colour ``(n + 1) / 2``: the face normal in flat shading, the
  interpolated, renormalised vertex normal otherwise.

Everything here is pure Python/NumPy glue that reads what the pipeline did:
the frame's visibility buffer (``Frame.face``, ``Frame.bary``,
``Frame.surface``) and its :class:`~termshade.pipeline.Setup` (matrices,
camera, lights, the front-face test of :mod:`termshade.facing`); lines are
drawn with the rasteriser's line routine.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from termshade import pipeline
from termshade.pipeline import Frame, Setup, Visibility, render
from termshade.pipeline import visibility as render_visibility
from termshade.plain.raster import line_pixels
from termshade.scene import Scene
from termshade.transform import light_at, normal_to_world, to_world

SHOWS = ("normals", "light", "depth", "normal-colors")

NORMAL_COLOR = np.array([1.0, 0.9, 0.1], np.float32)  # front-face normals
HIDDEN_COLOR = np.array([0.35, 0.3, 0.1], np.float32)  # normals of back faces
ROOT_COLOR = np.array([1.0, 0.2, 0.2], np.float32)  # the point a normal starts from
LIGHT_COLOR = np.array([1.0, 1.0, 0.6], np.float32)

__all__ = [
    "SHOWS",
    "apply",
    "depth_image",
    "hedgehog",
    "light_points",
    "light_screen",
    "normal_image",
    "normal_to_world",
    "project",
    "render_with",
    "to_world",
    "visibility",
]


def visibility(scene: Scene, width: int, height: int, pixel_aspect: float = 1.0) -> Visibility:
    """The visibility buffer :func:`termshade.render` builds, of the triangles in every mode."""
    return render_visibility(scene, width, height, pixel_aspect, triangles=True)


def project(
    scene: Scene, points: np.ndarray, width: int, height: int, pixel_aspect: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """World points (N, 3) to screen pixels as the rasteriser maps them
    (:meth:`termshade.pipeline.Setup.project` of a ``width`` x ``height`` render).

    Returns
    -------
    xy : (N, 2) float64, pixel coordinates (pixel (i, j) has its centre at i + .5, j + .5)
    depth : (N,) float64, eye depth (<= near: behind the camera or too close)
    """
    return pipeline.setup(scene, width, height, pixel_aspect).project(points)


def hedgehog(
    scene: Scene, length: float | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The normals the shading model uses, as world-space segments, for a render of
    ``scene`` at its ``[image]`` size (:func:`segments_of` of its setup).

    Returns
    -------
    start, end : (N, 3) float64
    front : (N,) bool
    """
    return segments_of(pipeline.setup(scene, scene.width, scene.height), length)


def segments_of(
    su: Setup, length: float | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The normals the shading model uses in the render ``su``, as world-space segments.

    Flat shading: one per valid triangle, from its centroid along the face
    normal. Gouraud and Phong: one per shading vertex along its vertex
    normal. ``length`` is in world units (default: 0.25, shorter for more
    than 200 normals).

    Returns
    -------
    start, end : (N, 3) float64
    front : (N,) bool -- the segment belongs to a front face (for a vertex:
        to at least one front face), by the rasteriser's test (``Setup.front``)
    """
    rm, m = su.mesh, su.model
    world = su.world_positions
    tris = rm.triangles
    facing = su.front
    if su.scene.settings.shading == "flat":
        keep = rm.valid
        p1, p2, p3 = world[tris[:, 0]], world[tris[:, 1]], world[tris[:, 2]]
        start = (p1 + p2 + p3)[keep] / 3.0
        n = normal_to_world(m, rm.face_normal[keep])
        front = facing[keep]
    else:
        used = np.zeros(len(world), bool)
        used[tris[rm.valid].reshape(-1)] = True
        front_v = np.zeros(len(world), bool)
        front_v[tris[facing].reshape(-1)] = True
        n = normal_to_world(m, rm.normals)
        keep = used & (np.linalg.norm(n, axis=1) > 0)
        start, n, front = world[keep], n[keep], front_v[keep]
    if length is None:
        length = 0.25 if len(start) <= 200 else 0.25 * math.sqrt(200 / len(start))
        length = max(length, 0.06)
    return start, start + length * n, front


def _lines(
    img: np.ndarray, mask: np.ndarray, a: np.ndarray, b: np.ndarray, colors: np.ndarray
) -> None:
    """Draw 1-pixel lines a[k] -> b[k] (pixel-space points (G, 2)) in colours (G, 3), in
    order (a later line covers an earlier one), with the rasteriser's line routine."""
    h, w = mask.shape
    s, i, j = line_pixels(a[:, 0], a[:, 1], b[:, 0], b[:, 1], w, h)
    pix = j * w + i
    _, last = np.unique(pix[::-1], return_index=True)  # the last sample at each pixel
    last = len(pix) - 1 - last
    img[j[last], i[last]] = colors[s[last]]
    mask[j[last], i[last]] = True


def spread(order: np.ndarray, xy: np.ndarray, spacing: float) -> np.ndarray:
    """The entries of ``order`` (indices into ``xy``, (N, 2) pixel positions) whose
    point is the first in its ``spacing``-pixel square of the image, in their order."""
    cells = np.floor(xy[order] / spacing).astype(np.int64)
    key = cells[:, 0] * 1_000_003 + cells[:, 1]
    _, first = np.unique(key, return_index=True)
    return order[np.sort(first)]


def _marker(
    img: np.ndarray, mask: np.ndarray, xy: np.ndarray, color: np.ndarray, radius: int
) -> None:
    """A filled disc with a cross through it, centred on pixel-space ``xy``."""
    h, w = mask.shape
    cx, cy = int(math.floor(xy[0])), int(math.floor(xy[1]))
    for dy in range(-radius, radius + 1):
        for dx in range(-radius, radius + 1):
            x, y = cx + dx, cy + dy
            if (
                0 <= x < w
                and 0 <= y < h
                and (dx * dx + dy * dy <= radius * radius or dx == 0 or dy == 0)
            ):
                img[y, x] = color
                mask[y, x] = True
    for d in range(radius + 1, 2 * radius + 2):
        for x, y in ((cx + d, cy), (cx - d, cy), (cx, cy + d), (cx, cy - d)):
            if 0 <= x < w and 0 <= y < h:
                img[y, x] = color
                mask[y, x] = True


def light_points(scene: Scene, time: float = 0.0) -> list[tuple[str, np.ndarray]]:
    """World position of each light's marker: ("point", L) or ("directional", target - 3 d)."""
    out = []
    target = np.asarray(scene.camera.target, np.float64)
    for light in scene.lights:
        pos, direction = light_at(light, time)
        if light.type == "point":
            out.append(("point", pos))
        else:
            out.append(("directional", target - 3.0 * direction / np.linalg.norm(direction)))
    return out


def light_screen(
    scene: Scene, width: int, height: int, pixel_aspect: float = 1.0, time: float = 0.0
) -> list[np.ndarray | None]:
    """Pixel position of each light's marker in a ``width`` x ``height`` render of ``scene``
    at ``time`` (:func:`markers_of`)."""
    return markers_of(pipeline.setup(scene, width, height, pixel_aspect, time))


def marker_radius(width: int, height: int) -> int:
    """Radius of the light's marker disc in a ``width`` x ``height`` image, pixels."""
    return max(1, min(width, height) // 60)


def markers_of(su: Setup) -> list[np.ndarray | None]:
    """Pixel position of each light's marker in the render ``su``, pulled onto the
    image's border when it is outside (inside it by the marker's size, so that the
    marker is seen whole); None when it is behind the camera."""
    width, height, camera = su.width, su.height, su.camera
    out: list[np.ndarray | None] = []
    near = camera.near
    view = su.view
    centre = np.array([width / 2.0, height / 2.0])
    margin = 2 * marker_radius(width, height) + 1.5
    for _, p in light_points(su.scene, su.time):
        xy, d = su.project(p[None])
        xy = xy[0]
        if camera.projection == "perspective" and not d[0] > near:
            # behind the camera: on the border, in the direction it lies in
            v = view[:3, :3] @ p + view[:3, 3]
            direction = np.array([v[0], -v[1] / su.pixel_aspect])
            if not np.linalg.norm(direction) > 0:
                out.append(None)
                continue
            xy = centre + direction / np.abs(direction).max() * max(width, height)
        offset = xy - centre
        half = np.maximum(centre - 0.5 - margin, 0.0)
        over = np.max(np.abs(offset) / np.where(half > 0, half, 1.0))
        out.append(centre + offset / over if over > 1.0 else xy)
    return out


def normal_image(scene: Scene, vis: Visibility) -> np.ndarray:
    """(H, W, 3) world-space unit normal the shading model uses at each pixel (0: none)."""
    rm, face = vis.rm, vis.face
    out = np.zeros(face.shape + (3,), np.float64)
    cov = face >= 0
    f = face[cov]
    if scene.settings.shading == "flat":
        n = rm.face_normal[f]
    else:
        b = vis.bary[cov].astype(np.float64)
        tri = rm.triangles[f]
        n = (b[:, :, None] * rm.normals[tri]).sum(axis=1)
    out[cov] = normal_to_world(vis.m, n)
    return out


def depth_image(depth: np.ndarray) -> np.ndarray:
    """Grey ramp of the depth buffer: 1 at the nearest, 0.2 at the farthest visible point."""
    fin = np.isfinite(depth)
    out = np.zeros(depth.shape + (3,), np.float32)
    if fin.any():
        lo, hi = float(depth[fin].min()), float(depth[fin].max())
        t = (depth[fin] - lo) / (hi - lo) if hi > lo else np.zeros(int(fin.sum()))
        out[fin] = (1.0 - 0.8 * t)[:, None]
    return out


def apply(frame: Frame, shows, *args, time: float | None = None) -> Frame:
    """``frame`` with the overlays ``shows`` drawn on it: ``apply(frame, shows)``.

    Everything comes from the frame: its visibility buffer and its
    :class:`~termshade.pipeline.Setup` (camera, transforms, lights, time). The
    older form ``apply(frame, scene, shows, time=t)``, ``frame`` a render of
    ``scene`` at ``t``, is still accepted; it takes the transforms from ``scene``.

    ``depth`` and ``normal-colors`` replace the picture; ``normals`` and
    ``light`` are drawn over it (normals first, the light on top).
    """
    if isinstance(shows, Scene):  # the older form apply(frame, scene, shows, time=t)
        if len(args) != 1:
            raise TypeError("apply(frame, scene, shows, time=t): shows missing")
        su = pipeline.setup(
            shows, frame.width, frame.height, frame.pixel_aspect, 0.0 if time is None else time
        )
        shows = args[0]
    elif args or time is not None:
        raise TypeError(
            "apply(frame, shows) takes the time from the frame; with a scene: "
            "apply(frame, scene, shows, time=t)"
        )
    elif frame.setup is None:
        raise ValueError(
            "apply(frame, shows): the frame has no setup (not made by "
            "termshade.render); pass the scene: apply(frame, scene, shows)"
        )
    else:
        su = frame.setup
    return _drawn(frame, su, shows)


def _drawn(frame: Frame, su: Setup, shows) -> Frame:
    shows = [shows] if isinstance(shows, str) else list(shows or ())
    unknown = [s for s in shows if s not in SHOWS]
    if unknown:
        raise ValueError(f"unknown overlay {unknown[0]!r}; expected one of {SHOWS}")
    w, h = frame.width, frame.height
    color = frame.color.copy()
    mask = frame.mask.copy()
    if "normal-colors" in shows:
        vis = frame.surface if frame.setup is not None else pipeline.triangle_buffer(su)
        color = ((normal_image(su.scene, vis) + 1.0) * 0.5).astype(np.float32)
        color[vis.face < 0] = 0.0
    if "depth" in shows:
        color = depth_image(frame.depth)
    if "normals" in shows:
        start, end, front = segments_of(su)
        a, da = su.project(start)
        b, db = su.project(end)
        near = su.camera.near
        ok = (
            (da > near) & (db > near)
            if su.camera.projection == "perspective"
            else np.ones(len(da), bool)
        )
        ok &= np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1)
        order = np.argsort(front, kind="stable")  # hidden ones first, front ones on top
        dense = len(order) > 300  # many normals: the hidden ones only clutter
        drawn = order[ok[order] & (front[order] | (not dense))]
        if dense:  # one normal per cell of a grid, so that they read as lines
            drawn = spread(drawn, a, max(4.0, min(w, h) / 40.0))
        _lines(
            color,
            mask,
            a[drawn],
            b[drawn],
            np.where(front[drawn, None], NORMAL_COLOR, HIDDEN_COLOR).astype(np.float32),
        )
        if not dense:
            for i in drawn[front[drawn]]:
                _marker(color, mask, a[i], ROOT_COLOR, 0)
    if "light" in shows:
        radius = marker_radius(w, h)
        for xy in markers_of(su):
            if xy is not None:
                _marker(color, mask, xy, LIGHT_COLOR, radius)
    return replace(frame, color=color, mask=mask)


def render_with(
    scene: Scene, width: int, height: int, shows, *, time: float = 0.0, pixel_aspect: float = 1.0
) -> Frame:
    """:func:`termshade.render` and then :func:`apply`."""
    frame = render(scene, width, height, time=time, pixel_aspect=pixel_aspect)
    return apply(frame, shows) if shows else frame
