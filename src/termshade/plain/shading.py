"""The illumination equation and the shading models in numpy: twin of :mod:`termshade.shading`.

:func:`shade` takes exactly the arguments of the kernel ``termshade.shading.shade``
and writes the same colours into the same buffer. It is written to be read
next to the spec (sections 2 and 7 of ``spec/shading.md``):

- :func:`illuminate` is the equation, per RGB channel j,

      I_j = I_a,j rho_j + sum over lights  I_Q,j (rho_j max(q.n, 0) + rho_s S)

  with ``S = max(r.v, 0)^f`` (Phong) or ``max(n.h, 0)^f`` (Blinn), and no
  diffuse or specular term where ``q.n <= 0``;
- :func:`shade` decides where it is evaluated: once per visible face (flat),
  once per visible vertex (Gouraud), once per covered pixel (Phong).

All vectors are in the model's object space (lights and eye were moved
there, see ``docs/decisions.md``, "Lighting"). Inside this module a set of N
vectors is stored component-first, shape (3, N), so that ``x, y, z = p``
are contiguous rows; a vector that is the same for every point (a
directional light, an orthographic viewer) has shape (3, 1) and broadcasts.

The results equal the kernel's bit for bit with one light (the operations
are done in the kernel's order); with several lights, flat and Gouraud
shading may differ by an ulp, because the kernel sums each light's total
there while this module sums the ambient, diffuse and specular terms first.
"""

from __future__ import annotations

import numpy as np

from termshade.lighting import (
    LIGHT_NONE,
    LIGHT_POINT,
    SPEC_BLINN,
    SPEC_NONE,
    SPEC_PHONG,
    Switches,
    Viewer,
)
from termshade.shading import FLAT, GOURAUD, PHONG, UNLIT, MaterialTables, ShadedMesh

__all__ = ["FLAT", "GOURAUD", "PHONG", "UNLIT", "illuminate", "power", "shade", "unit"]

#: Whole exponents up to this are evaluated by repeated squaring (as lighting.power).
MAX_SQUARED_EXPONENT = 4096


# --- vectors -----------------------------------------------------------------------------


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a . b`` per column of (3, N) (or (3, 1)) arrays, summed x, y, z in that order."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def unit(a: np.ndarray) -> np.ndarray:
    """The columns of ``a`` (3, N) scaled to length 1; zero (or inf, NaN) columns become 0.

    As the kernels' ``lighting._unit``: ``a / |a|`` computed as ``a * (1 / |a|)``;
    where ``|a|^2`` would over- or underflow, ``a`` is first divided by its
    largest component.
    """
    with np.errstate(all="ignore"):  # IEEE results, as in the kernels; fixed up below
        length2 = dot(a, a)
        out = a * (1.0 / np.sqrt(length2))
    if not (length2.min(initial=1.0) > 1e-280 and length2.max(initial=1.0) < 1e280):
        odd = ~((length2 > 1e-280) & (length2 < 1e280))
        out[:, odd] = _unit_scaled(a[:, odd])
    return out


def _unit_scaled(a: np.ndarray) -> np.ndarray:
    big = np.abs(a).max(axis=0)
    ok = (big > 0.0) & (big < np.inf)
    out = np.zeros_like(a)
    s = a[:, ok] * (1.0 / big[ok])
    out[:, ok] = s * (1.0 / np.sqrt(dot(s, s)))
    return out


def power(x: np.ndarray, f: float | np.ndarray) -> np.ndarray:
    """``x ** f`` for x >= 0, ``0 ** 0 = 1``, as the kernels' ``lighting.power``.

    A whole exponent (up to :data:`MAX_SQUARED_EXPONENT`) is evaluated by
    repeated squaring, bit for bit as the kernel does; others by ``pow``.

    Parameters
    ----------
    x : ndarray, shape (N,), float64
    f : float, or ndarray of shape (N,), float64
    """
    f = np.asarray(f, np.float64)
    if f.ndim and len(f) and (f == f[0]).all():
        f = f[:1].reshape(())  # one exponent for all: the loop below with scalars
    if f.ndim == 0:
        n = int(f) if np.isfinite(f) else None
        if n is None or n != f or n > MAX_SQUARED_EXPONENT:
            return x**f
        result = None  # x ** n = the product of x ** (2 ** k) over the bits k of n
        while n > 0:
            if n & 1:
                result = x if result is None else result * x
            n >>= 1
            if n:
                x = x * x
        return np.ones_like(x) if result is None else result
    whole = (np.trunc(f) == f) & (f <= MAX_SQUARED_EXPONENT)
    ns = np.where(whole, f, 0.0).astype(np.int64)
    result = np.ones_like(x)
    square = x  # x ** (2 ** k) at step k
    while (ns > 0).any():
        bit = (ns > 0) & (ns & 1 == 1)
        result = np.where(bit, result * square, result)
        square = square * square
        ns >>= 1
    if not whole.all():
        result = np.where(whole, result, x**f)
    return result


# --- the illumination equation -----------------------------------------------------------


def toward_viewer(p: np.ndarray, viewer: Viewer) -> np.ndarray:
    """v: unit vectors from the points ``p`` (3, N) to the eye (perspective), or the
    constant ``viewer.direction`` (orthographic, shape (3, 1))."""
    if viewer.perspective:
        return unit(np.asarray(viewer.eye, np.float64).reshape(3, 1) - p)
    return np.asarray(viewer.direction, np.float64).reshape(3, 1)


def highlight(
    q: np.ndarray,
    n: np.ndarray,
    v: np.ndarray,
    qn: np.ndarray,
    f: float | np.ndarray,
    specular: int,
) -> np.ndarray:
    """S, the specular factor (before ``q.n > 0`` is tested).

    Phong: ``S = max(r.v, 0)^f`` with the reflection ``r = 2 (q.n) n - q``;
    Blinn: ``S = max(n.h, 0)^f`` with the halfway vector ``h = (q + v) / |q + v|``,
    and S = 0 where ``q + v = 0``; none: S = 0.

    Parameters
    ----------
    q, n, v : ndarray, shape (3, N) or (3, 1), float64
        Unit vectors to the light, normal, to the viewer.
    qn : ndarray, shape (N,), float64
        q . n.
    """
    if specular == SPEC_PHONG:
        r = 2.0 * qn * n - q
        return power(np.maximum(dot(r, v), 0.0), f)
    if specular == SPEC_BLINN:
        h = q + v
        h_length = np.sqrt(dot(h, h))
        with np.errstate(divide="ignore", invalid="ignore"):
            nh = dot(h, n) / h_length
        s = power(np.maximum(nh, 0.0), f)
        return np.where(h_length > 0.0, s, 0.0)
    return np.zeros(np.shape(qn))


def illuminate(
    p: np.ndarray,
    n: np.ndarray,
    rho: np.ndarray,
    rho_s: float | np.ndarray,
    f: float | np.ndarray,
    lights: np.ndarray,
    viewer: Viewer,
    switches: Switches,
) -> np.ndarray:
    """I, the unclamped R, G, B intensity at N surface points (spec section 2).

    Parameters
    ----------
    p, n : ndarray, shape (3, N), float64
        Points and their unit normals (a zero normal gets the ambient term only).
    rho : ndarray, shape (3, N) or (3, 1), float64
        rho_a = rho_d = k * c per channel.
    rho_s, f : float, or ndarray of shape (N,)
        Specular coefficient and exponent.
    lights : ndarray, shape (L, 7), float64
        :attr:`termshade.lighting.LightArrays.table`: kind, position (point
        light) or unit q (directional), I_Q per channel.
    viewer : termshade.lighting.Viewer
    switches : termshade.lighting.Switches

    Returns
    -------
    ndarray, shape (3, N), float64
    """
    v = toward_viewer(p, viewer)
    diffuse, specular = switches.diffuse, switches.specular_model
    I_a = np.asarray(switches.ambient, np.float64).reshape(3, 1)
    ambient_term = I_a * rho
    diffuse_term = np.zeros(p.shape)
    specular_term = np.zeros(p.shape)
    for kind, lx, ly, lz, c0, c1, c2 in lights:
        if kind == LIGHT_NONE:
            continue
        L = np.array([[lx], [ly], [lz]])
        q = unit(L - p) if kind == LIGHT_POINT else L  # a light at p itself: q = 0
        I_Q = np.array([[c0], [c1], [c2]])
        # this light adds I_Q (rho max(q.n, 0) + rho_s S), and nothing where q.n <= 0
        qn = dot(q, n)
        qn_lit = np.where(qn > 0.0, qn, 0.0)
        if diffuse:
            diffuse_term += I_Q * rho * qn_lit
        if specular != SPEC_NONE:
            S = np.where(qn > 0.0, highlight(q, n, v, qn, f, specular), 0.0)
            specular_term += I_Q * rho_s * S
    return ambient_term + diffuse_term + specular_term


# --- where it is evaluated ---------------------------------------------------------------


def distinct(keys: np.ndarray, n_keys: int) -> tuple[np.ndarray, np.ndarray]:
    """The distinct values of ``keys`` and where each element is among them.

    Parameters
    ----------
    keys : ndarray, shape (N,), integer in [0, n_keys)

    Returns
    -------
    values : ndarray, shape (K,), int64, ascending
    index : ndarray, shape (N,), intp
        ``values[index] == keys``.
    """
    if n_keys > 8 * len(keys) + 65536:  # few keys from a large range: sort them
        values, index = np.unique(keys, return_inverse=True)
        return values.astype(np.int64), index.reshape(-1)
    present = np.zeros(n_keys, bool)
    present[keys] = True
    values = np.flatnonzero(present)
    number = np.empty(n_keys, np.intp)
    number[values] = np.arange(len(values))
    return values.astype(np.int64), number[keys]


def _gather(a: np.ndarray, index: np.ndarray) -> np.ndarray:
    """Rows ``index`` (M,) of ``a`` (N, 3) as a contiguous (3, M) array of components."""
    return np.ascontiguousarray(np.take(a, index, axis=0).T)


def material_columns(row: np.ndarray, mat_rho: np.ndarray, mat_rs: np.ndarray, mat_f: np.ndarray):
    """rho (3, N), rho_s (N,) and f (N,) of the material rows ``row`` (N,);
    (3, 1) and scalars when all N use one row."""
    if len(row) and (row == row[0]).all():
        m = row[0]
        return mat_rho[m].reshape(3, 1), float(mat_rs[m]), float(mat_f[m])
    return _gather(mat_rho, row), mat_rs.take(row), mat_f.take(row)


def shade(
    face_buf: np.ndarray,
    bary_buf: np.ndarray,
    model: int,
    mesh: ShadedMesh,
    materials: MaterialTables,
    lights: np.ndarray,
    viewer: Viewer,
    switches: Switches,
    background: np.ndarray,
    color: np.ndarray,
) -> None:
    """Colour every pixel of the visibility buffer (the arguments of ``termshade.shading.shade``).

    Parameters
    ----------
    face_buf : ndarray, shape (H, W), int32
        Visible triangle per pixel, -1 for the background.
    bary_buf : ndarray, shape (H, W, 3), float32
        Barycentric weights of the pixel on that triangle (read where face_buf >= 0).
    model : int
        FLAT, GOURAUD, PHONG, or UNLIT (material colour, for fill/wire/cull).
    mesh : termshade.shading.ShadedMesh
        Shading vertices, their unit normals, triangles, face normals, centroids and
        materials, in object space.
    materials : termshade.shading.MaterialTables
        Row 0 the scene's material, row i + 1 the mesh's material i.
    lights : ndarray, shape (L, 7), float64, L >= 1
        :attr:`termshade.lighting.LightArrays.table`.
    viewer : termshade.lighting.Viewer
    switches : termshade.lighting.Switches
    background : ndarray, shape (3,), float64
    color : ndarray, shape (H, W, 3), float32
        Out: linear, unclamped intensities.
    """
    with np.errstate(all="ignore"):  # IEEE arithmetic without warnings, as in the kernel
        _shade(
            face_buf,
            bary_buf,
            model,
            mesh,
            materials,
            (lights, viewer, switches),
            background,
            color,
        )


def _shade(face_buf, bary_buf, model, mesh, materials, light, background, color) -> None:
    pixel = np.flatnonzero(face_buf.reshape(-1) >= 0)  # (P,): covered pixels, scan order
    face = face_buf.reshape(-1).take(pixel).astype(np.intp)
    terms = (materials.rho, materials.rho_s, materials.f, *light)
    if model == FLAT:
        rgb = _flat(face, mesh.face_normal, mesh.face_centroid, mesh.face_material, *terms)
    elif model == GOURAUD:
        rgb = _gouraud(
            face,
            pixel,
            bary_buf,
            mesh.positions,
            mesh.normals,
            mesh.triangles,
            mesh.face_material,
            *terms,
        )
    elif model == PHONG:
        rgb = blockwise(
            len(face),
            lambda s: _phong(
                face[s],
                _weights(bary_buf, pixel[s]),
                mesh.positions,
                mesh.normals,
                mesh.triangles,
                mesh.face_material,
                *terms,
            ),
        )
    else:
        rgb = np.take(materials.color, mesh.face_material.take(face) + 1, axis=0).T
    _write(color, pixel, rgb, background)


#: Pixels (or samples) evaluated at a time: the temporaries stay in the cache (and in
#: memory the process already has).
BLOCK = 8192


def blockwise(n: int, evaluate) -> np.ndarray:
    """``evaluate(s)`` (3, m) for the slices s of ``range(n)`` of :data:`BLOCK` items,
    side by side: shape (3, n)."""
    out = np.empty((3, n))
    for start in range(0, n, BLOCK):
        s = slice(start, min(start + BLOCK, n))
        out[:, s] = evaluate(s)
    return out


def _weights(bary_buf: np.ndarray, pixel: np.ndarray) -> np.ndarray:
    """The barycentric weights (3, P) float64 of the pixels ``pixel`` (flat indices)."""
    b = np.take(bary_buf.reshape(-1, 3), pixel, axis=0)
    return np.array(b.T, np.float64, order="C")  # float32 -> float64 is exact


def _write(color: np.ndarray, pixel: np.ndarray, rgb: np.ndarray, background) -> None:
    """color = background, then ``rgb`` (3, P) at the pixels ``pixel`` (flat indices)."""
    if not color.flags.c_contiguous:  # no flat view to write through
        covered = np.zeros(color.shape[:2], bool)
        covered.reshape(-1)[pixel] = True
        color[~covered] = background
        color[covered] = rgb.T
        return
    if color.size:
        color[0] = background  # one row, then copied: much faster than broadcasting (3,)
        color[1:] = color[0]
    flat = color.reshape(-1, 3)
    for c in range(3):
        flat[:, c][pixel] = rgb[c]


def _flat(face, face_normal, face_centroid, face_material, mat_rho, mat_rs, mat_f, *light):
    """Flat: each visible face lit once, at its centroid with its face normal."""
    faces, slot = distinct(face, len(face_normal))
    row = face_material.take(faces) + 1
    rgb = blockwise(
        len(faces),
        lambda s: illuminate(
            _gather(face_centroid, faces[s]),
            _gather(face_normal, faces[s]),
            *material_columns(row[s], mat_rho, mat_rs, mat_f),
            *light,
        ),
    )
    return np.take(rgb, slot, axis=1)


def _gouraud(
    face,
    pixel,
    bary_buf,
    positions,
    normals,
    triangles,
    face_material,
    mat_rho,
    mat_rs,
    mat_f,
    *light,
):
    """Gouraud: each visible vertex lit once (per material of the faces showing it),
    the unclamped colours interpolated with the pixel's barycentric weights."""
    faces, face_slot = distinct(face, len(triangles))
    rows = len(mat_rho)
    row = face_material.take(faces) + 1  # (K,)
    corner_key = np.take(triangles, faces, axis=0) * rows + row[:, None]  # (K, 3): vertex, row
    keys, corner_slot = distinct(corner_key.reshape(-1), len(positions) * rows)
    vertex, vertex_row = keys // rows, keys % rows
    vertex_rgb = blockwise(
        len(keys),
        lambda s: illuminate(
            _gather(positions, vertex[s]),
            _gather(normals, vertex[s]),
            *material_columns(vertex_row[s], mat_rho, mat_rs, mat_f),
            *light,
        ),
    )
    corner_slot = corner_slot.reshape(-1, 3)

    def interpolate(s):
        b0, b1, b2 = _weights(bary_buf, pixel[s])
        c0, c1, c2 = np.take(corner_slot, face_slot[s], axis=0).T  # the pixel's 3 vertices
        return (
            0.0
            + b0 * np.take(vertex_rgb, c0, axis=1)
            + b1 * np.take(vertex_rgb, c1, axis=1)
            + b2 * np.take(vertex_rgb, c2, axis=1)
        )

    return blockwise(len(face), interpolate)


def _interpolate(a: np.ndarray, corner: np.ndarray, bary: np.ndarray) -> np.ndarray:
    """``b0 a[c0] + b1 a[c1] + b2 a[c2]`` (3, P) for the corners ``corner`` (3, P) of the
    rows of ``a`` (S, 3), with the weights ``bary`` (3, P)."""
    out = _gather(a, corner[0])
    out *= bary[0]
    for k in (1, 2):
        term = _gather(a, corner[k])
        term *= bary[k]
        out += term
    return out


def _phong(
    face, bary, positions, normals, triangles, face_material, mat_rho, mat_rs, mat_f, *light
):
    """Phong: position and normal interpolated at each pixel, the normal renormalised,
    the equation evaluated there."""
    corner = np.take(triangles, face, axis=0).T  # (3, P)
    p, n = _interpolate(positions, corner, bary), _interpolate(normals, corner, bary)
    length = np.sqrt(dot(n, n))
    np.divide(n, length, out=n, where=length > 0.0)  # renormalised (a zero normal stays 0)
    row = face_material.take(face) + 1
    return illuminate(p, n, *material_columns(row, mat_rho, mat_rs, mat_f), *light)
