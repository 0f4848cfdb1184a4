"""Wavefront OBJ reader: file bytes to :class:`~termshade.mesh.Mesh`.

The statements read are ``v`` (a 4th value and any further values, such as
vertex colours, are ignored), ``vn``, ``vt`` (checked, then only used to
validate face references), ``f`` in the forms ``v``, ``v/vt``, ``v//vn``,
``v/vt/vn``, ``usemtl`` and ``mtllib``. Everything else (``g``, ``o``, ``s``,
``l``, ``#`` comments, unknown statements) is ignored. Lines may end in
``\\n``, ``\\r\\n`` or ``\\r`` alone (also mixed in one file), and may be continued
with a trailing backslash; a UTF-8 byte order mark is skipped, a UTF-16 or UTF-32 file
with one is decoded. Comments may hold
any bytes; ``mtllib`` and ``usemtl`` names are UTF-8 when they are valid UTF-8,
else Latin-1 (:mod:`.text`), as MTL names are, so they match whatever each file's
encoding. Only binary (a NUL byte, or many control bytes) is "not a text file".

Index resolution: a positive index refers to the final list, so a face may
name a vertex defined further down the file; a negative index counts back
from the last element defined before the face's line, as the OBJ format says.

The parsing is done by numba kernels (:mod:`._objparse`), on one thread per
CPU for a file of several megabytes (:func:`termshade.io._parallel.max_threads`);
the Python work is proportional to the number of ``mtllib``/``usemtl``
statements, not lines.
"""

from __future__ import annotations

import itertools
import os
from functools import partial
from pathlib import Path

import numpy as np

from termshade import kernels
from termshade.errors import MeshError
from termshade.io import _objparse as K
from termshade.io._parallel import part_bounds
from termshade.io._triangulate import split_polygons
from termshade.io.mtl import read_mtl
from termshade.io.text import (
    BLOCK,
    candidate_paths,
    check_text,
    decode_name,
    line_feeds,
    line_of,
    sniff_file,
    to_utf8,
    without_bom,
)
from termshade.mesh import Material, Mesh
from termshade.threads import alongside, run_all

_KIND = {K.K_V: "v", K.K_VN: "vn", K.K_VT: "vt", K.K_F: "f"}
_NOT_FINITE = {K.K_V: "coordinate", K.K_VN: "normal", K.K_VT: "texture coordinate"}
_NEED = {K.K_V: "3 numbers", K.K_VN: "3 numbers", K.K_VT: "1 to 3 numbers"}
_QUOTE_MAX = 48


def read_bytes(path: Path) -> bytes:
    """The file's contents; a MeshError when it cannot be read."""
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise MeshError("no such file", path) from None
    except IsADirectoryError:
        raise MeshError("is a directory", path) from None
    except PermissionError:
        raise MeshError("permission denied", path) from None
    except OSError as exc:
        raise MeshError(f"cannot read: {(exc.strerror or str(exc)).lower()}", path) from None


def check_binary(data: bytes, path: Path, lo: int) -> None:
    """MeshError "not a text file" when ``data`` is binary (see :mod:`.text`);
    ``lo`` is its smallest byte (0: a NUL somewhere)."""
    check_text(data[:BLOCK] if lo else data, path)


def _quote(data: bytes, start: int, end: int) -> str:
    text = decode_name(data[start : min(end, start + 4 * _QUOTE_MAX)])
    if len(text) > _QUOTE_MAX:
        text = text[: _QUOTE_MAX - 3] + "..."
    return f"'{text}'"


def _count(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


def _error_message(err: np.ndarray, data: bytes) -> str:
    code, kind, s0, s1, t0, t1, index, count = (int(x) for x in err)
    key = _KIND[kind]
    if code == K.E_FEW_NUMBERS:
        return f"{key}: expected {_NEED[kind]}, got {_quote(data, s0, s1)}"
    if code == K.E_BAD_NUMBER:
        return f"{key}: expected a number, got {_quote(data, t0, t1)}"
    if code == K.E_NOT_FINITE:
        return f"{key}: {_NOT_FINITE[kind]} is not finite"
    if code == K.E_FEW_CORNERS:
        return f"f: expected at least 3 vertices, got {_quote(data, s0, s1)}"
    if code == K.E_BAD_REF:
        return f"f: bad vertex reference {_quote(data, t0, t1)}"
    if code == K.E_ZERO_INDEX:
        what = ("vertex", "texture", "normal")[index]
        return f"f: {what} index 0 in {_quote(data, t0, t1)} (indices start at 1)"
    if code == K.E_V_RANGE:
        return f"f: vertex index {index} out of range ({_count(count, 'vertex', 'vertices')})"
    if code == K.E_VT_RANGE:
        return (
            f"f: texture index {index} out of range "
            f"({_count(count, 'texture coordinate', 'texture coordinates')})"
        )
    if code == K.E_VN_RANGE:
        return f"f: normal index {index} out of range ({_count(count, 'normal', 'normals')})"
    raise AssertionError(f"unknown OBJ parser error code {code}")


def _blank_continuations(data: bytes) -> bytes:
    """Replace each backslash-newline by blanks of the same length (offsets kept)."""
    if b"\\" not in data:  # one memchr, cheaper than the two-byte searches
        return data
    return data.replace(b"\\\r\n", b"   ").replace(b"\\\n", b"  ")


def _mtl_names(text: str, directory: Path, looked: list[Path]) -> list[str]:
    """Split a ``mtllib`` argument into file names, allowing spaces in names.

    The whole argument wins when it names an existing file; otherwise words
    are joined until they end in ``.mtl`` or name an existing file.
    """
    if _exists(directory, text, looked):
        return [text]
    names: list[str] = []
    current: list[str] = []
    for word in text.split():
        current.append(word)
        name = " ".join(current)
        if name.lower().endswith(".mtl") or _exists(directory, name, looked):
            names.append(name)
            current = []
    if current:
        names.append(" ".join(current))
    return names


def _exists(directory: Path, name: str, looked: list[Path]) -> bool:
    """Is ``name`` a file in ``directory``? (The paths tried are added to ``looked``.)"""
    paths = candidate_paths(directory, name)
    looked.extend(paths)
    return any(p.is_file() for p in paths)


def _load_materials(
    path: Path, data: bytes, lib_span: np.ndarray, warnings: list[str], looked: list[Path]
) -> tuple[list[Material], dict[str, int]]:
    """Materials of every ``mtllib`` file, in order, and their index by name (every
    path where an MTL file was looked for is added to ``looked``)."""
    materials: list[Material] = []
    index: dict[str, int] = {}
    for start, end in lib_span:
        line = line_of(data, int(start))
        text = decode_name(data[start:end])
        for name in _mtl_names(text, path.parent, looked):
            candidates = candidate_paths(path.parent, name)
            looked.extend(candidates)
            mtl_path = next((p for p in candidates if p.is_file()), None)
            if mtl_path is None:
                warnings.append(f"{path}:{line}: no such material file '{name}'")
                continue
            try:
                found = read_mtl(mtl_path, warnings)
            except OSError as exc:
                warnings.append(
                    f"{path}:{line}: cannot read material file '{name}': "
                    f"{(exc.strerror or str(exc)).lower()}"
                )
                continue
            for material in found:
                if material.name in index:
                    materials[index[material.name]] = material
                else:
                    index[material.name] = len(materials)
                    materials.append(material)
    return materials, index


def _polygon_materials(
    path: Path,
    data: bytes,
    n_polygons: int,
    use_face: np.ndarray,
    use_span: np.ndarray,
    index: dict[str, int],
    warnings: list[str],
) -> np.ndarray:
    """Material index per file face (int32, -1 before any usemtl or unknown)."""
    values = np.full(len(use_face) + 1, -1, np.int32)
    unknown: dict[str, int] = {}  # name: where it is first used
    for u, (start, end) in enumerate(use_span):
        name = decode_name(data[start:end])
        if name in index:
            values[u + 1] = index[name]
        elif name not in unknown:
            unknown[name] = int(start)
    if unknown:  # one line for all (a missing material file makes every name unknown)
        names = ", ".join(f"'{n}'" for n in unknown)
        plural = "s" if len(unknown) > 1 else ""
        first = line_of(data, next(iter(unknown.values())))
        warnings.append(f"{path}:{first}: unknown material{plural} {names}")
    bounds = np.concatenate(([0], use_face, [n_polygons]))
    return np.repeat(values, np.diff(bounds))


def read_obj(path: str | os.PathLike[str]) -> Mesh:
    """Read a Wavefront OBJ file (and the MTL files it names).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Mesh
        ``vertices`` (V, 3) float64 in file order; ``faces`` (F, 3) int64,
        polygons split (fan when convex, else ear clipping) with ``polygon``
        (F,) int64 and ``edges`` (F,) uint8; ``normals`` (N, 3) float64 and
        ``face_normals`` (F, 3) int64 only when every corner has a normal;
        ``materials`` and ``face_material`` (F,) int32 from MTL files;
        ``warnings`` for missing MTL files and unknown material names.

    Raises
    ------
    MeshError
        With the file and 1-based line: the file is missing or binary, a
        number or face reference is malformed, an index is 0 or out of range,
        a coordinate is not finite, a face has fewer than 3 vertices, or the
        file has no faces. A malformed MTL line names the MTL file.
    """
    path = Path(path)
    if _parser(sniff_file(path)) is K:  # numba: load the kernels while the file is read
        data = alongside(
            lambda: kernels.on_numba(lambda: parse_obj(_TRIANGLE, Path("rehearsal.obj"))),
            lambda: read_bytes(path),
        )
    else:
        data = read_bytes(path)
    return parse_obj(data, path)


#: Bytes of an OBJ file per triangle, roughly (a face line and half a vertex line).
BYTES_PER_TRIANGLE = 36


def _parser(size: int):
    """The parse kernels for a file of ``size`` bytes: numba's (:data:`K`) or the twins."""
    return kernels.module(K, size // BYTES_PER_TRIANGLE)


_TRIANGLE = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def parse_obj(data: bytes, path: Path) -> Mesh:
    """:func:`read_obj` of the bytes ``data`` of the file ``path`` (MTL files are read)."""
    data = to_utf8(data)  # UTF-16 or UTF-32 with a byte order mark
    work = _blank_continuations(line_feeds(without_bom(data)))  # offsets and NULs kept
    buf = np.frombuffer(work, np.uint8)
    bounds = part_bounds(work)
    parts = list(itertools.pairwise(bounds))
    P = _parser(len(data))

    def scan(a: int, b: int) -> tuple:
        return P.byte_range(buf[a:b]), P.scan_counts(buf, a, b)

    scans = run_all([partial(scan, a, b) for a, b in parts])
    if buf.size:
        check_binary(data, path, min(r[0][0] for r in scans))
    part_counts = np.array([r[1] for r in scans]).reshape(-1, 7)
    counts = part_counts.sum(axis=0)
    starts = np.cumsum(part_counts, axis=0) - part_counts
    nv, nvn, nvt, nf, nc, nu, nl = (int(c) for c in counts)
    vertices = np.zeros((nv, 3), np.float64)
    normals = np.zeros((nvn, 3), np.float64)
    face_start = np.zeros(nf + 1, np.int64)
    cv = np.empty(nc, np.int64)
    ct = np.empty(nc if nvt else 0, np.int64)  # without vt/vn no corner can name one
    cn = np.empty(nc if nvn else 0, np.int64)
    use_face = np.zeros(nu, np.int64)
    use_span = np.zeros((nu, 2), np.int64)
    lib_span = np.zeros((nl, 2), np.int64)
    errs = np.zeros((len(parts), 8), np.int64)
    run_all(
        [
            partial(
                P.fill,
                buf,
                a,
                b,
                starts[j],
                counts,
                K.POW10,
                vertices,
                normals,
                face_start,
                cv,
                ct,
                cn,
                use_face,
                use_span,
                lib_span,
                errs[j],
            )
            for j, (a, b) in enumerate(parts)
        ]
    )
    for err in errs:  # the first error in the file
        if err[0]:
            raise MeshError(_error_message(err, data), path, line_of(data, int(err[2])))
    if nf == 0:
        raise MeshError("no faces", path)
    faces, polygon, edges, fn = split_polygons(vertices, face_start, cv, cn if nvn else cv)
    warnings: list[str] = []
    looked: list[Path] = []
    materials, index = _load_materials(path, data, lib_span, warnings, looked)
    poly_mat = _polygon_materials(path, data, nf, use_face, use_span, index, warnings)
    has_normals = nvn > 0 and bool((cn >= 0).all())
    return Mesh(
        vertices=vertices,
        faces=faces,
        polygon=polygon,
        edges=edges,
        normals=normals if has_normals else None,
        face_normals=fn if has_normals else None,
        materials=tuple(materials),
        face_material=poly_mat[polygon],
        name=path.name,
        warnings=tuple(warnings),
        companions=tuple(dict.fromkeys(os.fspath(p) for p in looked)),
    )
