"""Which side of a triangle the viewer sees: the one front-face test.

The rasteriser (:mod:`termshade.raster` and its numpy twin), the overlays and
``explain`` all decide "front or back" with the functions here, so a face the
overlays call front-facing is one the rasteriser draws with culling on.

The rule (docs/spec/shading.md §5, the viewer in place of the light: a face
is back-facing when ``(e - P) . n' <= 0``, orthographic ``-w . n' <= 0``),
evaluated as the rasteriser evaluates it:

- a triangle whose three corners lie in front of the near plane and inside
  the guard band is back-facing when the doubled signed area of its
  fixed-point screen corners (y down) is ``>= 0`` (:func:`screen_back`). For
  corners in front of the camera the perspective division keeps the
  orientation, so this is the spec's test, evaluated on the snapped corners
  the coverage is computed from; a triangle seen edge-on (area 0) is
  back-facing and covers no pixel;
- any other triangle (one that the rasteriser clips) is tested in view space,
  eye at the origin, with P = P1 and the triangle's own cross product
  (:func:`view_back`).

The two primitives are plain arithmetic: they take numbers in the kernels
(compiled inline by :mod:`termshade.raster`) and arrays in numpy
(:func:`back_faces`, :mod:`termshade.plain.raster`).
"""

from __future__ import annotations

import numpy as np


def screen_back(x0, y0, x1, y1, x2, y2):
    """Back-facing by the screen corners (fixed point, y down; int64 numbers or arrays).

    ``E(v0, v1, v2) = (x1 - x0)(y2 - y0) - (y1 - y0)(x2 - x0)``, twice the signed
    area, is positive when the corners turn clockwise in the image; a front face
    (counter-clockwise seen from the viewer, y up) has E < 0.
    """
    return (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0) >= 0


def view_back(ax, ay, az, bx, by, bz, cx, cy, cz, perspective):
    """Back-facing by the view-space corners a, b, c (numbers or arrays; eye at the origin).

    With ``n' = (b - a) x (c - a)``: perspective ``(e - a) . n' = -a . n' <= 0``;
    orthographic ``-w . n' <= 0`` with ``w = (0, 0, -1)``, i.e. ``n'_z <= 0``.
    """
    ux, uy, uz = bx - ax, by - ay, bz - az
    vx, vy, vz = cx - ax, cy - ay, cz - az
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    if perspective:
        return -(ax * nx + ay * ny + az * nz) <= 0.0
    return nz <= 0.0


def back_faces(
    view: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    inside: np.ndarray,
    triangles: np.ndarray,
    perspective: bool,
) -> np.ndarray:
    """The rule of this module for every triangle (numpy).

    Parameters
    ----------
    view : ndarray, shape (3, S), float64
        View-space vertex positions, coordinate-major.
    x, y : ndarray, shape (S,), int64
        Fixed-point screen positions (:func:`termshade.plain.raster.screen_vertices`);
        read only where ``inside``.
    inside : ndarray, shape (S,), bool
        The vertex is in front of the near plane and inside the guard band.
    triangles : ndarray, shape (F, 3), int64
    perspective : bool

    Returns
    -------
    ndarray, shape (F,), bool
        True where the triangle is back-facing (degenerate ones included: the
        caller decides about ``RenderMesh.valid``).
    """
    c = [np.asarray(triangles[:, k], np.int64) for k in range(3)]
    out = screen_back(x[c[0]], y[c[0]], x[c[1]], y[c[1]], x[c[2]], y[c[2]])
    cut = np.flatnonzero(~(inside[c[0]] & inside[c[1]] & inside[c[2]]))
    if cut.size:
        (ax, bx, cx), (ay, by, cy), (az, bz, cz) = ([v[k[cut]] for k in c] for v in view)
        out[cut] = view_back(ax, ay, az, bx, by, bz, cx, cy, cz, perspective)
    return out
