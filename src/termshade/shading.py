"""Where the equation is evaluated: per face, per vertex or per pixel (docs/spec/shading.md §7).

Input is the visibility buffer of :mod:`termshade.raster`; the formula
itself is in :mod:`termshade.lighting`. Evaluation is lazy:
flat shading lights each visible face once, Gouraud each visible vertex
once, Phong each covered pixel once.

- flat: at the polygon's centroid with its Newell normal;
- Gouraud: at each vertex with its vertex normal, then the unclamped
  colours are interpolated with the pixel's barycentrics;
- Phong: position and normal interpolated, the normal renormalised, the
  equation evaluated at the pixel.

The equation is summed over the lights in the kernels' own loops: the
helpers of :mod:`termshade.lighting` take scalars and tuples of scalars only,
and the hot loops get a light's numbers as loop constants (the lights as the
outer loop, or the first light hoisted): read from the light table inside
the loop, LLVM must reload them, as the table might alias the output.

The kernels take the mesh and the material tables as named tuples of arrays
(:class:`ShadedMesh`, :class:`MaterialTables`), the viewer and the switches
as named tuples of scalars (:class:`termshade.lighting.Viewer`,
:class:`termshade.lighting.Switches`).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from termshade.jit import njit
from termshade.lighting import (
    add_light,
    add_lights,
    ambient_terms,
    light_row,
    material_row,
    total,
    toward_viewer,
)

FLAT, GOURAUD, PHONG, UNLIT = 0, 1, 2, 3
SHADING_CODES = {"flat": FLAT, "gouraud": GOURAUD, "phong": PHONG}


class ShadedMesh(NamedTuple):
    """The arrays of a mesh the shading reads, in object space (as the lights).

    Attributes
    ----------
    positions, normals : ndarray, shape (S, 3), float64
        Shading vertices and their unit normals.
    triangles : ndarray, shape (F, 3), int64
    face_normal, face_centroid : ndarray, shape (F, 3), float64
    face_material : ndarray, shape (F,), int32
        -1 selects row 0 of the material tables (the scene's material).
    """

    positions: np.ndarray
    normals: np.ndarray
    triangles: np.ndarray
    face_normal: np.ndarray
    face_centroid: np.ndarray
    face_material: np.ndarray

    @classmethod
    def of(cls, rm: Any) -> ShadedMesh:
        """The arrays of a :class:`termshade.geometry.RenderMesh`."""
        return cls(
            rm.positions,
            rm.normals,
            rm.triangles,
            rm.face_normal,
            rm.face_centroid,
            rm.face_material,
        )


class MaterialTables(NamedTuple):
    """Row 0: the scene's material; row i + 1: the mesh's material i.

    Attributes
    ----------
    rho : ndarray, shape (M + 1, 3), float64
        k * c.
    rho_s, f : ndarray, shape (M + 1,), float64
        Specular coefficient and exponent.
    color : ndarray, shape (M + 1, 3), float64
        c, for the unlit modes.
    """

    rho: np.ndarray
    rho_s: np.ndarray
    f: np.ndarray
    color: np.ndarray


@njit(cache=True)
def shade(face_buf, bary_buf, model, mesh, materials, lights, viewer, switches, background, color):
    """Colour every pixel of the visibility buffer.

    Parameters
    ----------
    face_buf : ndarray, shape (H, W), int32
    bary_buf : ndarray, shape (H, W, 3), float32
    model : int
        FLAT, GOURAUD, PHONG, or UNLIT (material colour, for fill/wire/cull).
    mesh : ShadedMesh
    materials : MaterialTables
    lights : ndarray, shape (L, 7), float64, L >= 1
        :attr:`termshade.lighting.LightArrays.table`.
    viewer : termshade.lighting.Viewer
    switches : termshade.lighting.Switches
    background : ndarray, shape (3,), float64
    color : ndarray, shape (H, W, 3), float32
        Out: linear, unclamped intensities.
    """
    if model == FLAT:
        faces, face_mat, pixel_slot = _visible_faces(
            face_buf, mesh.face_material, mesh.triangles.shape[0]
        )
        face_rgb = _sample_colors(
            mesh.face_centroid,
            mesh.face_normal,
            faces,
            face_mat,
            materials,
            lights,
            viewer,
            switches,
        )
        _flat_pixels(face_buf, pixel_slot, face_rgb, background, color)
    elif model == GOURAUD:
        vert, vert_mat, pixel_slots = _visible_vertices(
            face_buf, mesh.triangles, mesh.face_material, mesh.positions.shape[0]
        )
        vert_rgb = _sample_colors(
            mesh.positions, mesh.normals, vert, vert_mat, materials, lights, viewer, switches
        )
        _gouraud_pixels(
            face_buf,
            bary_buf,
            mesh,
            vert_mat,
            vert_rgb,
            pixel_slots,
            materials,
            lights,
            viewer,
            switches,
            background,
            color,
        )
    elif model == PHONG:
        _phong_pixels(
            face_buf, bary_buf, mesh, materials, lights, viewer, switches, background, color
        )
    else:
        _unlit_pixels(face_buf, mesh.face_material, materials.color, background, color)


@njit(cache=True)
def _visible_faces(face_buf, face_material, n_faces):
    """The faces the frame shows, each once, in the order the scan meets them.

    Returns
    -------
    faces : (K,) int64;  mat : (K,) int32, material row (face_material + 1);
    pixel_slot : (P,) int32, per covered pixel in scan order, its face's index in ``faces``
    """
    height, width = face_buf.shape
    slot = np.full(n_faces, -1, np.int32)
    cap = min(n_faces, height * width)
    faces = np.empty(cap, np.int64)
    mat = np.empty(cap, np.int32)
    pixel_slot = np.empty(height * width, np.int32)
    k = p = 0
    for j in range(height):
        for i in range(width):
            fs = face_buf[j, i]
            if fs >= 0:
                f = np.uint64(fs)  # unsigned: no negative-index wraparound check
                sl = slot[f]
                if sl < 0:
                    sl = slot[f] = k
                    faces[k] = f
                    mat[k] = face_material[f] + 1
                    k += 1
                pixel_slot[p] = sl
                p += 1
    return faces[:k], mat[:k], pixel_slot[:p]


@njit(cache=True)
def _visible_vertices(face_buf, triangles, face_material, n_vertices):
    """The vertices of the faces the frame shows, each once, in scan order.

    Returns
    -------
    verts : (K,) int64;  mat : (K,) int32, material row of the first face seen at
    the vertex;  pixel_slots : (P, 3) int32, per covered pixel in scan order, the
    index in ``verts`` of its face's three corners
    """
    height, width = face_buf.shape
    slot = np.full(n_vertices, -1, np.int32)
    cap = min(n_vertices, 3 * height * width)
    verts = np.empty(cap, np.int64)
    mat = np.empty(cap, np.int32)
    pixel_slots = np.empty((height * width, 3), np.int32)
    k = p = 0
    for j in range(height):
        for i in range(width):
            fs = face_buf[j, i]
            if fs >= 0:
                m = face_material[fs] + 1
                for c in range(3):
                    v = np.uint64(triangles[fs, c])
                    sl = slot[v]
                    if sl < 0:
                        sl = slot[v] = k
                        verts[k] = v
                        mat[k] = m
                        k += 1
                    pixel_slots[p, c] = sl
                p += 1
    return verts[:k], mat[:k], pixel_slots[:p]


@njit(cache=True)
def _sample_colors(points, normals, index, mat, materials, lights, viewer, switches):
    """I at the samples ``points[index[s]]`` with unit normal ``normals[index[s]]`` and
    material row ``mat[s]``.

    Returns
    -------
    ndarray, shape (K, 3), float64
        Unclamped R, G, B per sample.
    """
    ns = index.shape[0]
    rgb = np.empty((ns, 3))
    rho, rho_s, f = materials.rho, materials.rho_s, materials.f
    for q in range(lights.shape[0]):  # lights outermost: loop constants of the sample loop
        light = light_row(lights, q)
        ambient = switches.ambient if q == 0 else (0.0, 0.0, 0.0)
        for s in range(ns):
            v = np.uint64(index[s])
            p = (points[v, 0], points[v, 1], points[v, 2])
            n = (normals[v, 0], normals[v, 1], normals[v, 2])
            material = material_row(rho, rho_s, f, mat[s])
            t = add_light(
                ambient_terms(ambient, material.rho),
                p,
                n,
                toward_viewer(p, viewer),
                light,
                material,
                switches,
            )
            i0, i1, i2 = total(t)
            if q == 0:
                rgb[s, 0], rgb[s, 1], rgb[s, 2] = i0, i1, i2
            else:
                rgb[s, 0] += i0
                rgb[s, 1] += i1
                rgb[s, 2] += i2
    return rgb


@njit(cache=True)
def _flat_pixels(face_buf, pixel_slot, face_rgb, background, color):
    height, width = face_buf.shape
    p = 0
    for j in range(height):
        for i in range(width):
            if face_buf[j, i] < 0:
                for c in range(3):
                    color[j, i, c] = background[c]
            else:
                sl = np.uint64(pixel_slot[p])
                p += 1
                for c in range(3):
                    color[j, i, c] = face_rgb[sl, c]


@njit(cache=True)
def _unlit_pixels(face_buf, face_material, mat_color, background, color):
    height, width = face_buf.shape
    for j in range(height):
        for i in range(width):
            fs = face_buf[j, i]
            if fs < 0:
                for c in range(3):
                    color[j, i, c] = background[c]
            else:
                m = face_material[np.uint64(fs)] + 1
                for c in range(3):
                    color[j, i, c] = mat_color[m, c]


@njit(cache=True)
def _phong_pixels(face_buf, bary_buf, mesh, materials, lights, viewer, switches, background, color):
    """Interpolate position and normal, renormalise, evaluate at the pixel."""
    height, width = face_buf.shape
    positions, normals, triangles = mesh.positions, mesh.normals, mesh.triangles
    face_material = mesh.face_material
    rho, rho_s, f_exp = materials.rho, materials.rho_s, materials.f
    light = light_row(lights, 0)  # hoisted
    for j in range(height):
        for i in range(width):
            fs = face_buf[j, i]
            if fs < 0:
                for c in range(3):
                    color[j, i, c] = background[c]
                continue
            f = np.uint64(fs)
            m = face_material[f] + 1
            b0, b1, b2 = bary_buf[j, i, 0], bary_buf[j, i, 1], bary_buf[j, i, 2]
            v0, v1, v2 = (
                np.uint64(triangles[f, 0]),
                np.uint64(triangles[f, 1]),
                np.uint64(triangles[f, 2]),
            )
            px = b0 * positions[v0, 0] + b1 * positions[v1, 0] + b2 * positions[v2, 0]
            py = b0 * positions[v0, 1] + b1 * positions[v1, 1] + b2 * positions[v2, 1]
            pz = b0 * positions[v0, 2] + b1 * positions[v1, 2] + b2 * positions[v2, 2]
            nx = b0 * normals[v0, 0] + b1 * normals[v1, 0] + b2 * normals[v2, 0]
            ny = b0 * normals[v0, 1] + b1 * normals[v1, 1] + b2 * normals[v2, 1]
            nz = b0 * normals[v0, 2] + b1 * normals[v1, 2] + b2 * normals[v2, 2]
            length = math.sqrt(nx * nx + ny * ny + nz * nz)
            if length > 0.0:
                nx, ny, nz = nx / length, ny / length, nz / length
            p, n = (px, py, pz), (nx, ny, nz)
            material = material_row(rho, rho_s, f_exp, m)
            v = toward_viewer(p, viewer)
            t = add_light(
                ambient_terms(switches.ambient, material.rho), p, n, v, light, material, switches
            )
            if lights.shape[0] > 1:  # only then: an array argument costs per call
                t = add_lights(t, lights, 1, p, n, v, material, switches)
            color[j, i, 0], color[j, i, 1], color[j, i, 2] = total(t)


@njit(cache=True)
def _gouraud_pixels(
    face_buf,
    bary_buf,
    mesh,
    vert_mat,
    vert_rgb,
    pixel_slots,
    materials,
    lights,
    viewer,
    switches,
    background,
    color,
):
    """Interpolate the vertex colours (:func:`_visible_vertices` slots). A vertex lit with
    another face's material (it is shared by faces of two materials) is lit again here."""
    height, width = face_buf.shape
    positions, normals, triangles = mesh.positions, mesh.normals, mesh.triangles
    face_material = mesh.face_material
    p = 0
    for j in range(height):
        for i in range(width):
            fs = face_buf[j, i]
            if fs < 0:
                for c in range(3):
                    color[j, i, c] = background[c]
                continue
            f = np.uint64(fs)
            m = face_material[f] + 1
            acc0, acc1, acc2 = 0.0, 0.0, 0.0
            for k in range(3):
                sl = np.uint64(pixel_slots[p, k])
                if vert_mat[sl] == m:
                    c0, c1, c2 = vert_rgb[sl, 0], vert_rgb[sl, 1], vert_rgb[sl, 2]
                else:
                    v = np.uint64(triangles[f, k])
                    point = (positions[v, 0], positions[v, 1], positions[v, 2])
                    normal = (normals[v, 0], normals[v, 1], normals[v, 2])
                    material = material_row(materials.rho, materials.rho_s, materials.f, m)
                    t = add_lights(
                        ambient_terms(switches.ambient, material.rho),
                        lights,
                        0,
                        point,
                        normal,
                        toward_viewer(point, viewer),
                        material,
                        switches,
                    )
                    c0, c1, c2 = total(t)
                b = bary_buf[j, i, k]
                acc0 += b * c0
                acc1 += b * c1
                acc2 += b * c2
            p += 1
            color[j, i, 0], color[j, i, 1], color[j, i, 2] = acc0, acc1, acc2
