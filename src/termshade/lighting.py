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
from typing import NamedTuple

import numpy as np

from termshade.classcache import dataclass
from termshade.jit import njit

SPEC_NONE, SPEC_PHONG, SPEC_BLINN = 0, 1, 2
LIGHT_POINT, LIGHT_DIRECTIONAL = 0, 1
LIGHT_NONE = -1  # the placeholder row of a scene without lights


Vec = tuple[float, float, float]
RGB = tuple[float, float, float]


class LightRecord(NamedTuple):
    """One light as the kernels read it: a row of :attr:`LightArrays.table`."""

    kind: float  #: LIGHT_POINT, LIGHT_DIRECTIONAL or LIGHT_NONE (adds nothing)
    vec: Vec  #: position of a point light, or the unit q towards a directional one
    color: RGB  #: I_Q per channel


class MaterialRecord(NamedTuple):
    """One material as the equation reads it."""

    rho: RGB  #: rho_a = rho_d = k * c per channel
    rho_s: float  #: specular coefficient
    f: float  #: specular exponent


class Viewer(NamedTuple):
    """Where v, the unit vector towards the viewer, comes from."""

    perspective: bool  #: True: v points to ``eye``; False: v is the constant ``direction``
    eye: Vec  #: camera position (perspective)
    direction: Vec  #: unit vector towards the viewer (orthographic; numba reserves ``view``)


class Switches(NamedTuple):
    """Which terms of the equation are evaluated, and the ambient light."""

    ambient: RGB  #: I_a, already zero when the ambient term is switched off
    diffuse: bool  #: whether the diffuse term is included
    specular_model: int  #: SPEC_NONE (specular term off), SPEC_PHONG or SPEC_BLINN


class Terms(NamedTuple):
    """The equation's three terms at one point, per channel, unclamped."""

    ambient: RGB
    diffuse: RGB
    specular: RGB


def _floats(a) -> Vec:
    x, y, z = np.asarray(a, np.float64).reshape(3).tolist()
    return x, y, z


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
        table = np.column_stack(
            [
                np.asarray(self.kind, np.float64).reshape(-1, 1),
                np.asarray(self.vec, np.float64).reshape(-1, 3),
                np.asarray(self.color, np.float64).reshape(-1, 3),
            ]
        )
        if len(table) == 0:  # no lights: a row that adds nothing
            table = np.array([[LIGHT_NONE, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
        return table

    @property
    def viewer(self) -> Viewer:
        """perspective, eye and view as the kernels take them (Python scalars)."""
        return Viewer(bool(self.perspective), _floats(self.eye), _floats(self.view))

    @property
    def switches(self) -> Switches:
        """ambient, diffuse and specular (the model) as the kernels take them (Python scalars)."""
        return Switches(_floats(self.ambient), bool(self.diffuse), int(self.specular_model))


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
        return x**f
    result = 1.0
    while n > 0:
        if n & 1:
            result *= x
        x *= x
        n >>= 1
    return result


@njit(cache=True)
def light_terms(p, n, material, lights, viewer, switches):
    """The three terms of the equation at one point.

    Parameters
    ----------
    p, n : tuple of 3 float
        Surface point and its unit normal (a zero normal gets ambient only).
    material : MaterialRecord
    lights : ndarray, shape (L, 7), float64
        :attr:`LightArrays.table`.
    viewer : Viewer
    switches : Switches

    Returns
    -------
    ndarray, shape (3, 3), float64
        Rows: ambient, diffuse, specular; columns: R, G, B. Unclamped.
    """
    v = toward_viewer(p, viewer)
    t = add_lights(
        ambient_terms(switches.ambient, material.rho), lights, 0, p, n, v, material, switches
    )
    out = np.empty((3, 3))
    for c in range(3):
        out[0, c] = t.ambient[c]
        out[1, c] = t.diffuse[c]
        out[2, c] = t.specular[c]
    return out


# The kernel-facing formula comes in pieces that take scalars and tuples of scalars
# (passed by value), so a kernel can sum over the lights in its own body: numba
# reference-counts every array handed to a helper, even an inlined one.
#
#   t = ambient_terms(I_a, rho)                  # Terms(I_a rho, 0, 0)
#   for each light: t = add_light(t, ...)        # + I_Q (rho max(q.n, 0) + rho_s S)
#   I = total(t)
#
# add_lights is that loop over a table; it takes the array, so hot loops call it only
# where they must (the lights after the first, a rare fallback).


@njit(cache=True, inline="always")
def toward_viewer(p, viewer):
    """Unit vector v (3 floats) from the point ``p`` towards the viewer: to the eye
    (perspective) or the constant ``viewer.direction`` (orthographic)."""
    if viewer.perspective:
        e = viewer.eye
        return _unit(e[0] - p[0], e[1] - p[1], e[2] - p[2])
    return viewer.direction


@njit(cache=True, inline="always")
def ambient_terms(ambient, rho):
    """:class:`Terms` before any light: I_a rho, no diffuse, no specular."""
    return Terms(
        (ambient[0] * rho[0], ambient[1] * rho[1], ambient[2] * rho[2]),
        (0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0),
    )


@njit(cache=True, inline="always")
def total(t):
    """I per channel (3 floats): ambient + diffuse + specular."""
    a, d, s = t.ambient, t.diffuse, t.specular
    return a[0] + d[0] + s[0], a[1] + d[1] + s[1], a[2] + d[2] + s[2]


@njit(cache=True, inline="always")
def light_row(lights, q):
    """Row ``q`` of :attr:`LightArrays.table` as a :class:`LightRecord`."""
    return LightRecord(
        lights[q, 0],
        (lights[q, 1], lights[q, 2], lights[q, 3]),
        (lights[q, 4], lights[q, 5], lights[q, 6]),
    )


@njit(cache=True, inline="always")
def material_row(rho, rho_s, f, m):
    """Row ``m`` of the material tables (rho (M, 3), rho_s (M,), f (M,)) as a
    :class:`MaterialRecord`."""
    return MaterialRecord((rho[m, 0], rho[m, 1], rho[m, 2]), rho_s[m], f[m])


@njit(cache=True, inline="always")
def add_light(t, p, n, v, light, material, switches):
    """``t`` plus one light's diffuse and specular terms at one point.

    Parameters
    ----------
    t : Terms
        The terms so far.
    p, n, v : tuple of 3 float
        Point, unit normal, unit vector towards the viewer (:func:`toward_viewer`).
    light : LightRecord
    material : MaterialRecord
    switches : Switches
        Its ``diffuse`` and ``specular_model`` (the ambient term is in ``t`` already).

    Returns
    -------
    Terms
        Unclamped.
    """
    kind, (lx, ly, lz), (c0, c1, c2) = light
    px, py, pz = p
    nx, ny, nz = n
    vx, vy, vz = v
    if kind == LIGHT_NONE:
        return t
    if kind == LIGHT_POINT:
        qx, qy, qz = _unit(lx - px, ly - py, lz - pz)
    else:
        qx, qy, qz = lx, ly, lz
    qn = qx * nx + qy * ny + qz * nz
    if qn <= 0.0:
        return t  # turned away: no diffuse and no highlight
    (r0, r1, r2), rho_s, f = material
    d0, d1, d2 = t.diffuse
    if switches.diffuse:
        d0 += c0 * r0 * qn
        d1 += c1 * r1 * qn
        d2 += c2 * r2 * qn
    s = 0.0
    specular = switches.specular_model
    if specular == SPEC_PHONG:
        rx, ry, rz = 2.0 * qn * nx - qx, 2.0 * qn * ny - qy, 2.0 * qn * nz - qz
        s = power(max(rx * vx + ry * vy + rz * vz, 0.0), f)
    elif specular == SPEC_BLINN:
        hx, hy, hz = qx + vx, qy + vy, qz + vz
        hl = math.sqrt(hx * hx + hy * hy + hz * hz)
        if hl > 0.0:  # q + v = 0: no highlight
            s = power(max((hx * nx + hy * ny + hz * nz) / hl, 0.0), f)
    s0, s1, s2 = t.specular
    return Terms(
        t.ambient, (d0, d1, d2), (s0 + c0 * rho_s * s, s1 + c1 * rho_s * s, s2 + c2 * rho_s * s)
    )


@njit(cache=True, inline="always")
def add_lights(t, lights, first, p, n, v, material, switches):
    """``t`` plus :func:`add_light` of each row ``first:`` of ``lights`` (L, 7)."""
    for q in range(first, lights.shape[0]):
        t = add_light(t, p, n, v, light_row(lights, q), material, switches)
    return t


def illuminate(
    p: np.ndarray, n: np.ndarray, rho: np.ndarray, rho_s: float, f: float, lights: LightArrays
) -> np.ndarray:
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
    material = MaterialRecord(_floats(rho), float(rho_s), float(f))
    return light_terms(
        _floats(p), _floats(n), material, lights.table, lights.viewer, lights.switches
    )
