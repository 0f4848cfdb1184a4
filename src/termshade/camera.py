"""Camera matrices: look-at view and the projection to clip space.

Coordinate spaces: world (right-handed, y up) -> view (camera at the origin,
looking down -z, y up) -> clip (x, y scaled so the image spans [-w, w]) ->
screen (pixels, origin top left, y down).
"""

from __future__ import annotations

import math

import numpy as np

from termshade.classcache import dataclass
from termshade.errors import SceneError
from termshade.scene import Camera


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _norm(a) -> float:
    return math.hypot(a[0], a[1], a[2])  # no overflow of the squares (|a| up to 1e308)


def look_at(eye, target, up) -> np.ndarray:
    """The world-to-view matrix of a camera at ``eye`` looking at ``target``.

    Parameters
    ----------
    eye, target, up : sequence of 3 float

    Returns
    -------
    ndarray, shape (4, 4), float64
        Rigid transform; the camera looks down -z in view space.
    """
    eye, target, up = (tuple(float(x) for x in a) for a in (eye, target, up))
    back = _sub(eye, target)  # w: from the target towards the eye
    length = _norm(back)
    if not length > 0:
        raise SceneError("camera.target: equals camera.position")
    w = tuple(x / length for x in back)
    u = _cross(up, w)
    if not _norm(u) > 1e-12 * _norm(up):
        raise SceneError("camera.up: parallel to the viewing direction")
    u = tuple(x / _norm(u) for x in u)
    v = _cross(w, u)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = u, v, w
    m[:3, 3] = -m[:3, :3] @ np.array(eye)
    return m


@dataclass(frozen=True)
class Projection:
    """Projection parameters for the kernels.

    Perspective: ``x_clip = sx * x_view``, ``y_clip = sy * y_view``,
    ``w = -z_view``. Orthographic: same scales, ``w = 1``. In both, the
    eye depth ``d = -z_view`` is kept for depth testing and near clipping.
    """

    perspective: bool
    sx: float
    sy: float
    near: float
    far: float


def projection(camera: Camera, width: int, height: int, pixel_aspect: float = 1.0) -> Projection:
    """Projection for an image of ``width`` x ``height`` pixels.

    Parameters
    ----------
    pixel_aspect : float
        Displayed height / width of one pixel (2.0 for a terminal cell), so
        that the picture is undistorted on the display.
    """
    display_aspect = (width * 1.0) / (height * pixel_aspect)
    if camera.projection == "perspective":
        sy = 1.0 / math.tan(math.radians(camera.fov) / 2.0)
    else:
        sy = 2.0 / camera.height
    return Projection(
        camera.projection == "perspective",
        sy / display_aspect,
        sy,
        float(camera.near),
        float(camera.far),
    )


def unit(v: np.ndarray) -> np.ndarray:
    """``v / |v|``, shape (3,), also for tiny or huge v (scaled by its largest entry
    first, so the squares neither underflow nor overflow); zero stays zero."""
    v = np.asarray(v, np.float64)
    big = float(np.abs(v).max())
    if not 0.0 < big < math.inf:
        return np.zeros(3)
    v = v / big
    return v / np.linalg.norm(v)


def view_direction(camera: Camera) -> np.ndarray:
    """Unit viewing direction w (from eye to target), shape (3,), of a camera with a
    position (a framed camera: once :func:`termshade.framing.framed`)."""
    if camera.position is None:
        raise SceneError("view_direction: the camera has no position (frame it first)")
    return unit(np.subtract(camera.target, camera.position, dtype=np.float64))
