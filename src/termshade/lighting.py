"""What is evaluated: the illumination equation of docs/spec/shading.md §2.

For one surface point ``p`` with unit normal ``n`` and one material, the
intensity of channel j is

    I_j = I_a,j rho_j  +  sum over lights  I_Q,j (rho_j max(q.n, 0) + rho_s S)

with ``rho_j = k c_j``, ``S = max(r.v, 0)^f`` (Phong) or ``max(n.h, 0)^f``
(Blinn), and ``S = 0`` where ``q.n <= 0``. This module only knows the
formula; :mod:`termshade.shading` decides where it is evaluated.

All vectors passed to the kernels must be in one common space. The renderer
uses the model's object space: the model matrix is a similarity transform
(rotation, uniform scale, translation), which preserves every angle, so
``q.n``, ``r.v`` and ``n.h`` are the same as in world space.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from termshade.jit import njit

SPEC_NONE, SPEC_PHONG, SPEC_BLINN = 0, 1, 2
LIGHT_POINT, LIGHT_DIRECTIONAL = 0, 1
LIGHT_NONE = -1  # the placeholder row of a scene without lights


@dataclass(frozen=True, eq=False)
class LightArrays:
    """Lights and viewer packed for the kernels, all in one space.

    Attributes
    ----------
    kind : ndarray, shape (L,), int64
        LIGHT_POINT or LIGHT_DIRECTIONAL.
    vec : ndarray, shape (L, 3), float64
        Position of a point light, or the unit vector q towards a
        directional light (``q = -normalize(direction)``).
    color : ndarray, shape (L, 3), float64
        I_Q per channel.
    ambient : ndarray, shape (3,), float64
        I_a, already zero when the ambient term is switched off.
    perspective : bool
        True: v points to ``eye``; False: v is the constant ``view``.
    eye : ndarray, shape (3,), float64
        Camera position (perspective).
    view : ndarray, shape (3,), float64
        Unit vector towards the viewer (orthographic: ``-normalize(w)``).
    diffuse : bool
        Whether the diffuse term is included.
    specular_model : int
        The specular model's code: SPEC_NONE, SPEC_PHONG or SPEC_BLINN.
    """

    kind: np.ndarray
    vec: np.ndarray
    color: np.ndarray
    ambient: np.ndarray
    perspective: bool
    eye: np.ndarray
    view: np.ndarray
    diffuse: bool
    specular_model: int

    @property
    def table(self) -> np.ndarray:
        """The lights packed for the kernels, shape (L, 7), float64.

        Columns: kind, vec (3), color (3). At least one row: with no lights,
        a row that adds nothing (the kernels hoist the first light's numbers).
        """
        table = np.column_stack([np.asarray(self.kind, np.float64).reshape(-1, 1),
                                 np.asarray(self.vec, np.float64).reshape(-1, 3),
                                 np.asarray(self.color, np.float64).reshape(-1, 3)])
        if len(table) == 0:  # no lights: a row that adds nothing
            table = np.array([[LIGHT_NONE, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
        return table


@njit(cache=True, inline="always")
def _unit(x: float, y: float, z: float) -> tuple[float, float, float]:
    length2 = x * x + y * y + z * z
    if 1e-280 < length2 < 1e280:  # the usual case: no over- or underflow in the squares
        inv = 1.0 / math.sqrt(length2)
        return x * inv, y * inv, z * inv
    # scaled by the largest component first, so squaring cannot overflow (|x| > 1e154)
    # or underflow to zero (|x| < 1e-154)
    big = max(abs(x), abs(y), abs(z))
    if not big > 0.0 or big == math.inf:
        return 0.0, 0.0, 0.0
    inv_big = 1.0 / big
    x, y, z = x * inv_big, y * inv_big, z * inv_big
    inv = 1.0 / math.sqrt(x * x + y * y + z * z)
    return x * inv, y * inv, z * inv


@njit(cache=True, inline="always")
def power(x: float, f: float) -> float:
    """``x ** f`` for x >= 0; by repeated squaring when f is a whole number (``0 ** 0 = 1``).

    Whole exponents are the common case (1 to 200) and squaring is several
    times faster than ``pow``; the result differs from it by a few ulp.
    """
    n = int(f)
    if n != f or n > 4096:
        return x ** f
    result = 1.0
    while n > 0:
        if n & 1:
            result *= x
        x *= x
        n >>= 1
    return result


@njit(cache=True)
def light_terms(p, n, rho, rho_s, f, lights, ambient, perspective, eye, view, diffuse,
                specular):
    """The three terms of the equation at one point.

    Parameters
    ----------
    p, n : ndarray, shape (3,), float64
        Surface point and its unit normal (a zero normal gets ambient only).
    rho : ndarray, shape (3,), float64
        rho_a = rho_d = k * c.
    rho_s, f : float
        Specular coefficient and exponent.
    lights : ndarray, shape (L, 7), float64
        :attr:`LightArrays.table`.
    ambient, perspective, eye, view, diffuse, specular
        As in :class:`LightArrays`.

    Returns
    -------
    ndarray, shape (3, 3), float64
        Rows: ambient, diffuse, specular; columns: R, G, B. Unclamped.
    """
    vx, vy, vz = toward_viewer(p[0], p[1], p[2], perspective, eye[0], eye[1], eye[2],
                               view[0], view[1], view[2])
    t = add_lights(ambient_terms(ambient[0], ambient[1], ambient[2], rho[0], rho[1], rho[2]),
                   lights, 0, p[0], p[1], p[2], n[0], n[1], n[2], vx, vy, vz, rho[0], rho[1],
                   rho[2], rho_s, f, diffuse, specular)
    out = np.empty((3, 3))
    for k in range(9):
        out[k // 3, k % 3] = t[k]
    return out


# The kernel-facing formula comes in three scalar-only pieces, so a kernel can sum over
# the lights in its own body: numba reference-counts every array handed to a helper
# (even an inlined one), which cost ~14 ns per evaluation with the light table passed in.
#
#   t = ambient_terms(...)                       # (I_a rho, 0, 0)
#   for each light: t = add_light(t, ...)        # + I_Q (rho max(q.n, 0) + rho_s S)
#   I_j = t[j] + t[3 + j] + t[6 + j]
#
# add_lights is that loop over a table; it takes the array, so hot loops call it only
# where they must (the lights after the first, a rare fallback).


@njit(cache=True, inline="always")
def toward_viewer(px, py, pz, perspective, ex, ey, ez, wx, wy, wz):
    """Unit vector v from the point towards the viewer: to the eye (perspective) or
    the constant (wx, wy, wz) (orthographic)."""
    if perspective:
        return _unit(ex - px, ey - py, ez - pz)
    return wx, wy, wz


@njit(cache=True, inline="always")
def ambient_terms(a0, a1, a2, r0, r1, r2):
    """The 9 terms (ambient R, G, B, diffuse R, G, B, specular R, G, B) before any light."""
    return (a0 * r0, a1 * r1, a2 * r2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@njit(cache=True, inline="always")
def add_light(t, px, py, pz, nx, ny, nz, vx, vy, vz, kind, lx, ly, lz, c0, c1, c2,
              r0, r1, r2, rho_s, f, diffuse, specular):
    """``t`` plus one light's diffuse and specular terms at one point.

    Parameters
    ----------
    t : tuple of 9 float
        (ambient R, G, B, diffuse R, G, B, specular R, G, B) so far.
    px, py, pz, nx, ny, nz : float
        Point and unit normal.
    vx, vy, vz : float
        Unit vector towards the viewer (:func:`toward_viewer`).
    kind, lx, ly, lz, c0, c1, c2 : float
        One row of :attr:`LightArrays.table`: LIGHT_POINT and its position, or
        LIGHT_DIRECTIONAL and the unit q; I_Q per channel. LIGHT_NONE adds nothing.
    r0, r1, r2, rho_s, f : float
        k * c per channel, rho_s and the exponent.
    diffuse : bool
    specular : int
        SPEC_NONE, SPEC_PHONG or SPEC_BLINN.

    Returns
    -------
    tuple of 9 float
        Unclamped.
    """
    if kind == LIGHT_NONE:
        return t
    if kind == LIGHT_POINT:
        qx, qy, qz = _unit(lx - px, ly - py, lz - pz)
    else:
        qx, qy, qz = lx, ly, lz
    qn = qx * nx + qy * ny + qz * nz
    if qn <= 0.0:
        return t  # turned away: no diffuse and no highlight
    d0, d1, d2 = t[3], t[4], t[5]
    if diffuse:
        d0 += c0 * r0 * qn
        d1 += c1 * r1 * qn
        d2 += c2 * r2 * qn
    s = 0.0
    if specular == SPEC_PHONG:
        rx, ry, rz = 2.0 * qn * nx - qx, 2.0 * qn * ny - qy, 2.0 * qn * nz - qz
        s = power(max(rx * vx + ry * vy + rz * vz, 0.0), f)
    elif specular == SPEC_BLINN:
        hx, hy, hz = qx + vx, qy + vy, qz + vz
        hl = math.sqrt(hx * hx + hy * hy + hz * hz)
        if hl > 0.0:  # q + v = 0: no highlight
            s = power(max((hx * nx + hy * ny + hz * nz) / hl, 0.0), f)
    return (t[0], t[1], t[2], d0, d1, d2,
            t[6] + c0 * rho_s * s, t[7] + c1 * rho_s * s, t[8] + c2 * rho_s * s)


@njit(cache=True, inline="always")
def add_lights(t, lights, first, px, py, pz, nx, ny, nz, vx, vy, vz, r0, r1, r2, rho_s, f,
               diffuse, specular):
    """``t`` plus :func:`add_light` of each row ``first:`` of ``lights`` (L, 7)."""
    for q in range(first, lights.shape[0]):
        t = add_light(t, px, py, pz, nx, ny, nz, vx, vy, vz, lights[q, 0], lights[q, 1],
                      lights[q, 2], lights[q, 3], lights[q, 4], lights[q, 5], lights[q, 6],
                      r0, r1, r2, rho_s, f, diffuse, specular)
    return t


def illuminate(p: np.ndarray, n: np.ndarray, rho: np.ndarray, rho_s: float, f: float,
               lights: LightArrays) -> np.ndarray:
    """Ambient, diffuse and specular terms at one point, from Python.

    Parameters
    ----------
    p, n : array_like, shape (3,)
        Point and unit normal, in the space of ``lights``.
    rho : array_like, shape (3,)
        k * c.

    Returns
    -------
    ndarray, shape (3, 3), float64
        Rows ambient, diffuse, specular; columns R, G, B. Their column sums
        are the unclamped intensities I_j.
    """
    a = lights
    return light_terms(np.asarray(p, np.float64), np.asarray(n, np.float64),
                       np.asarray(rho, np.float64), float(rho_s), float(f), a.table,
                       np.asarray(a.ambient, np.float64), a.perspective,
                       np.asarray(a.eye, np.float64), np.asarray(a.view, np.float64),
                       a.diffuse, a.specular_model)
