"""The illumination equation of docs/spec/shading.md §2 at one point, in plain Python.

The twin of :func:`termshade.lighting.illuminate` (same signature, same
numbers): for a surface point p with unit normal n and one material,

    I_j = I_a,j rho_j  +  sum over lights  I_Q,j (rho_j max(q.n, 0) + rho_s S)

with rho_j = k c_j, S = max(r.v, 0)^f (Phong) or max(n.h, 0)^f (Blinn), and
S = 0 where q.n <= 0. The operations are the kernel's, in its order, on
Python floats; so the results are the kernel's, bit for bit.

All vectors are in one space (the renderer uses the model's object space).
Imports only numpy and :mod:`termshade.lighting` for :class:`LightArrays`, its
records and constants.
"""

from __future__ import annotations

import math

import numpy as np

from termshade.lighting import (
    LIGHT_NONE,
    LIGHT_POINT,
    SPEC_BLINN,
    SPEC_PHONG,
    LightArrays,
    LightRecord,
    MaterialRecord,
    Switches,
    Terms,
    Vec,
)

__all__ = ["illuminate", "power", "unit"]


def unit(x: float, y: float, z: float) -> Vec:
    """(x, y, z) / |(x, y, z)|; (0, 0, 0) for a zero, infinite or NaN vector."""
    length2 = x * x + y * y + z * z
    if 1e-280 < length2 < 1e280:  # no over- or underflow in the squares
        inv = 1.0 / math.sqrt(length2)
        return x * inv, y * inv, z * inv
    # scaled by the largest component first, so that squaring cannot overflow or underflow
    big = max(abs(x), abs(y), abs(z))
    if not big > 0.0 or big == math.inf:
        return 0.0, 0.0, 0.0
    inv_big = 1.0 / big
    x, y, z = x * inv_big, y * inv_big, z * inv_big
    inv = 1.0 / math.sqrt(x * x + y * y + z * z)
    return x * inv, y * inv, z * inv


def _pow(x: float, f: float) -> float:
    """``x ** f`` as C's pow for x >= 0: inf for ``0 ** -f`` or an overflow, no exception."""
    try:
        return x**f
    except (ZeroDivisionError, OverflowError):
        return math.inf


def power(x: float, f: float) -> float:
    """``x ** f`` for x >= 0; by repeated squaring when f is a whole number <= 4096.

    As the kernel: ``0 ** 0 = 1``, and a negative whole f gives 1.
    """
    if not math.isfinite(f):
        return _pow(x, f)
    n = int(f)
    if n != f or n > 4096:
        return _pow(x, f)
    result = 1.0
    while n > 0:
        if n & 1:
            result *= x
        x *= x
        n >>= 1
    return result


def _specular(q: Vec, n: Vec, v: Vec, qn: float, f: float, specular: int) -> float:
    """S: max(r.v, 0)^f with r = 2 (q.n) n - q (Phong) or max(n.h, 0)^f (Blinn)."""
    (qx, qy, qz), (nx, ny, nz), (vx, vy, vz) = q, n, v
    if specular == SPEC_PHONG:
        rx, ry, rz = 2.0 * qn * nx - qx, 2.0 * qn * ny - qy, 2.0 * qn * nz - qz
        return power(max(rx * vx + ry * vy + rz * vz, 0.0), f)
    if specular == SPEC_BLINN:
        hx, hy, hz = qx + vx, qy + vy, qz + vz
        hl = math.sqrt(hx * hx + hy * hy + hz * hz)
        if hl > 0.0:  # q + v = 0: no highlight
            return power(max((hx * nx + hy * ny + hz * nz) / hl, 0.0), f)
    return 0.0


def _add_light(
    t: Terms,
    p: Vec,
    n: Vec,
    v: Vec,
    light: LightRecord,
    material: MaterialRecord,
    switches: Switches,
) -> Terms:
    """``t`` plus one light's diffuse and specular terms (``lighting.add_light``)."""
    kind, (lx, ly, lz), (c0, c1, c2) = light
    if kind == LIGHT_NONE:
        return t
    q = unit(lx - p[0], ly - p[1], lz - p[2]) if kind == LIGHT_POINT else (lx, ly, lz)
    qn = q[0] * n[0] + q[1] * n[1] + q[2] * n[2]
    if qn <= 0.0:
        return t  # turned away: no diffuse and no highlight
    (r0, r1, r2), rho_s, f = material
    d0, d1, d2 = t.diffuse
    if switches.diffuse:
        d0 += c0 * r0 * qn
        d1 += c1 * r1 * qn
        d2 += c2 * r2 * qn
    s = _specular(q, n, v, qn, f, switches.specular_model)
    s0, s1, s2 = t.specular
    return Terms(
        t.ambient, (d0, d1, d2), (s0 + c0 * rho_s * s, s1 + c1 * rho_s * s, s2 + c2 * rho_s * s)
    )


def _vec(a) -> Vec:
    x, y, z = np.asarray(a, np.float64).reshape(3).tolist()
    return x, y, z


def illuminate(
    p: np.ndarray, n: np.ndarray, rho: np.ndarray, rho_s: float, f: float, lights: LightArrays
) -> np.ndarray:
    """Ambient, diffuse and specular terms at one point.

    Parameters
    ----------
    p, n : array_like, shape (3,)
        Point and unit normal, in the space of ``lights`` (a zero normal gets
        ambient only).
    rho : array_like, shape (3,)
        k * c.
    rho_s, f : float
        Specular coefficient and exponent.
    lights : LightArrays

    Returns
    -------
    ndarray, shape (3, 3), float64
        Rows ambient, diffuse, specular; columns R, G, B. Their column sums
        are the unclamped intensities I_j.
    """
    p3, n3 = _vec(p), _vec(n)
    material = MaterialRecord(_vec(rho), float(rho_s), float(f))
    viewer, switches = lights.viewer, lights.switches
    if viewer.perspective:  # v: towards the eye, or the constant direction
        e = viewer.eye
        v = unit(e[0] - p3[0], e[1] - p3[1], e[2] - p3[2])
    else:
        v = viewer.direction
    a, r = switches.ambient, material.rho
    t = Terms((a[0] * r[0], a[1] * r[1], a[2] * r[2]), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    for kind, x, y, z, c0, c1, c2 in lights.table.tolist():
        t = _add_light(t, p3, n3, v, LightRecord(kind, (x, y, z), (c0, c1, c2)), material, switches)
    return np.array(t, np.float64)
