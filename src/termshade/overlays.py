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

Everything here is pure Python/NumPy glue around the kernels: the
visibility buffer is :func:`termshade.pipeline.visibility`, the one
:func:`termshade.pipeline.render` shades.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from termshade import camera as cam
from termshade.framing import framed
from termshade.pipeline import Frame, Visibility, cached_render_mesh, render
from termshade.pipeline import visibility as render_visibility
from termshade.scene import Scene
from termshade.transform import light_at, model_matrix

SHOWS = ("normals", "light", "depth", "normal-colors")

NORMAL_COLOR = np.array([1.0, 0.9, 0.1], np.float32)   # front-face normals
HIDDEN_COLOR = np.array([0.35, 0.3, 0.1], np.float32)  # normals of back faces
ROOT_COLOR = np.array([1.0, 0.2, 0.2], np.float32)     # the point a normal starts from
LIGHT_COLOR = np.array([1.0, 1.0, 0.6], np.float32)


def visibility(scene: Scene, width: int, height: int, pixel_aspect: float = 1.0) -> Visibility:
    """The visibility buffer :func:`termshade.render` builds, of the triangles in every mode."""
    return render_visibility(scene, width, height, pixel_aspect, triangles=True)


def to_world(m: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Object-space points (..., 3) to world space."""
    return np.asarray(p, np.float64) @ m[:3, :3].T + m[:3, 3]


def normal_to_world(m: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Object-space unit normals (..., 3) to unit world normals (M is a similarity)."""
    w = np.asarray(n, np.float64) @ m[:3, :3].T
    length = np.linalg.norm(w, axis=-1, keepdims=True)
    return np.where(length > 0, w / np.where(length > 0, length, 1.0), 0.0)


def project(scene: Scene, points: np.ndarray, width: int, height: int,
            pixel_aspect: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """World points (N, 3) to screen pixels as the rasteriser maps them.

    Returns
    -------
    xy : (N, 2) float64, pixel coordinates (pixel (i, j) has its centre at i + .5, j + .5)
    depth : (N,) float64, eye depth (<= near: behind the camera or too close)
    """
    scene = framed(scene, width, height, pixel_aspect)
    view = cam.look_at(scene.camera.position, scene.camera.target, scene.camera.up)
    proj = cam.projection(scene.camera, max(width, 1), max(height, 1), pixel_aspect)
    pts = np.asarray(points, np.float64).reshape(-1, 3)
    v = pts @ view[:3, :3].T + view[:3, 3]
    d = -v[:, 2]
    w = np.where(d > 0, d, np.nan) if proj.perspective else np.ones(len(d))
    x = (proj.sx * v[:, 0] / w + 1.0) * 0.5 * width
    y = (1.0 - proj.sy * v[:, 1] / w) * 0.5 * height
    return np.stack([x, y], axis=1), d


def hedgehog(scene: Scene, length: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The normals the shading model uses, as world-space segments.

    Flat shading: one per valid triangle, from its centroid along the face
    normal. Gouraud and Phong: one per shading vertex along its vertex
    normal. ``length`` is in world units (default: 0.25, shorter for more
    than 200 normals).

    Returns
    -------
    start, end : (N, 3) float64
    front : (N,) bool -- the segment belongs to a front face (for a vertex:
        to at least one front face); a framed camera is framed for the scene's
    ``[image]`` size
    """
    scene = framed(scene, scene.width, scene.height)
    rm = cached_render_mesh(scene.mesh, scene.model.crease_angle)
    m = model_matrix(scene.model, rm)
    world = to_world(m, rm.positions)
    tris = rm.triangles
    p1, p2, p3 = world[tris[:, 0]], world[tris[:, 1]], world[tris[:, 2]]
    nprime = np.cross(p3 - p2, p1 - p2)
    if scene.camera.projection == "perspective":
        eye = np.asarray(scene.camera.position, np.float64)
        facing = np.ones(len(tris), bool)
        for p in (p1, p2, p3):
            facing &= ((eye - p) * nprime).sum(axis=1) > 0
    else:
        facing = (-cam.view_direction(scene.camera) * nprime).sum(axis=1) > 0
    facing &= rm.valid
    if scene.settings.shading == "flat":
        keep = rm.valid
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


def _line(img: np.ndarray, mask: np.ndarray, a: np.ndarray, b: np.ndarray,
          color: np.ndarray) -> None:
    """Draw a 1-pixel line between pixel-space points a and b (DDA, clipped to the image)."""
    h, w = mask.shape
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        return
    steps = int(min(max(abs(b[0] - a[0]), abs(b[1] - a[1]), 1.0), 4 * (w + h))) + 1
    t = np.linspace(0.0, 1.0, steps + 1)
    xs = np.floor(a[0] + (b[0] - a[0]) * t).astype(np.int64)
    ys = np.floor(a[1] + (b[1] - a[1]) * t).astype(np.int64)
    ok = (xs >= 0) & (xs < w) & (ys >= 0) & (ys < h)
    img[ys[ok], xs[ok]] = color
    mask[ys[ok], xs[ok]] = True


def _marker(img: np.ndarray, mask: np.ndarray, xy: np.ndarray, color: np.ndarray,
            radius: int) -> None:
    """A filled disc with a cross through it, centred on pixel-space ``xy``."""
    h, w = mask.shape
    cx, cy = int(math.floor(xy[0])), int(math.floor(xy[1]))
    for dy in range(-radius, radius + 1):
        for dx in range(-radius, radius + 1):
            x, y = cx + dx, cy + dy
            if 0 <= x < w and 0 <= y < h and (dx * dx + dy * dy <= radius * radius
                                               or dx == 0 or dy == 0):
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


def light_screen(scene: Scene, width: int, height: int, pixel_aspect: float = 1.0,
                 time: float = 0.0) -> list[np.ndarray | None]:
    """Pixel position of each light's marker, pulled onto the image's border when
    it is outside; None when it is behind the camera."""
    scene = framed(scene, width, height, pixel_aspect)
    out: list[np.ndarray | None] = []
    near = scene.camera.near
    view = cam.look_at(scene.camera.position, scene.camera.target, scene.camera.up)
    centre = np.array([width / 2.0, height / 2.0])
    for _, p in light_points(scene, time):
        xy, d = project(scene, p[None], width, height, pixel_aspect)
        xy = xy[0]
        if scene.camera.projection == "perspective" and not d[0] > near:
            # behind the camera: on the border, in the direction it lies in
            v = view[:3, :3] @ p + view[:3, 3]
            direction = np.array([v[0], -v[1] / pixel_aspect])
            if not np.linalg.norm(direction) > 0:
                out.append(None)
                continue
            xy = centre + direction / np.abs(direction).max() * max(width, height)
        offset = xy - centre
        half = np.maximum(centre - 0.5, 0.0)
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


def apply(frame: Frame, scene: Scene, shows, *, time: float = 0.0) -> Frame:
    """``frame`` (a render of ``scene`` at ``time``) with the overlays ``shows`` drawn on it.

    ``depth`` and ``normal-colors`` replace the picture; ``normals`` and
    ``light`` are drawn over it (normals first, the light on top).
    """
    shows = [shows] if isinstance(shows, str) else list(shows or ())
    unknown = [s for s in shows if s not in SHOWS]
    if unknown:
        raise ValueError(f"unknown overlay {unknown[0]!r}; expected one of {SHOWS}")
    w, h, aspect = frame.width, frame.height, frame.pixel_aspect
    scene = framed(scene, w, h, aspect)  # the camera the frame was rendered with
    color = frame.color.copy()
    mask = frame.mask.copy()
    if "normal-colors" in shows:
        vis = visibility(scene, w, h, aspect)
        color = ((normal_image(scene, vis) + 1.0) * 0.5).astype(np.float32)
        color[vis.face < 0] = 0.0
    if "depth" in shows:
        color = depth_image(frame.depth)
    if "normals" in shows:
        start, end, front = hedgehog(scene)
        a, da = project(scene, start, w, h, aspect)
        b, db = project(scene, end, w, h, aspect)
        ok = (da > scene.camera.near) & (db > scene.camera.near) \
            if scene.camera.projection == "perspective" else np.ones(len(da), bool)
        order = np.argsort(front, kind="stable")  # hidden ones first, front ones on top
        dense = len(order) > 300  # many normals: the hidden ones only clutter
        for i in order:
            if dense and not front[i]:
                continue
            if ok[i]:
                _line(color, mask, a[i], b[i], NORMAL_COLOR if front[i] else HIDDEN_COLOR)
        for i in order:
            if ok[i] and front[i] and not dense:
                _marker(color, mask, a[i], ROOT_COLOR, 0)
    if "light" in shows:
        radius = max(1, min(w, h) // 60)
        for xy in light_screen(scene, w, h, aspect, time):
            if xy is not None:
                _marker(color, mask, xy, LIGHT_COLOR, radius)
    return replace(frame, color=color, mask=mask)


def render_with(scene: Scene, width: int, height: int, shows, *, time: float = 0.0,
                pixel_aspect: float = 1.0) -> Frame:
    """:func:`termshade.render` and then :func:`apply`."""
    frame = render(scene, width, height, time=time, pixel_aspect=pixel_aspect)
    return apply(frame, scene, shows, time=time) if shows else frame
