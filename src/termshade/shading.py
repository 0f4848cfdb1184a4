"""Where the equation is evaluated: per face, per vertex or per pixel (spec 7).

Input is the visibility buffer of :mod:`termshade.raster`; the formula
itself is :func:`termshade.lighting.terms`. Evaluation is lazy:
flat shading lights each visible face once, Gouraud each visible vertex
once, Phong each covered pixel once.

- flat: at the polygon's centroid with its Newell normal;
- Gouraud: at each vertex with its vertex normal, then the unclamped
  colours are interpolated with the pixel's barycentrics;
- Phong: position and normal interpolated, the normal renormalised, the
  equation evaluated at the pixel.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from termshade.lighting import terms

FLAT, GOURAUD, PHONG, UNLIT = 0, 1, 2, 3
SHADING_CODES = {"flat": FLAT, "gouraud": GOURAUD, "phong": PHONG}


@njit(cache=True, inline="always")
def _evaluate(px, py, pz, nx, ny, nz, r0, r1, r2, rho_s, f, lights, a0, a1, a2, perspective,
              ex, ey, ez, wx, wy, wz, diffuse, specular):
    """I = ambient + diffuse + specular at one point, as (R, G, B)."""
    t = terms(px, py, pz, nx, ny, nz, r0, r1, r2, rho_s, f, lights, a0, a1, a2, perspective,
              ex, ey, ez, wx, wy, wz, diffuse, specular)
    return t[0] + t[3] + t[6], t[1] + t[4] + t[7], t[2] + t[5] + t[8]


@njit(cache=True)
def shade(face_buf, bary_buf, model, positions, normals, triangles, face_normal, face_centroid,
          face_material, mat_rho, mat_rs, mat_f, mat_color, lights, ambient, perspective, eye,
          view, diffuse, specular, background, color):
    """Colour every pixel of the visibility buffer.

    Parameters
    ----------
    face_buf : ndarray, shape (H, W), int32
    bary_buf : ndarray, shape (H, W, 3), float32
    model : int
        FLAT, GOURAUD, PHONG, or UNLIT (material colour, for fill/wire/cull).
    positions, normals : ndarray, shape (S, 3), float64
        Object space, as the lights and viewer.
    triangles : ndarray, shape (F, 3), int64
    face_normal, face_centroid : ndarray, shape (F, 3), float64
    face_material : ndarray, shape (F,), int32
        -1 selects row 0 of the material tables (the scene's material).
    mat_rho : ndarray, shape (M + 1, 3), float64
        k * c per material; mat_rs, mat_f : (M + 1,) rho_s and f;
        mat_color : (M + 1, 3) c, for unlit modes.
    lights : ndarray, shape (L, 7), float64
        :attr:`termshade.lighting.LightArrays.table`.
    ambient, perspective, eye, view, diffuse, specular
        Viewer and switches, see :class:`termshade.lighting.LightArrays`.
    background : ndarray, shape (3,), float64
    color : ndarray, shape (H, W, 3), float32
        Out: linear, unclamped intensities.
    """
    height, width = face_buf.shape
    nf = triangles.shape[0]
    a0, a1, a2 = ambient[0], ambient[1], ambient[2]
    ex, ey, ez = eye[0], eye[1], eye[2]
    wx, wy, wz = view[0], view[1], view[2]
    done = np.zeros(nf if model == FLAT else 0, np.bool_)
    face_rgb = np.empty((nf if model == FLAT else 0, 3))
    ns = positions.shape[0] if model == GOURAUD else 0
    vert_mat = np.full(ns, -2, np.int32)  # material seen first at each vertex; -2: none yet
    vert_rgb = np.empty((ns, 3))
    if model == GOURAUD:
        # light each visible vertex once, in memory order (the pixel pass then only
        # interpolates); a vertex shared by faces of another material is lit per pixel
        for j in range(height):
            for i in range(width):
                fs = face_buf[j, i]
                if fs >= 0:
                    m = face_material[fs] + 1
                    for k in range(3):
                        v = np.uint64(triangles[fs, k])
                        if vert_mat[v] == -2:
                            vert_mat[v] = m
        for v in range(ns):
            m = vert_mat[v]
            if m >= 0:
                vert_rgb[v, 0], vert_rgb[v, 1], vert_rgb[v, 2] = _evaluate(
                    positions[v, 0], positions[v, 1], positions[v, 2], normals[v, 0],
                    normals[v, 1], normals[v, 2], mat_rho[m, 0], mat_rho[m, 1], mat_rho[m, 2],
                    mat_rs[m], mat_f[m], lights, a0, a1, a2, perspective, ex, ey, ez, wx, wy,
                    wz, diffuse, specular)
    for j in range(height):
        for i in range(width):
            fs = face_buf[j, i]
            if fs < 0:
                for c in range(3):
                    color[j, i, c] = background[c]
                continue
            f = np.uint64(fs)  # unsigned: no negative-index wraparound on each access
            m = face_material[f] + 1
            if model == UNLIT:
                for c in range(3):
                    color[j, i, c] = mat_color[m, c]
            elif model == FLAT:
                if not done[f]:
                    face_rgb[f, 0], face_rgb[f, 1], face_rgb[f, 2] = _evaluate(
                        face_centroid[f, 0], face_centroid[f, 1], face_centroid[f, 2],
                        face_normal[f, 0], face_normal[f, 1], face_normal[f, 2],
                        mat_rho[m, 0], mat_rho[m, 1], mat_rho[m, 2], mat_rs[m], mat_f[m],
                        lights, a0, a1, a2, perspective, ex, ey, ez, wx, wy, wz, diffuse,
                        specular)
                    done[f] = True
                for c in range(3):
                    color[j, i, c] = face_rgb[f, c]
            elif model == GOURAUD:
                acc0, acc1, acc2 = 0.0, 0.0, 0.0
                for k in range(3):
                    v = np.uint64(triangles[f, k])
                    if vert_mat[v] == m:
                        c0, c1, c2 = vert_rgb[v, 0], vert_rgb[v, 1], vert_rgb[v, 2]
                    else:
                        c0, c1, c2 = _evaluate(
                            positions[v, 0], positions[v, 1], positions[v, 2], normals[v, 0],
                            normals[v, 1], normals[v, 2], mat_rho[m, 0], mat_rho[m, 1],
                            mat_rho[m, 2], mat_rs[m], mat_f[m], lights, a0, a1, a2,
                            perspective, ex, ey, ez, wx, wy, wz, diffuse, specular)
                    b = bary_buf[j, i, k]
                    acc0 += b * c0
                    acc1 += b * c1
                    acc2 += b * c2
                color[j, i, 0], color[j, i, 1], color[j, i, 2] = acc0, acc1, acc2
            else:
                b0, b1, b2 = bary_buf[j, i, 0], bary_buf[j, i, 1], bary_buf[j, i, 2]
                v0, v1, v2 = (np.uint64(triangles[f, 0]), np.uint64(triangles[f, 1]),
                              np.uint64(triangles[f, 2]))
                px = b0 * positions[v0, 0] + b1 * positions[v1, 0] + b2 * positions[v2, 0]
                py = b0 * positions[v0, 1] + b1 * positions[v1, 1] + b2 * positions[v2, 1]
                pz = b0 * positions[v0, 2] + b1 * positions[v1, 2] + b2 * positions[v2, 2]
                nx = b0 * normals[v0, 0] + b1 * normals[v1, 0] + b2 * normals[v2, 0]
                ny = b0 * normals[v0, 1] + b1 * normals[v1, 1] + b2 * normals[v2, 1]
                nz = b0 * normals[v0, 2] + b1 * normals[v1, 2] + b2 * normals[v2, 2]
                length = math.sqrt(nx * nx + ny * ny + nz * nz)
                if length > 0.0:
                    nx, ny, nz = nx / length, ny / length, nz / length
                color[j, i, 0], color[j, i, 1], color[j, i, 2] = _evaluate(
                    px, py, pz, nx, ny, nz, mat_rho[m, 0], mat_rho[m, 1], mat_rho[m, 2],
                    mat_rs[m], mat_f[m], lights, a0, a1, a2, perspective, ex, ey, ez, wx, wy,
                    wz, diffuse, specular)
