"""termshade's own PLY reader (ASCII, binary little and big endian).

The header is read here; the body by the numba kernels of
:mod:`termshade.io._plyparse`. Like the OBJ reader it merges nothing: the
mesh has the file's vertices in file order. Faces (``vertex_indices`` or
``vertex_index`` lists of the ``face`` element) may be polygons and are split
as OBJ polygons are (fan when convex, else ear clipping). Vertex normals
(``nx``, ``ny``, ``nz``) are used when all three are present; every other
element and property is read and dropped.

Errors name the header line or, in an ASCII body, the line of the bad value;
in a binary body, the element and item.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from termshade import kernels, speedups
from termshade.classcache import dataclass
from termshade.errors import MeshError
from termshade.io import _plyparse as K
from termshade.io._objparse import POW10
from termshade.io._parallel import max_threads
from termshade.io._triangulate import split_polygons
from termshade.io.obj import read_bytes
from termshade.io.text import (
    BLOCK,
    check_text,
    line_of,
    sniff_file,
    text_lines,
    to_utf8,
    wide_encoding,
)
from termshade.mesh import Mesh
from termshade.threads import alongside, run_all

#: PLY scalar types (both spellings of the PLY spec) -> kernel type code.
TYPES = {
    "char": K.T_INT8,
    "int8": K.T_INT8,
    "uchar": K.T_UINT8,
    "uint8": K.T_UINT8,
    "short": K.T_INT16,
    "int16": K.T_INT16,
    "ushort": K.T_UINT16,
    "uint16": K.T_UINT16,
    "int": K.T_INT32,
    "int32": K.T_INT32,
    "uint": K.T_UINT32,
    "uint32": K.T_UINT32,
    "float": K.T_FLOAT32,
    "float32": K.T_FLOAT32,
    "double": K.T_FLOAT64,
    "float64": K.T_FLOAT64,
}
_TYPE_NAMES = {
    K.T_INT8: "char",
    K.T_UINT8: "uchar",
    K.T_INT16: "short",
    K.T_UINT16: "ushort",
    K.T_INT32: "int",
    K.T_UINT32: "uint",
    K.T_FLOAT32: "float",
    K.T_FLOAT64: "double",
}
FORMATS = ("ascii", "binary_little_endian", "binary_big_endian")
#: An ASCII value needs at least a digit and a separator.
ASCII_VALUE_BYTES = 2
_VERTEX_TARGETS = {"x": K.X, "y": K.Y, "z": K.Z, "nx": K.NX, "ny": K.NY, "nz": K.NZ}
_CORNER_LISTS = ("vertex_indices", "vertex_index")
_QUOTE = 40
#: The line that ends the header: the word alone (a comment may contain it), and its
#: line end (LF, CR LF or CR alone; group 1).
_END_HEADER = re.compile(rb"(?:^|(?<=[\r\n]))end_header[ \t]*(\r\n|\n|\r|$)", re.M)
#: The line end of the header's first line.
_FIRST_LINE_END = re.compile(rb"\r\n|\n|\r")
#: Largest element count accepted (counts are int64 in the kernels).
MAX_COUNT = 1 << 62


@dataclass(frozen=True)
class Property:
    name: str
    type: int  # value type code
    count_type: int  # list count type code, -1 for a scalar
    line: int


@dataclass(frozen=True)
class Element:
    name: str
    count: int
    line: int
    properties: tuple[Property, ...]

    def min_bytes(self, ascii_: bool) -> int:
        """Fewest bytes one item can take (a list may be empty: its count only)."""
        return sum(
            ASCII_VALUE_BYTES
            if ascii_
            else int(K.SIZES[p.type if p.count_type < 0 else p.count_type])
            for p in self.properties
        )


@dataclass(frozen=True)
class Header:
    format: str
    elements: tuple[Element, ...]
    body: int  # offset of the first byte after the end_header line
    lines: int  # lines of the header, end_header included


def _quote(text: str) -> str:
    text = " ".join(text.split())
    return f"'{text if len(text) <= _QUOTE else text[: _QUOTE - 3] + '...'}'"


def read_header(data: bytes, path: Path) -> Header:
    """Parse and check the header, including every count against the body's size
    (before anything of that size is allocated)."""
    found = _header_end(data)
    if found is None:
        check_text(data[:BLOCK], path)
        raise MeshError("ply: no end_header line", path)
    end, body = found
    check_text(data, path, end)
    # comments may be in any encoding; a keyword that is not ASCII is an unknown line
    lines = [line.decode("utf-8", "replace") for line in text_lines(data[:end])]
    if lines[0].strip().lower() != "ply":
        raise MeshError("ply: first line is not 'ply'", path, 1)
    fmt = lines[1].split() if len(lines) > 1 else []
    if len(fmt) != 3 or fmt[0] != "format" or fmt[1] not in FORMATS:
        raise MeshError(
            f"ply: expected 'format ascii|binary_little_endian|binary_big_endian "
            f"1.0', got {_quote(lines[1] if len(lines) > 1 else '')}",
            path,
            2,
        )
    if fmt[2] not in ("1.0", "1"):
        raise MeshError(f"ply: format version {_quote(fmt[2])} is not 1.0 (the only one)", path, 2)
    elements: list[tuple[Element, list[Property]]] = []
    for lineno, raw in enumerate(lines[2:], start=3):
        words = raw.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        if words[0] == "element":
            elements.append((_element(words, raw, path, lineno), []))
        elif words[0] == "property":
            if not elements:
                raise MeshError("ply: property before any element", path, lineno)
            prop = _property(words, raw, path, lineno)
            if any(q.name == prop.name for q in elements[-1][1]):
                raise MeshError(
                    f"ply: element {elements[-1][0].name}: property {prop.name} appears twice",
                    path,
                    lineno,
                )
            elements[-1][1].append(prop)
        else:
            raise MeshError(f"ply: unknown header line {_quote(raw)}", path, lineno)
    header = Header(
        fmt[1],
        tuple(Element(e.name, e.count, e.line, tuple(ps)) for e, ps in elements),
        body,
        len(lines),
    )
    _check_sizes(header, len(data) - body, path)
    return header


def _header_end(data: bytes) -> tuple[int, int] | None:
    """Offsets of the ``end_header`` line and of the body after it, or None.

    The header's lines end as its first line does, so that a binary body
    after ``end_header`` CR may start with a LF byte.
    """
    found = _END_HEADER.search(data)
    if found is None:
        return None
    if found.group(1) == b"\r\n":
        first = _FIRST_LINE_END.search(data)
        if first is not None and first.group() == b"\r":
            return found.start(), found.start(1) + 1
    return found.start(), found.end()


def header_end(block: bytes) -> int:
    """Where the text of a PLY file ends in its first block (for :func:`.sniff_file`)."""
    found = _header_end(block)
    return len(block) if found is None else found[0]


def _element(words: list[str], raw: str, path: Path, lineno: int) -> Element:
    if len(words) != 3:
        raise MeshError(f"ply: expected 'element NAME COUNT', got {_quote(raw)}", path, lineno)
    try:
        count = int(words[2])
    except ValueError:
        count = -1
    if count < 0:
        raise MeshError(
            f"ply: element {words[1]}: count {_quote(words[2])} is not a non-negative integer",
            path,
            lineno,
        )
    if count > MAX_COUNT:
        raise MeshError(
            f"ply: element {words[1]}: count {_quote(words[2])} is too large", path, lineno
        )
    return Element(words[1], count, lineno, ())


def _property(words: list[str], raw: str, path: Path, lineno: int) -> Property:
    if len(words) == 3 and words[1] in TYPES:
        return Property(words[2], TYPES[words[1]], -1, lineno)
    if len(words) == 5 and words[1] == "list" and words[2] in TYPES and words[3] in TYPES:
        if TYPES[words[2]] >= K.T_FLOAT32:
            raise MeshError(f"ply: list count type {words[2]} is not an integer type", path, lineno)
        return Property(words[4], TYPES[words[3]], TYPES[words[2]], lineno)
    raise MeshError(
        f"ply: expected 'property TYPE NAME' or 'property list TYPE TYPE NAME', got {_quote(raw)}",
        path,
        lineno,
    )


def _check_sizes(header: Header, body: int, path: Path) -> None:
    ascii_ = header.format == "ascii"
    remaining = body + (1 if ascii_ else 0)  # the last ASCII value needs no separator
    for e in header.elements:
        size = e.min_bytes(ascii_)
        if size == 0:
            continue
        most = remaining // size
        if e.count > most:
            held = f"{body} byte" if body == 1 else f"{body} bytes"
            raise MeshError(
                f"ply: element {e.name}: header claims {e.count} but the {held} "
                f"of data hold at most {most}",
                path,
                e.line,
            )
        remaining -= e.count * size


def _tables(
    header: Header, path: Path
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, int, bool]:
    """The kernels' element counts (E,), property starts (E + 1,) and property
    table (P, 4), and the numbers of vertices and faces, and whether normals come."""
    vertex = next((e for e in header.elements if e.name == "vertex"), None)
    face = next((e for e in header.elements if e.name == "face"), None)
    if vertex is None:
        raise MeshError("ply: no vertex element", path)
    names = {p.name for p in vertex.properties if p.count_type < 0}
    missing = [c for c in ("x", "y", "z") if c not in names]
    if missing:
        raise MeshError(
            f"ply: element vertex has no property {', '.join(missing)}", path, vertex.line
        )
    has_normals = {"nx", "ny", "nz"} <= names
    corner_list = None
    if face is not None:
        corner_list = next(
            (p for p in face.properties if p.name in _CORNER_LISTS and p.count_type >= 0), None
        )
        if corner_list is None:
            raise MeshError(
                "ply: element face has no list property vertex_indices", path, face.line
            )
        if corner_list.type >= K.T_FLOAT32:
            raise MeshError(
                f"ply: {corner_list.name} must be a list of integers", path, corner_list.line
            )
    rows, starts = [], [0]
    for e in header.elements:
        seen: set[str] = set()
        for p in e.properties:
            target = K.DROP
            if e is vertex and p.count_type < 0 and p.name not in seen:
                target = _VERTEX_TARGETS.get(p.name, K.DROP)
                if target >= K.NX and not has_normals:
                    target = K.DROP
            elif e is face and p is corner_list:
                target = K.CORNERS
            seen.add(p.name)
            rows.append((int(p.count_type >= 0), p.type, max(p.count_type, 0), target))
        starts.append(len(rows))
    counts = np.array([e.count for e in header.elements], np.int64)
    table = np.array(rows, np.int64).reshape(-1, 4)
    return (
        counts,
        np.array(starts, np.int64),
        table,
        vertex.count,
        0 if face is None else face.count,
        has_normals,
    )


def _error(err: np.ndarray, data: bytes, header: Header, path: Path) -> MeshError:
    code, start, end, e, item, value = (int(err[k]) for k in (0, 1, 2, 3, 4, 6))
    element = header.elements[e]
    where = f"element {element.name}, item {item + 1} of {element.count}"
    line = None
    if header.format == "ascii":
        line = line_of(data, min(start, len(data)))
        if code == K.E_TRUNCATED:
            line = line_of(data, len(data.rstrip()))
        where = element.name
    token = data[start:end].decode("utf-8", "replace")
    token = token if len(token) <= _QUOTE else token[: _QUOTE - 3] + "..."
    if code == K.E_TRUNCATED:
        what = f"data ends inside element {element.name}, item {item + 1} of {element.count}"
    elif code == K.E_NOT_FINITE:
        what = (
            f"{where}: coordinate is not finite"
            if header.format != "ascii"
            else f"{where}: coordinate '{token}' is not finite"
        )
    elif code == K.E_BAD_NUMBER:
        what = f"{where}: '{token}' is not a number"
    elif code == K.E_BAD_COUNT:
        what = (
            f"{where}: list count '{token}' is not a non-negative integer"
            if header.format == "ascii"
            else f"{where}: list count {value} is negative"
        )
    elif code == K.E_BAD_INDEX:
        what = f"{where}: vertex index '{token}' is not an integer"
    elif code == K.E_FEW_CORNERS:
        what = f"{where}: a face of {value} vertices (at least 3 needed)"
    elif code == K.E_NOT_INTEGER:
        what = f"{where}: '{token}' is not an integer (the property is {_TYPE_NAMES[int(err[5])]})"
    elif code == K.E_TYPE_RANGE:
        what = f"{where}: {value} is out of range for {_TYPE_NAMES[int(err[5])]}"
    elif code == K.E_INDEX_RANGE:
        n = header.elements[[x.name for x in header.elements].index("vertex")].count
        what = f"{where}: vertex index {value} out of range ({n} vertices)"
    else:
        raise AssertionError(f"unknown PLY parser error code {code}")
    return MeshError(f"ply: {what}", path, line)


_NUMPY_TYPES = {
    K.T_INT8: "i1",
    K.T_UINT8: "u1",
    K.T_INT16: "i2",
    K.T_UINT16: "u2",
    K.T_INT32: "i4",
    K.T_UINT32: "u4",
    K.T_FLOAT32: "f4",
    K.T_FLOAT64: "f8",
}


def _binary_records(
    data: bytes, header: Header, table: np.ndarray, starts: np.ndarray, nv: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """The binary body read as numpy records, when every list of an element has the
    length of its first item's (the usual case: all triangles). None when it has not,
    or when anything is wrong (the kernel then finds and reports it).

    Returns the results of :func:`~termshade.io._plyparse.parse_binary`.
    """
    order = "<" if header.format == "binary_little_endian" else ">"
    offset, n = header.body, len(data)
    vertices = normals = face_start = cv = None
    for e, element in enumerate(header.elements):
        rows = table[starts[e] : starts[e + 1]]
        if not len(rows):
            continue  # no properties: no bytes
        fields: list[tuple[Any, ...]] = []  # numpy record fields (name, type[, shape])
        for k, (is_list, vtype, ctype, _) in enumerate(rows):
            if not is_list:
                fields.append((f"p{k}", order + _NUMPY_TYPES[vtype]))
                continue
            at = offset + np.dtype(fields).itemsize  # the first item's count
            size = int(K.SIZES[ctype])
            if element.count == 0 or at + size > n:
                return None
            m = int(np.frombuffer(data, order + _NUMPY_TYPES[ctype], 1, at)[0])
            if m < 0 or m > n:
                return None
            fields += [
                (f"n{k}", order + _NUMPY_TYPES[ctype]),
                (f"p{k}", order + _NUMPY_TYPES[vtype], (m,)),
            ]
        dtype = np.dtype(fields)
        if offset + dtype.itemsize * element.count > n:
            return None
        rec = np.frombuffer(data, dtype, element.count, offset)
        offset += dtype.itemsize * element.count
        for k, (is_list, _, _, target) in enumerate(rows):
            if is_list and (rec[f"n{k}"] != rec[f"n{k}"][:1]).any():
                return None
            if target in (K.X, K.Y, K.Z):
                vertices = np.empty((nv, 3)) if vertices is None else vertices
                vertices[:, target] = rec[f"p{k}"]
            elif target in (K.NX, K.NY, K.NZ):
                normals = np.empty((nv, 3)) if normals is None else normals
                normals[:, target - K.NX] = rec[f"p{k}"]
            elif target == K.CORNERS:
                corners = rec[f"p{k}"]
                m = corners.shape[1]
                if m < 3 or np.issubdtype(corners.dtype, np.floating):
                    return None
                cv = corners.astype(np.int64).reshape(-1)
                face_start = np.arange(element.count + 1, dtype=np.int64) * m
    if vertices is None or not np.isfinite(vertices).all():
        return None
    if cv is not None and cv.size and (int(cv.min()) < 0 or int(cv.max()) >= nv):
        return None
    if normals is None:
        normals = np.zeros((0, 3))
    if cv is None or face_start is None:  # (set together)
        cv, face_start = np.zeros(0, np.int64), np.zeros(1, np.int64)
    return vertices, normals, face_start, cv


def read_ply(path: str | os.PathLike[str]) -> Mesh:
    """Read a PLY file.

    Returns
    -------
    Mesh
        ``vertices`` (V, 3) float64 in file order; ``faces`` (F, 3) int64 with
        ``polygon`` (F,) and ``edges`` (F,) as for OBJ polygons; ``normals``
        (V, 3) and ``face_normals = faces`` when the vertices have nx, ny, nz
        (all finite; else they are dropped with a ``warnings`` entry).

    Raises
    ------
    MeshError
        With the file and line: a malformed header, a count the file's size
        cannot hold, a bad or non-finite number, a face with fewer than three
        vertices or an index out of range, data that ends early, no faces.
    """
    path = Path(path)
    size = sniff_file(path, header_end)  # a binary header is refused before reading
    if _parser(size) is K:  # numba: load the kernels while the file is read
        data = alongside(lambda: kernels.on_numba(_rehearse), lambda: read_bytes(path))
    else:
        data = read_bytes(path)
    return parse_ply(data, path)


#: Bytes of a PLY file per triangle, roughly (ASCII; binary files are smaller).
BYTES_PER_TRIANGLE = 30


def _parser(size: int):
    """The body kernels for a file of ``size`` bytes: numba's (:data:`K`) or the twins."""
    return kernels.module(K, size // BYTES_PER_TRIANGLE)


def _rehearse() -> None:
    parse_ply(_TRIANGLE, Path("rehearsal.ply"))
    K.line_end(np.frombuffer(_TRIANGLE, np.uint8), 0, 1)  # used for large ASCII files


_TRIANGLE = (
    b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    b"property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
    b"end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
)


#: Smallest ASCII body read in two parts (vertices and faces) on two threads (when
#: :func:`~termshade.io._parallel.max_threads` allows two).
SPLIT_BODY = 4 << 20


def _parse_ascii(
    data: bytes, buf: np.ndarray, header: Header, tables: tuple, err: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The ASCII body; for a large ``vertex`` + ``face`` file, both elements at once.

    The face element is taken to start after as many lines as there are
    vertices (one item per line, as writers do). That guess is checked: the
    vertex part must end, blanks aside, where the face part began; else the
    body is read again in one piece (an item may span lines). The vertex part's
    errors come first, as they do in one piece.
    """
    names = [e.name for e in header.elements]
    cut = -1
    P = _parser(len(data))
    if names == ["vertex", "face"] and len(data) - header.body >= SPLIT_BODY and max_threads() > 1:
        cut = P.line_end(buf, header.body, header.elements[0].count)
    if cut < 0:
        return P.parse_ascii(buf, header.body, 0, len(names), *tables, err)[:4]
    errs = np.zeros((2, 7), np.int64)
    (vertices, normals, _, _, end), (_, _, face_start, cv, _) = run_all(
        [
            lambda: P.parse_ascii(buf, header.body, 0, 1, *tables, errs[0]),
            lambda: P.parse_ascii(buf, cut, 1, 2, *tables, errs[1]),
        ]
    )
    if errs[0, 0] == 0 and (end > cut or data[end:cut].strip()):
        return P.parse_ascii(buf, header.body, 0, len(names), *tables, err)[:4]
    err[:] = errs[0] if errs[0, 0] else errs[1]
    return vertices, normals, face_start, cv


def parse_ply(data: bytes, path: Path) -> Mesh:
    """:func:`read_ply` of the bytes ``data`` of the file ``path``."""
    if not data:
        raise MeshError("no faces (empty file)", path)
    wide = wide_encoding(data)
    data = to_utf8(data)  # UTF-16 or UTF-32 with a byte order mark: text, so ASCII PLY
    if wide and re.search(rb"\A[^\n\r]*[\r\n]+format[ \t]+binary", data):
        raise MeshError(
            f"ply: a {wide[:6].upper()} file must be 'format ascii' (a binary body is not text)",
            path,
            2,
        )
    header = read_header(data, path)
    counts, starts, table, nv, nf, has_normals = _tables(header, path)
    if nf == 0:
        raise MeshError("no faces", path)
    buf = np.frombuffer(data, np.uint8)
    err = np.zeros(7, np.int64)
    if header.format == "ascii":
        vertices, normals, face_start, cv = _parse_ascii(
            data, buf, header, (counts, starts, table, POW10, nv, nf, has_normals), err
        )
    else:
        fast = (
            _binary_records(data, header, table, starts, nv)
            if speedups.on(speedups.FAST_PATHS)
            else None
        )
        if fast is not None:
            vertices, normals, face_start, cv = fast
        else:  # lists of varying length, or something to report: the kernel says where
            vertices, normals, face_start, cv = _parser(len(data)).parse_binary(
                buf,
                header.body,
                counts,
                starts,
                table,
                nv,
                nf,
                has_normals,
                header.format == "binary_big_endian",
                err,
            )
    if err[0]:
        raise _error(err, data, header, path)
    faces, polygon, edges, fn = split_polygons(vertices, face_start, cv, cv)
    warnings = []
    if has_normals and not np.isfinite(normals).all():
        bad = int(np.flatnonzero(~np.isfinite(normals).all(axis=1))[0])
        warnings.append(
            f"{path}: ply: vertex {bad} has a normal that is not finite; the "
            f"file's normals are ignored"
        )
        has_normals = False
    return Mesh(
        vertices=vertices,
        faces=faces,
        polygon=polygon,
        edges=edges,
        normals=normals if has_normals else None,
        face_normals=fn if has_normals else None,
        face_material=np.full(len(faces), -1, np.int32),
        name=path.name,
        warnings=tuple(warnings),
    )
