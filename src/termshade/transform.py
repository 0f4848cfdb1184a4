"""Model transform and the object-space view of lights and camera.

``M = T * Rz * Ry * Rx * S * N`` (docs/spec/scene.md): N centres the bounding box and
scales the farthest vertex to distance 1. M is a similarity transform
``M p = a R p + t``, so the lighting angles are the same in object space as
in world space, and the renderer moves lights and eye into object space
instead of moving every vertex and normal into world space.
"""

from __future__ import annotations

import math

import numpy as np

from termshade.camera import unit
from termshade.classcache import dataclass
from termshade.errors import SceneError
from termshade.geometry import RenderMesh
from termshade.scene import Light, ModelSpec, model_rotate


def rotation_xyz(degrees: tuple[float, float, float]) -> np.ndarray:
    """``Rz @ Ry @ Rx`` for rotations in degrees about x, then y, then z, shape (3, 3)."""
    ax, ay, az = (math.radians(a) for a in degrees)
    cx, sx, cy, sy, cz, sz = (
        math.cos(ax),
        math.sin(ax),
        math.cos(ay),
        math.sin(ay),
        math.cos(az),
        math.sin(az),
    )
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def model_matrix(spec: ModelSpec, mesh: RenderMesh) -> np.ndarray:
    """The model matrix M, shape (4, 4), float64."""
    # mesh.positions are the file's coordinates times mesh.unit (a power of two)
    scale = spec.scale / getattr(mesh, "unit", 1.0)
    center = np.zeros(3)
    if spec.normalize:
        center = mesh.center
        if mesh.radius > 0:
            scale = spec.scale / mesh.radius
    m = np.eye(4)
    m[:3, :3] = rotation_xyz(model_rotate(spec)) * scale
    m[:3, 3] = np.asarray(spec.translate, np.float64) - m[:3, :3] @ center
    return m


@dataclass(frozen=True, eq=False)
class ObjectSpace:
    """The inverse of a model matrix ``M p = A p + t`` with ``A = a R`` (similarity).

    Attributes
    ----------
    a_inv : ndarray, shape (3, 3)
        A^-1 = R^T / a, for points.
    rot_t : ndarray, shape (3, 3)
        R^T, for directions.
    t : ndarray, shape (3,)
    """

    a_inv: np.ndarray
    rot_t: np.ndarray
    t: np.ndarray

    @classmethod
    def of(cls, m: np.ndarray) -> ObjectSpace:
        a = m[:3, :3]
        # every column of a R has length a; no det (a**3 over/underflows beyond 1e+-103),
        # and the column is divided by its largest entry first, so that its squares
        # do not overflow either (a near 2^1023 for a mesh of 1e-300 not normalized)
        big = np.abs(a[:, 0]).max()
        scale = big * np.linalg.norm(a[:, 0] / big)
        rot_t = (a / scale).T
        return cls(rot_t / scale, rot_t, m[:3, 3].copy())

    def point(self, p) -> np.ndarray:
        """World point to object space, shape (3,)."""
        return self.a_inv @ (np.asarray(p, np.float64) - self.t)

    def direction(self, d) -> np.ndarray:
        """World direction to a unit object-space direction, shape (3,)."""
        return unit(self.rot_t @ unit(d))  # unit first: a subnormal d loses bits


def to_world(m: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Object-space points (..., 3) to world space with the model matrix ``m`` (4, 4)."""
    return np.asarray(p, np.float64) @ m[:3, :3].T + m[:3, 3]


def normal_to_world(m: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Object-space unit normals (..., 3) to unit world normals (M is a similarity);
    a zero normal stays zero."""
    w = np.asarray(n, np.float64) @ m[:3, :3].T
    length = np.linalg.norm(w, axis=-1, keepdims=True)
    return np.where(length > 0, w / np.where(length > 0, length, 1.0), 0.0)


def orbit_angle(light: Light, time: float) -> float:
    """Angle in radians the light has turned about the y axis at ``time`` seconds."""
    if not math.isfinite(time):
        raise SceneError(f"time {time}: must be a finite number of seconds")
    if not light.orbit or light.orbit_period <= 0:
        return 0.0
    return 2.0 * math.pi * (time / light.orbit_period)


def light_at(light: Light, time: float) -> tuple[np.ndarray, np.ndarray]:
    """World position and direction of ``light`` at ``time``, each shape (3,).

    Orbiting lights turn counter-clockwise seen from above (+y).
    """
    ang = orbit_angle(light, time)
    c, s = math.cos(ang), math.sin(ang)
    rot = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return rot @ np.asarray(light.position, np.float64), rot @ np.asarray(
        light.direction, np.float64
    )
