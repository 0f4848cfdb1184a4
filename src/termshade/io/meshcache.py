"""Parsed meshes kept on disk, so that opening the same file again skips its parser.

A mesh file read once is stored as its arrays (:func:`write_arrays`, mapped back by
:func:`read_arrays`: a kept 1.1 M-triangle mesh loads in milliseconds, where an
uncompressed ``.npz`` took 0.25-0.45 s to read and check) in
``$XDG_CACHE_HOME/termshade/meshes`` (``~/.cache/...``), with what it was read
from: the file's size, modification and change times, inode and device, and the
same of every companion file the reader looked at (an OBJ's MTL files, found or
not). The next read of that file, by the same path and the same termshade,
loads the arrays instead of parsing (the bunny: 0.17 s -> a few ms) and checks
first that nothing it was read from has changed.

- **Racy files.** File times are coarse (a few ms on many file systems), so a
  file changed twice within one tick could keep its times. As git does with its
  index, a mesh is stored only when its file and companions were last changed
  (modified, or their inode changed) at least :data:`SETTLED` seconds before
  they were read; a file written just
  now is parsed every time until it has settled.
- **What is kept**: every array of the :class:`~termshade.mesh.Mesh`, its
  materials, name and warnings (so a cached read warns as the parse did), and
  beside it what later stages derived from it under a name (:func:`keep_prepared`:
  arrays; :func:`keep_notes`: a small JSON value, such as the framed cameras);
  nothing is pickled (``allow_pickle=False``), and an entry that does not load
  or does not match is a miss, parsed again and replaced.
- **Bounds.** Meshes of more than :data:`ENTRY_MAX` bytes of arrays are not kept;
  when the folder passes :data:`TOTAL_MAX` bytes, the entries used least recently
  go first. Writes go through a temporary file and a rename, so two processes
  never see half an entry.
- **Off switch**: ``TERMSHADE_MESH_CACHE=0`` (:mod:`termshade.speedups`); a cache
  folder that cannot be written only means every read parses.
"""

from __future__ import annotations

import contextlib
import json
import os
import stat
import time
import weakref
import zlib
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from termshade import speedups
from termshade.mesh import Material, Mesh

if TYPE_CHECKING:  # the entries' paths are strings (pathlib: 6-8 ms of a start's imports)
    from pathlib import Path

PathName = str | os.PathLike[str]

#: Format of an entry; part of its key, so that a new layout never reads an old one.
VERSION = 2
#: Seconds a file must be unchanged before its mesh is kept (see the module docstring).
SETTLED = 2.0
#: Largest mesh kept, in bytes of arrays (a 10-million-triangle scan is about 500 MB).
ENTRY_MAX = 256 << 20
#: The folder is trimmed to this many bytes, least recently used first.
TOTAL_MAX = 1 << 30

_ARRAYS = ("vertices", "faces", "polygon", "edges", "normals", "face_normals", "face_material")

#: The entry each mesh of this process was loaded from or stored as, and its token
#: (the code's key and the file's stamp): what :func:`prepared` files belong to.
_ORIGIN: weakref.WeakKeyDictionary[Mesh, tuple[str, str]] = weakref.WeakKeyDictionary()


#: The first bytes of a file of :func:`write_arrays`.
MAGIC = b"TSARRAY1"
#: Array data starts at multiples of this many bytes.
ALIGN = 64
#: The dtypes a kept file may hold.
DTYPES = ("<f8", "<i8", "<i4", "|u1", "|b1")


def write_arrays(path: PathName, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
    """Write ``meta`` (JSON) and ``arrays`` to ``path`` through a rename: :data:`MAGIC`, the
    header's length (8 bytes, little-endian), the header (JSON: ``meta`` and each array's
    offset, dtype and shape), then the arrays' bytes, each at a multiple of :data:`ALIGN`,
    so that :func:`read_arrays` maps them instead of reading them."""
    layout, offset, parts = {}, 0, []
    for name, array in arrays.items():
        a = np.asarray(array)
        a = a if a.flags.c_contiguous else a.copy(order="C")  # (0-d arrays stay 0-d)
        if a.dtype.str not in DTYPES:
            raise ValueError(f"{name}: dtype {a.dtype.str} cannot be kept")
        offset = -(-offset // ALIGN) * ALIGN
        layout[name] = [offset, a.dtype.str, list(a.shape)]
        parts.append((offset, a))
        offset += a.nbytes
    head = json.dumps({"meta": meta, "arrays": layout}).encode()
    start = -(-(len(MAGIC) + 8 + len(head)) // ALIGN) * ALIGN
    path = os.fspath(path)
    folder, name = os.path.split(path)
    part = os.path.join(folder, f".{name}.{os.getpid()}.part")
    try:
        with open(part, "wb") as out:
            out.write(MAGIC + len(head).to_bytes(8, "little") + head)
            for at, a in parts:
                out.seek(start + at)
                out.write(a.data)
            out.truncate(start + offset)
        os.replace(part, path)
    finally:
        with contextlib.suppress(OSError):
            os.unlink(part)


def read_arrays(path: PathName) -> tuple[dict[str, Any], dict[str, np.ndarray]] | None:
    """``(meta, arrays)`` of a file of :func:`write_arrays`, the arrays mapped from it
    copy-on-write (a page is read when first touched; writing to an array changes this
    process's copy only); None for a missing, short or foreign file."""
    try:
        with open(path, "rb") as file:
            first = file.read(len(MAGIC) + 8)
            if len(first) != len(MAGIC) + 8 or first[: len(MAGIC)] != MAGIC:
                return None
            n = int.from_bytes(first[len(MAGIC) :], "little")
            size = os.fstat(file.fileno()).st_size
            if n > size:
                return None
            head = json.loads(file.read(n).decode())
        start = -(-(len(MAGIC) + 8 + n) // ALIGN) * ALIGN
        arrays = {}
        mapped = np.memmap(path, mode="c") if size > start else np.zeros(0, np.uint8)
        for name, (offset, dtype, shape) in head["arrays"].items():
            if dtype not in DTYPES or any(not isinstance(d, int) or d < 0 for d in shape):
                return None
            count = int(np.prod(shape, dtype=np.int64))
            nbytes = count * np.dtype(dtype).itemsize
            at = start + int(offset)
            if offset < 0 or at + nbytes > size:
                return None
            arrays[name] = np.asarray(mapped[at : at + nbytes]).view(dtype).reshape(tuple(shape))
        return head["meta"], arrays
    except (OSError, ValueError, KeyError, TypeError, UnicodeDecodeError):
        return None


def folder(env: dict[str, str] | os._Environ[str] = os.environ) -> str:
    """``$XDG_CACHE_HOME/termshade/meshes`` (``~/.cache`` when unset)."""
    from termshade import jit

    return os.path.join(jit.cache_home(env), "meshes")


def _stamp(path: str) -> list[int] | None:
    """What tells a file's content has changed: size, mtime, ctime (ns), inode, device;
    None for a missing file."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return [st.st_size, st.st_mtime_ns, st.st_ctime_ns, st.st_ino, st.st_dev]


def _entry(path: str, source_key: str) -> str:
    """The entry's file name: checksums of the path as given and as absolute, the code's
    key and VERSION (an entry holds the path and the key and is checked against them, so
    names that collide only miss)."""
    text = f"{VERSION}\0{source_key}\0{os.path.abspath(path)}\0{path}".encode(
        "utf-8", "surrogateescape"
    )
    return f"{zlib.crc32(text):08x}{zlib.adler32(text):08x}.mesh"


def _code_key() -> str:
    from termshade import jit  # the hash of termshade's sources: a new parser, a new key

    return jit.source_key()


#: Extensions whose files are kept (a glTF file's buffers are files of their own).
KEPT = (".obj", ".ply", ".stl", ".off", ".glb")


def lookup(path: str | os.PathLike[str]) -> Mesh | None:
    """The kept mesh of the regular file ``path`` when it is still valid, else None
    (also when the file is of a kind not kept, or the copies are switched off)."""
    given = os.fspath(path)
    if not speedups.on(speedups.MESH_CACHE) or os.path.splitext(given)[1].lower() not in KEPT:
        return None
    try:
        if not stat.S_ISREG(os.stat(given).st_mode):
            return None
    except OSError:
        return None
    key = _code_key()
    return load(os.path.join(folder(), _entry(given, key)), given, key)


def read(path: str | os.PathLike[str], reader: Callable[[Path], Mesh]) -> Mesh:
    """``reader(path)``, or the mesh it gave before for the unchanged file.

    Parameters
    ----------
    path : str or os.PathLike
        A regular file.
    reader : callable
        Parses the file; its mesh's ``companions`` name the other files it looked at.
    """
    from pathlib import Path  # a file to parse: its parser takes a Path

    given = os.fspath(path)
    if not speedups.on(speedups.MESH_CACHE):
        return reader(Path(given))
    key = _code_key()
    name = _entry(given, key)
    where = folder()
    mesh = load(os.path.join(where, name), given, key)
    if mesh is not None:
        return mesh
    before = time.time()
    mesh = reader(Path(given))
    with contextlib.suppress(OSError):
        store(where, name, given, mesh, before, key)
    return mesh


def load(entry: PathName, path: str, key: str) -> Mesh | None:
    """The mesh of ``entry`` when it was read from ``path`` as it is now, by the code of
    source key ``key`` (:func:`termshade.jit.source_key`), else None."""
    entry = os.fspath(entry)
    kept = read_arrays(entry)
    if kept is None:
        return None  # missing, short or foreign
    meta, arrays = kept
    try:
        if meta.get("path") != path or meta.get("key") != key:
            return None
        if meta.get("stamp") != _stamp(path):
            return None
        if any(_stamp(c) != s for c, s in meta.get("companions", ())):
            return None
        if not _fits(arrays, len(meta["materials"])):
            return None
        mesh = Mesh(
            vertices=arrays["vertices"],
            faces=arrays["faces"],
            polygon=arrays["polygon"],
            edges=arrays["edges"],
            normals=arrays.get("normals"),
            face_normals=arrays.get("face_normals"),
            materials=tuple(Material(**_material(m)) for m in meta["materials"]),
            face_material=arrays["face_material"],
            name=meta["name"],
            warnings=tuple(meta["warnings"]),
            companions=tuple(c for c, _ in meta["companions"]),
        )
    except (ValueError, KeyError, TypeError, AttributeError):
        return None  # foreign
    with contextlib.suppress(OSError):
        os.utime(entry)  # used now: trimmed last
    _ORIGIN[mesh] = (entry, _token(key, meta["stamp"]))
    return mesh


def _fits(arrays: dict[str, np.ndarray], n_materials: int) -> bool:
    """Do a kept mesh's arrays have the shapes, dtypes and index ranges of a mesh (a
    damaged file must not reach the kernels, which index with them unchecked)?"""
    want = {
        "vertices": (2, np.float64),
        "faces": (2, np.int64),
        "polygon": (1, np.int64),
        "edges": (1, np.uint8),
        "face_material": (1, np.int32),
        "normals": (2, np.float64),
        "face_normals": (2, np.int64),
    }
    if not {"vertices", "faces", "polygon", "edges", "face_material"} <= set(arrays) <= set(want):
        return False
    if any(a.ndim != want[k][0] or a.dtype != want[k][1] for k, a in arrays.items()):
        return False
    v, f = arrays["vertices"], arrays["faces"]
    if v.shape[1:] != (3,) or f.shape[1:] != (3,):
        return False
    n = len(f)
    if any(len(arrays[k]) != n for k in ("polygon", "edges", "face_material")):
        return False
    checks = [(f, len(v)), (arrays["polygon"], n)]
    if "normals" in arrays or "face_normals" in arrays:
        normals, corners = arrays.get("normals"), arrays.get("face_normals")
        if normals is None or corners is None or corners.shape != f.shape:
            return False
        if normals.shape[1:] != (3,):
            return False
        checks.append((corners, len(normals)))
    if n and any(a.min() < 0 or a.max() >= top for a, top in checks):
        return False
    material = arrays["face_material"]
    return not n or (material.min() >= -1 and material.max() < n_materials)


def _token(key: str, stamp: list[int] | None) -> str:
    return f"{key}:{stamp}"


def _material(fields: dict) -> dict:
    return {**fields, "color": tuple(fields["color"])}


def store(where: PathName, name: str, path: str, mesh: Mesh, read_at: float, key: str = "") -> bool:
    """Keep ``mesh``, read from ``path`` at ``read_at`` (``time.time()``) by the code of
    source key ``key``, as the entry ``name`` of the folder ``where``; False when it is
    not kept (too large, or a file it was read from changed less than :data:`SETTLED`
    seconds before it was read)."""
    arrays = {k: getattr(mesh, k) for k in _ARRAYS if getattr(mesh, k) is not None}
    if sum(a.nbytes for a in arrays.values()) > ENTRY_MAX:
        return False
    stamps = [(p, _stamp(p)) for p in (path, *mesh.companions)]
    newest = max((max(s[1], s[2]) for _, s in stamps if s is not None), default=0) / 1e9
    if stamps[0][1] is None or read_at - newest < SETTLED:
        return False
    meta = {
        "path": path,
        "key": key,
        "stamp": stamps[0][1],
        "companions": stamps[1:],
        "name": mesh.name,
        "warnings": list(mesh.warnings),
        "materials": [_fields(m) for m in mesh.materials],
    }
    entry = os.path.join(where, name)
    os.makedirs(where, exist_ok=True)
    write_arrays(entry, meta, arrays)
    _ORIGIN[mesh] = (entry, _token(key, stamps[0][1]))
    trim(where)
    return True


def adopt(copy: Mesh, mesh: Mesh) -> Mesh:
    """``copy`` (a :func:`dataclasses.replace` of ``mesh`` with the same arrays) has the
    entry of ``mesh``, for :func:`prepared`; returns ``copy``."""
    if mesh in _ORIGIN:
        _ORIGIN[copy] = _ORIGIN[mesh]
    return copy


def _prepared_path(entry: str, name: str) -> str:
    if not name.isidentifier():
        raise ValueError(f"a prepared table's name is an identifier, got {name!r}")
    folder, file = os.path.split(entry)
    return os.path.join(folder, f"{os.path.splitext(file)[0]}.{name}.mesh")


def prepared(mesh: Mesh, name: str) -> dict[str, np.ndarray] | None:
    """Arrays kept beside the entry ``mesh`` came from under ``name`` by
    :func:`keep_prepared` (what a later stage derived from the mesh, such as the
    renderer's shading vertices), or None: none kept, or kept for another version of
    the file or the code, or not loadable. The caller checks that they fit."""
    kept = _kept(mesh, name)
    return None if kept is None else kept[1]


def _kept(mesh: Mesh, name: str) -> tuple[dict[str, Any], dict[str, np.ndarray]] | None:
    """What :func:`keep_prepared` or :func:`keep_notes` kept for ``mesh`` under ``name``
    (its meta and arrays), when it was kept for this file and code."""
    origin = _ORIGIN.get(mesh)
    if origin is None or not speedups.on(speedups.MESH_CACHE):
        return None
    entry, token = origin
    path = _prepared_path(entry, name)
    kept = read_arrays(path)
    if kept is None or kept[0].get("token") != token:
        return None
    with contextlib.suppress(OSError):
        os.utime(path)  # used now: trimmed last
    return kept


def notes(mesh: Mesh, name: str) -> object:
    """The JSON value kept beside the entry of ``mesh`` under ``name`` by :func:`keep_notes`
    (what a later stage noted of the mesh, such as its framed cameras), or None. The caller
    checks what it holds."""
    kept = _kept(mesh, name)
    return None if kept is None else kept[0].get("notes")


def keep_notes(mesh: Mesh, name: str, value: object) -> bool:
    """Keep the JSON value ``value`` (small) beside the entry of ``mesh`` under ``name``
    (nothing when the mesh was not read through this cache)."""
    origin = _ORIGIN.get(mesh)
    if origin is None or not speedups.on(speedups.MESH_CACHE):
        return False
    entry, token = origin
    try:
        write_arrays(_prepared_path(entry, name), {"token": token, "notes": value}, {})
        return True
    except (OSError, ValueError, TypeError):
        return False


def keep_prepared(mesh: Mesh, name: str, arrays: dict[str, np.ndarray]) -> bool:
    """Keep ``arrays`` beside the entry of ``mesh`` under ``name`` (nothing when the mesh
    was not read through this cache, or the arrays pass :data:`ENTRY_MAX`)."""
    origin = _ORIGIN.get(mesh)
    if origin is None or not speedups.on(speedups.MESH_CACHE):
        return False
    if sum(np.asarray(a).nbytes for a in arrays.values()) > ENTRY_MAX:
        return False
    entry, token = origin
    try:
        write_arrays(_prepared_path(entry, name), {"token": token}, arrays)
        return True
    except (OSError, ValueError):
        return False


def _fields(material: Material) -> dict:
    return {
        "color": list(material.color),
        "k": material.k,
        "specular_coefficient": material.specular_coefficient,
        "exponent": material.exponent,
        "name": material.name,
    }


def trim(where: PathName, total_max: int = TOTAL_MAX) -> None:
    """Delete the least recently used entries until the folder holds at most ``total_max``
    bytes."""
    entries: list[tuple[float, int, str]] = []
    with os.scandir(where) as found:
        for p in found:  # kept files, and those of older versions
            if p.name.startswith(".") or not p.is_file():
                continue
            with contextlib.suppress(OSError):
                st = p.stat()
                entries.append((st.st_mtime, st.st_size, p.path))
    total = sum(size for _, size, _ in entries)
    for _, size, path in sorted(entries):
        if total <= total_max:
            break
        with contextlib.suppress(OSError):
            os.unlink(path)
            total -= size


__all__ = [
    "adopt",
    "keep_prepared",
    "prepared",
    "ENTRY_MAX",
    "KEPT",
    "SETTLED",
    "TOTAL_MAX",
    "folder",
    "load",
    "lookup",
    "read",
    "store",
    "trim",
]
