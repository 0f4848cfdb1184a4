"""The default camera: frame the model so that its projected bounds fill the image.

A :class:`~termshade.scene.Camera` whose ``position`` is None is *framed*:
:func:`framed` turns it into an ordinary look-at camera for one image size
(``width`` x ``height`` pixels of display aspect ``pixel_aspect``) before
anything is drawn. The framed camera looks along ``camera.direction`` (default
(0, 0, -1): from +z, like the old fixed camera at (0, 0, 3.5)) with
``camera.up``, and is placed so that

* perspective: every vertex has ``|x_ndc|, |y_ndc| <= FILL`` with equality on
  the binding side (the camera's distance along the viewing direction), and the
  centre of the projected bounds is at the image centre (its sideways offset);
* orthographic: the view height is the smallest for which the same holds, and
  the view is centred on the bounds.

``camera.zoom`` then scales the camera's distance to the model's centre
(perspective) or the view height (orthographic). When ``camera.fit`` is set (the
viewer's start direction), the distance is the one that frames the model seen
from ``fit`` -- so orbiting does not change the model's size -- but never less
than the one at which it would fill :data:`FILL_MAX` seen from ``direction``.

Coordinate space of the computation: *aligned* world coordinates, the world
rotated so that the camera looks down -z (rows u, v, w of :func:`basis`, as
:func:`termshade.camera.look_at` builds them). A camera at aligned (cx, cy, cz)
sees the aligned point (x, y, z) at depth ``d = cz - z`` and
``x_ndc = sx (x - cx) / d`` (perspective), ``x_ndc = sx (x - cx)`` (orthographic).

Only the model's unique used vertices enter (the extreme points of a mesh are
vertices); they are cached per mesh, their aligned coordinates per model
placement and direction, and the framed camera per image size. Each framed
camera is also noted (:func:`new_notes`), so that a front end can keep it with
the mesh's kept copy and hand it back on the next run (:func:`take_notes`).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import replace

import numpy as np

from termshade.camera import unit
from termshade.errors import SceneError
from termshade.geometry import RenderMesh
from termshade.scene import Camera, Scene, Vec3, vec3
from termshade.transform import model_matrix

FILL = 0.875
"""Fraction of the image's half-width or half-height the projected bounds reach."""
FILL_MAX = 0.95
"""While orbiting (``camera.fit``), the camera backs off before the model exceeds this."""

_CACHE_SIZE = 64


def is_framed(camera: Camera) -> bool:
    """Whether ``camera`` is framed automatically (its ``position`` is None)."""
    return camera.position is None


def basis(direction, up) -> np.ndarray:
    """Rows u, v, w (right, up, towards the viewer) of a camera looking along
    ``direction``, shape (3, 3), float64: the world-to-aligned rotation."""
    w = -unit(np.asarray(direction, np.float64))
    if not np.any(w):
        raise SceneError("camera.direction: must not be zero")
    up = np.asarray(up, np.float64)
    u = np.cross(up, w)
    if not np.linalg.norm(u) > 1e-12 * np.linalg.norm(up):
        raise SceneError("camera.up: parallel to the viewing direction")
    u = unit(u)
    return np.stack([u, np.cross(w, u), w])


_POINTS: weakref.WeakKeyDictionary[RenderMesh, np.ndarray] = weakref.WeakKeyDictionary()


def vertex_columns(rm: RenderMesh) -> np.ndarray:
    """The vertices the triangles use, as columns x, y, z: shape (3, N), float64.

    Shading vertices repeat a file vertex once per distinct normal (any copy
    has the same position, and a repeat changes no extreme); when they repeat
    it much (a file with a normal per face corner), each file vertex is kept once.
    """
    found = _POINTS.get(rm)
    if found is None:
        positions = rm.positions
        if len(rm.vertex) and len(rm.vertex) > 1.25 * (int(rm.vertex.max()) + 1):
            index = np.full(int(rm.vertex.max()) + 1, -1, np.int64)
            index[rm.vertex] = np.arange(len(rm.vertex))
            positions = positions[index[index >= 0]]
        found = np.ascontiguousarray(np.asarray(positions, np.float64).T)
        found.flags.writeable = False
        _POINTS[rm] = found
    return found


_ALIGNED: weakref.WeakKeyDictionary[RenderMesh, dict] = weakref.WeakKeyDictionary()


def _cached(store: weakref.WeakKeyDictionary, rm: RenderMesh, key, make):
    try:
        hash(key)
    except TypeError:  # a spec built by hand with lists in it
        return make()
    per_mesh = store.setdefault(rm, {})
    found = per_mesh.get(key)
    if found is None:
        if len(per_mesh) >= _CACHE_SIZE:
            per_mesh.clear()
        found = per_mesh[key] = make()
    return found


def _affine_columns(a: np.ndarray, t: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``a @ p + t[:, None]`` for columns p (3, N), as three scaled sums (a BLAS
    product with an inner size of 3 is slower)."""
    out = np.empty_like(p)
    tmp = np.empty(p.shape[1])
    for k in range(3):
        np.multiply(p[0], a[k, 0], out=out[k])
        out[k] += t[k]
        for j in (1, 2):
            np.multiply(p[j], a[k, j], out=tmp)
            out[k] += tmp
    return out


def aligned(scene: Scene, rm: RenderMesh, direction) -> tuple[np.ndarray, np.ndarray, float]:
    """The model's vertices in aligned coordinates for ``direction``.

    Returns
    -------
    q : ndarray, shape (3, N), float64
        Rows x, y, z of the aligned coordinates (read-only).
    rot : ndarray, shape (3, 3)
        World to aligned rotation (:func:`basis`).
    centre_z : float
        Aligned z of the model's centre (its bounding-box centre in the world).
    """

    def make():
        rot = basis(direction, scene.camera.up)
        m = model_matrix(scene.model, rm)
        a = rot @ m[:3, :3]
        t = rot @ m[:3, 3]
        q = _affine_columns(a, t, vertex_columns(rm))
        q.flags.writeable = False
        return q, rot, float(a[2] @ rm.center + t[2])

    key = (scene.model, tuple(direction), tuple(scene.camera.up))
    return _cached(_ALIGNED, rm, key, make)


def _axis_fit(lateral: np.ndarray, z: np.ndarray, t: float) -> tuple[float, float]:
    """(c, cz) of the nearest camera whose planes ``|lateral - c| = t (cz - z)`` hold
    every point and touch one on each side: ``c + t cz = max(lateral + t z)`` and
    ``-c + t cz = max(-lateral + t z)``."""
    tz = np.multiply(z, t)
    buf = np.empty_like(tz)
    a = float(np.add(tz, lateral, out=buf).max())
    b = float(np.subtract(tz, lateral, out=buf).max())
    return (a - b) / 2.0, (a + b) / (2.0 * t)


def _plane_fit(q: np.ndarray, tx: float, ty: float) -> tuple[float, float, float]:
    """The nearest camera (cz) whose frustum ``|x - cx| <= tx (cz - z)``,
    ``|y - cy| <= ty (cz - z)`` holds every point, touching on the binding side
    (:func:`_axis_fit` per axis; the larger of the two depths binds).

    Returns
    -------
    cx, cy, cz : float
        cx (cy) is exact for the x (y) axis at its own depth only.
    """
    (cx, czx), (cy, czy) = _axis_fit(q[0], q[2], tx), _axis_fit(q[1], q[2], ty)
    return cx, cy, max(czx, czy)


def centre_offset(lateral: np.ndarray, inv_depth: np.ndarray, start: float) -> float:
    """The sideways camera offset c at which the points' projections
    ``(lateral - c) / depth`` reach as far on both sides: max = -min.

    ``f(c) = max + min`` falls strictly with c (every term does), is >= 0 at
    ``min(lateral)`` and <= 0 at ``max(lateral)``: Newton's step on the two
    active points, kept inside that bracket (a bisection step when it leaves it).

    Parameters
    ----------
    lateral, inv_depth : ndarray, shape (N,), float64
        Aligned x (or y) of the points and ``1 / (cz - z)`` (> 0).
    start : float
    """
    lo, hi = float(lateral.min()), float(lateral.max())
    c = min(max(start, lo), hi)
    g = np.empty_like(lateral)
    for _ in range(60):
        np.subtract(lateral, c, out=g)
        g *= inv_depth
        i, j = int(np.argmax(g)), int(np.argmin(g))
        f = float(g[i] + g[j])
        if abs(f) <= 1e-13 * (abs(float(g[i])) + abs(float(g[j]))) or not hi > lo:
            break
        if f > 0:
            lo = c
        else:
            hi = c
        step = c + f / float(inv_depth[i] + inv_depth[j])
        c = step if lo < step < hi else 0.5 * (lo + hi)
    return c


_FIT: weakref.WeakKeyDictionary[RenderMesh, dict] = weakref.WeakKeyDictionary()


def _fit_distance(scene: Scene, rm: RenderMesh, fit: Vec3, tx: float, ty: float) -> float:
    """Distance from the model's centre of the camera that frames it seen from
    ``fit`` (the camera's; cached: the viewer asks for it at every orbit step)."""

    def make():
        qf, _, centre_f = aligned(scene, rm, fit)
        return _plane_fit(qf, tx, ty)[2] - centre_f

    key = (scene.model, tuple(fit), tuple(scene.camera.up), tx, ty)
    return _cached(_FIT, rm, key, make)


def _perspective(scene: Scene, rm: RenderMesh, display_aspect: float) -> tuple:
    """(aligned points, rotation, cx, cy, cz) of the framed perspective camera."""
    camera = scene.camera
    tan_y = math.tan(math.radians(camera.fov) / 2.0)
    ty, tx = FILL * tan_y, FILL * tan_y * display_aspect
    q, rot, centre_z = aligned(scene, rm, camera.direction)
    if q.shape[1] == 0:
        return q, rot, 0.0, 0.0, centre_z + 3.5
    cx, cy, cz = _plane_fit(q, tx, ty)
    dist = cz - centre_z
    if camera.fit is not None and tuple(camera.fit) != tuple(camera.direction):
        guard = _plane_fit(q, tx * FILL_MAX / FILL, ty * FILL_MAX / FILL)[2] - centre_z
        dist = max(_fit_distance(scene, rm, camera.fit, tx, ty), guard)
    if not dist > 0 or not math.isfinite(dist):  # no extent: a point or a line along w
        dist = 3.5 * max(float(np.ptp(q[2])), 1.0)
    dist *= camera.zoom
    cz = centre_z + dist
    depth = np.subtract(cz, q[2])
    if depth.min() > 0:  # in front of the camera: centre the bounds on both axes
        inv = np.divide(1.0, depth, out=depth)
        cx = centre_offset(q[0], inv, cx)
        cy = centre_offset(q[1], inv, cy)
    return q, rot, cx, cy, cz


def _orthographic(scene: Scene, rm: RenderMesh, display_aspect: float) -> tuple:
    """(aligned points, rotation, cx, cy, cz, view height) of the framed orthographic camera."""
    camera = scene.camera
    q, rot, centre_z = aligned(scene, rm, camera.direction)
    if q.shape[1] == 0:
        return q, rot, 0.0, 0.0, centre_z + 3.5, camera.height

    def height_for(points: np.ndarray, fill: float) -> float:
        ex, ey = np.ptp(points[0]) / 2.0, np.ptp(points[1]) / 2.0
        return max(2.0 * ey / fill, 2.0 * ex / (fill * display_aspect))

    height = height_for(q, FILL)
    if camera.fit is not None and tuple(camera.fit) != tuple(camera.direction):
        qf = aligned(scene, rm, camera.fit)[0]
        height = max(height_for(qf, FILL), height_for(q, FILL_MAX))
    if not height > 0 or not math.isfinite(height):
        height = camera.height
    height *= camera.zoom
    lo, hi = q.min(axis=1), q.max(axis=1)
    cz = float(hi[2]) + camera.near + max(height, float(hi[2] - lo[2]))
    return q, rot, float(lo[0] + hi[0]) / 2.0, float(lo[1] + hi[1]) / 2.0, cz, height


SIZE_RANGE = (1e-100, 1e100)
"""World sizes (radius) of a model the framing handles; outside (only without
``normalize``) the camera stays at :func:`fixed_camera`."""


def fixed_camera(camera: Camera) -> Camera:
    """The unframed default: 3.5 from the origin, looking along ``direction`` at it."""
    back = -unit(np.asarray(camera.direction, np.float64))
    if not np.any(back):
        raise SceneError("camera.direction: must not be zero")
    return replace(camera, position=vec3(3.5 * back), target=(0.0, 0.0, 0.0))


def world_size(scene: Scene, rm: RenderMesh) -> float:
    """Radius of the model in world units (its farthest vertex from its centre)."""
    m = model_matrix(scene.model, rm)
    column = m[:3, 0]
    big = float(np.abs(column).max())
    return big * float(np.linalg.norm(column / big)) * rm.radius if big > 0 else 0.0


def _framed_camera(
    scene: Scene, rm: RenderMesh, width: int, height: int, pixel_aspect: float
) -> Camera:
    camera = scene.camera
    size = world_size(scene, rm)
    if not SIZE_RANGE[0] <= size <= SIZE_RANGE[1]:
        return fixed_camera(camera)
    display_aspect = max(width, 1) / (max(height, 1) * pixel_aspect)
    if camera.projection == "perspective":
        q, rot, cx, cy, cz = _perspective(scene, rm, display_aspect)
        view_height = camera.height
    else:
        q, rot, cx, cy, cz, view_height = _orthographic(scene, rm, display_aspect)
    position = rot.T @ np.array([cx, cy, cz])
    near, far = camera.near, camera.far
    if q.shape[1]:
        depth = cz - q[2]
        nearest, farthest = float(depth.min()), float(depth.max())
        if nearest > 0 and nearest <= near:  # a model smaller than the near distance
            near = nearest / 2.0
        if farthest >= far:  # a model larger than the far distance
            far = math.nextafter(farthest * 1.01, math.inf)
    centre_z = aligned(scene, rm, camera.direction)[2]
    reach = cz - centre_z if cz - centre_z > 0 else 1.0
    target = position - reach * rot[2]
    values = np.concatenate([position, target, [view_height, near, far]])
    if not np.isfinite(values).all() or not reach > 1e-9 * np.abs(position).max():
        return fixed_camera(camera)  # a model far off the origin, tiny for its distance
    return replace(
        camera,
        position=vec3(position),
        target=vec3(target),
        up=vec3(rot[1]),
        height=float(view_height),
        near=float(near),
        far=float(far),
    )


_FRAMED: weakref.WeakKeyDictionary[RenderMesh, dict] = weakref.WeakKeyDictionary()


def framed(scene: Scene, width: int, height: int, pixel_aspect: float = 1.0) -> Scene:
    """``scene`` with its camera framed for a ``width`` x ``height`` image.

    A scene whose camera has a position is returned as it is.

    Parameters
    ----------
    scene : Scene
        With its mesh loaded.
    width, height : int
        Image size in pixels.
    pixel_aspect : float
        Displayed height / width of a pixel (2.0 for a terminal cell).
    """
    if not is_framed(scene.camera):
        return scene
    if scene.mesh is None:
        raise SceneError("scene has no mesh (use termshade.load_scene or make_scene)")
    from termshade.pipeline import cached_render_mesh

    rm = cached_render_mesh(scene.mesh, scene.model.crease_angle)
    key = (scene.model, scene.camera, int(width), int(height), float(pixel_aspect))

    def make() -> Camera:
        text = _note_key("framed", key)
        note = _noted(rm, text)
        if note is not None:
            found = _camera_of_note(scene.camera, note)
            if found is not None:
                return found
        camera = _framed_camera(scene, rm, width, height, pixel_aspect)
        _note(rm, text, _note_of_camera(camera))
        return camera

    return replace(scene, camera=_cached(_FRAMED, rm, key, make))


def fitted_height(
    scene: Scene, width: int, max_height: int, pixel_aspect: float = 1.0, step: int = 1
) -> int:
    """The image height (a multiple of ``step``, at most ``max_height``) that a
    framed ``width``-pixel-wide picture of ``scene`` needs: the smallest at which
    the width binds, so the model fills the width and its height plus the
    margin; ``max_height`` when even there the height binds.

    A scene with a fixed camera gets ``max_height``.
    """
    step = max(int(step), 1)
    steps = max(int(max_height) // step, 1)
    if not is_framed(scene.camera) or width <= 0 or scene.mesh is None:
        return steps * step
    from termshade.pipeline import cached_render_mesh

    rm = cached_render_mesh(scene.mesh, scene.model.crease_angle)
    key = (scene.model, scene.camera, int(width), steps, step, float(pixel_aspect))

    def make() -> int:
        text = _note_key("fitted", key)
        note = _noted(rm, text)
        if note is not None and len(note) == 1 and type(note[0]) is int and note[0] >= 0:
            return note[0]
        rows = _fitted_height(scene, rm, width, steps, step, pixel_aspect)
        _note(rm, text, [rows])
        return rows

    # kept per mesh, as framed's cameras: the viewer's compare panels ask each frame
    return _cached(_FITTED, rm, key, make)


_FITTED: weakref.WeakKeyDictionary[RenderMesh, dict] = weakref.WeakKeyDictionary()


def _fitted_height(
    scene: Scene, rm: RenderMesh, width: int, steps: int, step: int, pixel_aspect: float
) -> int:
    """:func:`fitted_height` of a framed scene whose mesh is ``rm``: ``steps`` rows of
    ``step`` pixels at most."""
    if not SIZE_RANGE[0] <= world_size(scene, rm) <= SIZE_RANGE[1]:
        return steps * step
    q = aligned(scene, rm, scene.camera.direction)[0]
    if q.shape[1] == 0:
        return steps * step
    camera = scene.camera
    if camera.projection == "perspective":
        tan_y = math.tan(math.radians(camera.fov) / 2.0)
        depth_y = _axis_fit(q[1], q[2], FILL * tan_y)[1]

        def width_binds(k: int) -> bool:  # the camera's distance is the x axis's
            aspect = width / (k * step * pixel_aspect)
            return _axis_fit(q[0], q[2], FILL * tan_y * aspect)[1] >= depth_y
    else:
        half_x, half_y = float(np.ptp(q[0])) / 2.0, float(np.ptp(q[1])) / 2.0

        def width_binds(k: int) -> bool:  # view height 2 e_x / (F a) >= 2 e_y / F
            return half_x * k * step * pixel_aspect >= half_y * width

    if not width_binds(steps):
        return steps * step
    lo, hi = 0, steps  # width_binds(hi); the height shrinks while it still does
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if width_binds(mid):
            hi = mid
        else:
            lo = mid
    return hi * step


# ---------------------------------------------------------------- notes kept between runs
#
# A framed camera costs passes over every vertex (the 1.1 M-triangle scan: 20-40 ms of its
# first frame, most of it the first touch of the aligned copy). Each framing made is also
# written down as a *note*: a list of numbers under the text ``kind:repr(key)``, which is
# exact (a float's repr reads back as the same float, and the key's dataclasses show every
# field). A front end keeps a mesh's notes beside its kept copy (termshade.io.meshcache:
# tied to the file's stamp and the code's key) and hands them back on the next run
# (:func:`take_notes`), where the same framing is then read instead of computed.

NOTES_MAX = 64
"""Notes kept per mesh, the most recent."""

_NOTES: weakref.WeakKeyDictionary[RenderMesh, dict[str, list]] = weakref.WeakKeyDictionary()
_CHANGED: weakref.WeakSet[RenderMesh] = weakref.WeakSet()


def _note_key(kind: str, key: tuple) -> str | None:
    try:
        hash(key)
    except TypeError:  # a spec built by hand with lists in it: not kept
        return None
    return f"{kind}:{key!r}"


def _noted(rm: RenderMesh, text: str | None) -> list | None:
    """The note of ``rm`` under ``text`` (:func:`_note_key`), or None."""
    notes = _NOTES.get(rm)
    found = None if text is None or notes is None else notes.get(text)
    return found if isinstance(found, list) else None


def _note(rm: RenderMesh, text: str | None, value: list | None) -> None:
    if text is None or value is None:
        return
    notes = _NOTES.setdefault(rm, {})
    notes.pop(text, None)
    notes[text] = value
    while len(notes) > NOTES_MAX:
        del notes[next(iter(notes))]
    _CHANGED.add(rm)


def _note_of_camera(camera: Camera) -> list | None:
    """The framed camera's own numbers (position, target, up, height, near, far), or None
    when one is not a float (an ``up`` given as integers: then nothing is noted)."""
    assert camera.position is not None
    values = [*camera.position, *camera.target, *camera.up, camera.height, camera.near]
    values.append(camera.far)
    return values if all(type(v) is float for v in values) else None


def _camera_of_note(camera: Camera, note: list) -> Camera | None:
    """``camera`` framed as ``note`` says, or None for a note that is not one."""
    if len(note) != 12 or not all(type(v) is float for v in note):
        return None
    p, t, u = tuple(note[0:3]), tuple(note[3:6]), tuple(note[6:9])
    return replace(camera, position=p, target=t, up=u, height=note[9], near=note[10], far=note[11])


def take_notes(rm: RenderMesh, notes: object) -> None:
    """Framings kept from an earlier run of the same mesh and code (``notes`` as
    :func:`new_notes` gave them; anything else is ignored). Notes made in this process
    win over them."""
    if not isinstance(notes, dict):
        return
    kept = {k: v for k, v in notes.items() if isinstance(k, str) and isinstance(v, list)}
    mine = _NOTES.get(rm, {})
    merged = {k: v for k, v in kept.items() if k not in mine}
    merged.update(mine)
    _NOTES[rm] = dict(list(merged.items())[-NOTES_MAX:])


def new_notes(rm: RenderMesh) -> dict[str, list] | None:
    """All notes of ``rm`` when one was made since the last call (to keep them), else None."""
    if rm not in _CHANGED:
        return None
    _CHANGED.discard(rm)
    return dict(_NOTES.get(rm, {}))


def projected_extent(
    scene: Scene, width: int, height: int, pixel_aspect: float = 1.0
) -> tuple[float, float]:
    """Largest ``|x_ndc|`` and ``|y_ndc|`` of the model's vertices in front of the
    camera of ``scene`` framed for this image size."""
    from termshade import camera as cam
    from termshade.pipeline import cached_render_mesh, scene_mesh

    scene = framed(scene, width, height, pixel_aspect)
    rm = cached_render_mesh(scene_mesh(scene), scene.model.crease_angle)
    c = scene.camera
    mv = cam.look_at(c.position, c.target, c.up) @ model_matrix(scene.model, rm)
    proj = cam.projection(c, max(width, 1), max(height, 1), pixel_aspect)
    v = _affine_columns(mv[:3, :3], mv[:3, 3], vertex_columns(rm))
    d = -v[2]
    keep = d > c.near if proj.perspective else np.ones(len(d), bool)
    if not keep.any():
        return 0.0, 0.0
    w = d[keep] if proj.perspective else 1.0
    return (
        float(np.max(np.abs(proj.sx * v[0, keep] / w))),
        float(np.max(np.abs(proj.sy * v[1, keep] / w))),
    )
