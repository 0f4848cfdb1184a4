"""Reading a mesh file of any supported format, chosen by its extension.

A named pipe is read as a stream, its format by its extension or its first bytes; a
device or a socket is refused (:mod:`.stream`).

OBJ and PLY files are read by termshade's own readers (:func:`~termshade.io.obj.read_obj`,
:func:`~termshade.io.ply.read_ply`). STL, OFF, glTF and GLB files are read by trimesh with
``process=False`` (nothing merged or reordered) and what it returns is then validated, because
trimesh accepts index 0 on a 1-based format, NaN coordinates, 2-D vertices and
out-of-range indices without complaint; anything trimesh raises becomes a
:class:`~termshade.errors.MeshError` naming the file.
"""

from __future__ import annotations

import contextlib
import logging
import os
import stat
import struct
import warnings
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from termshade.errors import MeshError
from termshade.io import meshcache
from termshade.io.limits import (
    CHECKS,
    HEAD_CHECKS,
    STL_HEADER,
    is_binary_stl,
    plain_off,
    plain_stl,
)
from termshade.io.obj import parse_obj, read_bytes, read_obj
from termshade.io.ply import parse_ply, read_ply
from termshade.io.stream import mesh_format_of, read_pipe, refuse_device, stat_kind
from termshade.io.text import BLOCK, BOM, check_text, line_feeds, line_of, sniff_file, to_utf8
from termshade.mesh import Mesh

#: Extensions :func:`read_mesh` knows, lower case.
KNOWN_EXTENSIONS = (".obj", ".ply", ".stl", ".off", ".gltf", ".glb")
_TRIMESH_TYPES = {".stl": "stl", ".off": "off", ".gltf": "gltf", ".glb": "glb"}


def read_mesh(path: str | os.PathLike[str]) -> Mesh:
    """Read a mesh file; the format is the file's extension (any case).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Mesh
        See :func:`~termshade.io.obj.read_obj` and :func:`~termshade.io.ply.read_ply`.
        Other formats give triangles only (``polygon = arange(F)``, ``edges = 7``),
        no materials, and the file's vertex normals (glTF) as ``normals`` with
        ``face_normals = faces`` when present.

    Raises
    ------
    MeshError
        For an unknown extension, a missing or unreadable file, or a file the
        reader rejects or whose content is invalid.
    """
    path = Path(path)
    kind = stat_kind(path)
    if kind == "a named pipe":  # a stream: to its end, its format by name or first bytes
        data = read_pipe(path)
        return parse_mesh(data, path, mesh_format_of(path, data, KNOWN_EXTENSIONS))
    if kind is not None:
        raise refuse_device(path, kind)
    ext = path.suffix.lower()
    if ext not in KNOWN_EXTENSIONS:
        shown = f"'{path.suffix}'" if path.suffix else "(none)"
        raise MeshError(f"unknown mesh format {shown} (known: {', '.join(KNOWN_EXTENSIONS)})", path)
    if ext == ".gltf":  # its buffers are files of their own, not followed by the cache
        return _read_trimesh(path, "gltf")
    return meshcache.read(path, _READERS.get(ext, _read_other))


def _read_other(path: Path) -> Mesh:
    return _read_trimesh(path, _TRIMESH_TYPES[path.suffix.lower()])


_READERS = {".obj": read_obj, ".ply": read_ply}


def _short(exc: BaseException) -> str:
    """A one-line description of what trimesh raised.

    Only the messages of the exceptions a reader raises on purpose are
    shown; others (KeyError, UnboundLocalError, ...) are trimesh's internals
    and say nothing useful about the file.
    """
    if not isinstance(exc, (ValueError, IndexError, EOFError, OSError, struct.error)):
        return f"malformed file ({type(exc).__name__})"
    text = " ".join(str(exc).split()).rstrip(".!") or type(exc).__name__
    if not text[:2].isupper():
        text = text[:1].lower() + text[1:]
    return text if len(text) <= 80 else text[:77] + "..."


def parse_mesh(data: bytes, path: Path, mesh_format: str) -> Mesh:
    """A mesh from the bytes ``data`` of a stream (standard input, a named pipe) named
    ``path`` in errors, in ``mesh_format`` (``obj``, ``ply``, ``stl``, ``off``, ``gltf``,
    ``glb``); an OBJ's MTL files and a glTF's buffers are looked for beside ``path``."""
    if mesh_format == "obj":
        return parse_obj(data, path)
    if mesh_format == "ply":
        return parse_ply(data, path)
    if mesh_format in ("stl", "glb"):
        _check_first(data[:BLOCK], len(data), path, mesh_format)
    return _parse_trimesh(data, path, mesh_format)


def _read_trimesh(path: Path, file_type: str) -> Mesh:
    """Load with trimesh, then validate and convert."""
    _check_head(path, file_type)  # a binary or sparse file is refused before it is read
    return _parse_trimesh(read_bytes(path), path, file_type)  # missing file, directory, ...


def _parse_trimesh(data: bytes, path: Path, file_type: str) -> Mesh:
    """:func:`_read_trimesh` of the file's bytes ``data``."""
    if not data:
        raise MeshError("no faces (empty file)", path)
    if file_type == "stl" and is_binary_stl(data, len(data)):  # the count fits the size
        return welded(_validate(binary_stl(data), path))
    if file_type in ("gltf", "off", "stl"):  # text (a binary STL that does not fit: below)
        data = to_utf8(data)  # UTF-16 or UTF-32 with a byte order mark
        if file_type != "off":  # (OFF: plain_off below) trimesh takes neither a UTF-8 mark
            data = line_feeds(data.removeprefix(BOM))  # nor (STL) a CR alone as line end
    if file_type in ("gltf", "off"):
        check_text(data, path)
    if file_type == "gltf":
        _check_json(data, path)
    if file_type == "off":
        data = plain_off(data)  # what trimesh's line-by-line reader takes
    CHECKS[file_type](data, path)  # header counts against the file's size, before any allocation
    if file_type == "stl":
        data = plain_stl(data)
    import io

    import trimesh  # lazily: importing trimesh takes a noticeable time

    # Only glTF gets a resolver, for its external buffers (checked to be regular
    # files); materials are never loaded, so no texture or image file is read.
    resolver = (
        trimesh.resolvers.FilePathResolver(str(path.parent))
        if file_type in ("gltf", "glb")
        else None
    )
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings(), _quiet_trimesh():
            warnings.simplefilter("ignore")  # trimesh casts NaN to int and the like
            # a Trimesh, a Scene, or whatever else the loader of the format makes
            loaded: Any = trimesh.load(
                io.BytesIO(data),
                file_type=file_type,
                process=False,
                resolver=resolver,
                skip_materials=True,
            )
        if isinstance(loaded, trimesh.Scene):
            if not loaded.geometry:
                raise MeshError("no faces", path)
            # node transforms applied, all geometries in one mesh
            to_geometry = getattr(loaded, "to_geometry", None)
            loaded = to_geometry() if to_geometry else loaded.dump(concatenate=True)
    except MeshError:
        raise
    except BaseException as exc:  # trimesh raises anything: IndexError, KeyError, struct.error...
        if isinstance(exc, (KeyboardInterrupt, SystemExit)):
            raise
        raise MeshError(f"cannot read {file_type}: {_short(exc)}", path) from None
    mesh = _validate(loaded, path)
    return welded(mesh) if file_type == "stl" else mesh


#: A binary STL triangle (after the 80-byte header and the uint32 count): its normal,
#: its three corners, and a uint16 "attribute byte count", little-endian.
STL_RECORD = np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("attribute", "<u2")])


def binary_stl(data: bytes) -> SimpleNamespace:
    """The triangles of a binary STL file whose size its header's count fits
    (:func:`~termshade.io.limits.is_binary_stl`), as trimesh gives them: ``vertices``
    (3T, 3) float64, the corners in file order, and ``faces`` (T, 3) int64 =
    ``arange(3T)``. Read with numpy, not trimesh: importing trimesh took 130-220 ms
    of a file's first open, more than reading a million triangles (30-60 ms)."""
    records = np.frombuffer(data, STL_RECORD, offset=STL_HEADER)  # the rest: the count's
    vertices = records["corners"].reshape(-1, 3).astype(np.float64)
    return SimpleNamespace(vertices=vertices, faces=np.arange(len(vertices)).reshape(-1, 3))


def welded(mesh: Mesh) -> Mesh:
    """An STL mesh with its repeated corner positions as one vertex (docs/spec/shading.md
    section 4): STL stores every triangle's three corners and no vertex list, so without
    this every vertex has one face and smooth shading is flat. Vertices are numbered by
    their first use, faces keep their order; the file's normals, if any, stay per corner."""
    from termshade.io._weld import weld  # not needed by the other formats

    vertices, index = weld(mesh.vertices)
    return replace(mesh, vertices=vertices, faces=index[mesh.faces])


def _check_head(path: Path, file_type: str) -> None:
    """The checks that need only the first bytes and the size, made before reading."""
    if file_type in ("gltf", "off"):
        sniff_file(path)
        return
    try:
        with open(path, "rb") as f:
            info = os.fstat(f.fileno())
            if not stat.S_ISREG(info.st_mode):
                return
            head = f.read(BLOCK)
    except OSError:
        return  # read_bytes says what is wrong
    _check_first(head, info.st_size, path, file_type)


@contextlib.contextmanager
def _quiet_trimesh() -> Iterator[None]:
    """trimesh's log records off (it logs a traceback for a malformed STL, which Python
    prints on standard error when nothing handles it): its errors are raised and said
    in one line instead."""
    was = logging.root.manager.disable
    logging.disable(logging.CRITICAL)  # trimesh.util, trimesh.exchange...: all of them
    try:
        yield
    finally:
        logging.disable(was)


def _check_first(head: bytes, size: int, path: Path, file_type: str) -> None:
    """The STL or GLB checks of a file's first bytes ``head`` and its ``size``."""
    if file_type == "stl" and not is_binary_stl(head, size):  # an ASCII STL in UTF-16, or
        head = to_utf8(head, final=len(head) == size).removeprefix(BOM)  # with a UTF-8 mark
    HEAD_CHECKS[file_type](head, size, path)


def _check_json(data: bytes, path: Path) -> None:
    """A glTF file must be JSON; say where it is not (trimesh does not)."""
    import json

    try:
        json.loads(data)
    except UnicodeDecodeError as exc:  # text (binary was refused), in another encoding
        raise MeshError("gltf: JSON is not UTF-8 text", path, line_of(data, exc.start)) from None
    except json.JSONDecodeError as exc:
        # the line as every reader counts it (json counts LF only, not a CR alone)
        before = exc.doc[: exc.pos].encode("utf-8", "replace")
        line = line_of(before, len(before))
        raise MeshError(f"not valid json: {exc.msg.lower()}", path, line) from None


def _file_normals(loaded) -> np.ndarray | None:
    """Vertex normals the file brought (trimesh caches them on load), or None."""
    cache = getattr(getattr(loaded, "_cache", None), "cache", {})
    normals = cache.get("vertex_normals") if isinstance(cache, dict) else None
    return None if normals is None else np.asarray(normals)


def _validate(loaded, path: Path) -> Mesh:
    """Turn a trimesh result into a Mesh, rejecting what the pipeline cannot draw."""
    vertices = np.asarray(getattr(loaded, "vertices", np.zeros((0, 3))))
    faces = getattr(loaded, "faces", None)
    if faces is None or len(faces) == 0:
        raise MeshError("no faces", path)
    faces = np.asarray(faces)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise MeshError(f"vertices have shape {vertices.shape}, expected (V, 3)", path)
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise MeshError(f"faces have shape {faces.shape}, expected (F, 3) triangles", path)
    if not np.issubdtype(faces.dtype, np.integer):
        raise MeshError("face indices are not integers", path)
    if not np.isfinite(vertices).all():
        raise MeshError("coordinate is not finite", path)
    lo, hi = int(faces.min()), int(faces.max())
    if lo < 0 or hi >= len(vertices):
        bad = lo if lo < 0 else hi
        raise MeshError(f"vertex index {bad} out of range ({len(vertices)} vertices)", path)
    n = len(faces)
    normals = _file_normals(loaded)
    if normals is not None and (normals.shape != vertices.shape or not np.isfinite(normals).all()):
        normals = None
    faces = np.ascontiguousarray(faces, dtype=np.int64)
    return Mesh(
        vertices=np.ascontiguousarray(vertices, dtype=np.float64),
        faces=faces,
        polygon=np.arange(n, dtype=np.int64),
        edges=np.full(n, 7, dtype=np.uint8),
        normals=None if normals is None else np.ascontiguousarray(normals, dtype=np.float64),
        face_normals=None if normals is None else faces.copy(),
        face_material=np.full(n, -1, dtype=np.int32),
        name=path.name,
    )
