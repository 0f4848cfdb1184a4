"""Size checks made before a file is handed to trimesh.

A header may claim any number of items; trimesh believes it and, for some
formats (a glTF accessor without a buffer view, a binary STL count), would
allocate or read that much before noticing that the file is far too short.
These checks compare every count in a header with the bytes the file really
has, from a lower bound of the bytes one item needs, and refuse the file with
a :class:`~termshade.errors.MeshError` naming the header line (or the glTF
JSON path) before anything of that size exists. They also refuse what would
make trimesh read other files than the mesh's own buffers (a glTF buffer that
is not a regular file, e.g. ``/dev/zero``).

Everything else about the files (syntax, index ranges, values) is left to
the reader and to :func:`termshade.io.formats._validate`.

The OBJ reader needs no such check: it counts statements before it
allocates, and every counted statement takes at least two bytes of the file,
so its arrays are bounded by a small multiple of the file's size. The PLY
reader (:mod:`termshade.io.ply`) checks its header counts itself.
"""

from __future__ import annotations

import base64
import binascii
import json
import struct
from pathlib import Path

from termshade.errors import MeshError
from termshade.io.text import check_text, text_lines

#: An OFF vertex needs at least "0 0 0" and a line end; a face at least "0" and a line end.
OFF_VERTEX_BYTES = 6
OFF_FACE_BYTES = 2
STL_HEADER = 84
STL_TRIANGLE = 50
GLTF_COMPONENT = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
GLTF_TYPE = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_QUOTE = 40


def _quote(text: str) -> str:
    text = " ".join(text.split())
    return f"'{text if len(text) <= _QUOTE else text[: _QUOTE - 3] + '...'}'"


def _at_most(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


# ---------------------------------------------------------------- OFF


def plain_off(data: bytes) -> bytes:
    """An OFF file as trimesh reads it: comments removed, LF line ends, no byte order
    mark, ASCII (any other byte outside comments becomes '?', which is no number).

    Lines stay lines, so line numbers are the file's.
    """
    lines = [line.split(b"#", 1)[0] for line in text_lines(data)]
    return b"\n".join(lines).decode("latin-1").encode("ascii", "replace")


def check_off(data: bytes, path: Path) -> None:
    """Vertex and face counts of an OFF file against the bytes after them."""
    text = data.decode("utf-8", "replace")
    lines = text.split("\n")
    offset = 0
    counts_line = None
    found_keyword = False
    for lineno, raw in enumerate(lines, start=1):
        next_offset = offset + len(raw.encode("utf-8", "replace")) + 1
        words = raw.split("#", 1)[0].split()
        if words and not found_keyword:
            if not words[0].upper().endswith("OFF"):
                raise MeshError(f"off: expected 'OFF' first, got {_quote(words[0])}", path, lineno)
            found_keyword = True
            words = words[1:]
        if words:
            counts_line = (lineno, words, next_offset)
            break
        offset = next_offset
    if counts_line is None:
        raise MeshError("off: no vertex and face counts", path)
    lineno, words, after = counts_line
    try:
        counts = [int(w) for w in words[:2]]
    except ValueError:
        counts = []
    if len(counts) < 2 or min(counts) < 0:
        raise MeshError(
            f"off: expected vertex and face counts, got {_quote(' '.join(words))}", path, lineno
        )
    nv, nf = counts
    rest = max(len(data) - after, 0)
    room = rest + 1  # the last line needs no line end
    if nv * OFF_VERTEX_BYTES > room:
        raise MeshError(
            f"off: header claims {nv} vertices but the "
            f"{_at_most(rest, 'byte', 'bytes')} after it hold at most "
            f"{room // OFF_VERTEX_BYTES}",
            path,
            lineno,
        )
    room -= nv * OFF_VERTEX_BYTES
    if nf * OFF_FACE_BYTES > room:
        raise MeshError(
            f"off: header claims {nf} faces but the {_at_most(rest, 'byte', 'bytes')} "
            f"after it hold at most {room // OFF_FACE_BYTES} after {nv} vertices",
            path,
            lineno,
        )


# ---------------------------------------------------------------- STL


def is_binary_stl(data: bytes, size: int) -> bool:
    if size < STL_HEADER or len(data) < STL_HEADER:
        return False
    (count,) = struct.unpack_from("<I", data, 80)
    return STL_HEADER + STL_TRIANGLE * count == size


def plain_stl(data: bytes) -> bytes:
    """An ASCII STL file as trimesh reads it: ASCII (a name's other bytes become '?')."""
    if is_binary_stl(data, len(data)) or data.isascii():
        return data
    return data.decode("latin-1").encode("ascii", "replace")


def check_stl_head(head: bytes, size: int, path: Path) -> None:
    """:func:`check_stl` from the file's first bytes and size, before it is read;
    an ASCII STL must start as text."""
    if is_binary_stl(head, size):
        return
    if head.lstrip()[:5].lower() == b"solid":
        check_text(head, path)
        return
    check_stl(head[:STL_HEADER] if size >= STL_HEADER else head, path, size)


def check_stl(data: bytes, path: Path, size: int | None = None) -> None:
    """A binary STL's triangle count must match the file's size exactly.

    A file that starts with ``solid`` and does not match is read as ASCII STL.
    ``size``: the file's size when ``data`` is only its first bytes.
    """
    size = len(data) if size is None else size
    if size >= STL_HEADER:
        (count,) = struct.unpack_from("<I", data, 80)
        if STL_HEADER + STL_TRIANGLE * count == size:
            return
    if data.lstrip()[:5].lower() == b"solid":
        return
    if size < STL_HEADER:
        raise MeshError(
            f"stl: not 'solid ...' text, and {size} bytes are too short for "
            f"a binary header ({STL_HEADER} bytes)",
            path,
        )
    raise MeshError(
        f"stl: binary header claims {count} triangles "
        f"({STL_HEADER} + {STL_TRIANGLE} * {count} = "
        f"{STL_HEADER + STL_TRIANGLE * count} bytes) but the file has {size}",
        path,
    )


# ---------------------------------------------------------------- glTF / GLB


def check_glb_head(head: bytes, size: int, path: Path) -> None:
    """The GLB header (magic, version, length) against the file's size, before it is read."""
    if size < 20:
        raise MeshError(
            f"glb: {size} bytes are too short for the header and first chunk header (20 bytes)",
            path,
        )
    magic, version, length = struct.unpack_from("<III", head, 0)
    if magic != 0x46546C67:
        raise MeshError("glb: not a GLB file (no 'glTF' magic)", path)
    if version != 2:
        raise MeshError(f"glb: version {version} (only 2 is supported)", path)
    if length > size:
        raise MeshError(f"glb: header claims {length} bytes but the file has {size}", path)


def _glb_chunks(data: bytes, path: Path) -> tuple[bytes, int]:
    """The JSON chunk of a GLB file and the length of its BIN chunk (0 if none)."""
    check_glb_head(data[:20], len(data), path)
    (length,) = struct.unpack_from("<I", data, 8)
    pos, json_chunk, bin_length, k = 12, None, 0, 0
    while pos + 8 <= length:
        chunk_length, chunk_type = struct.unpack_from("<II", data, pos)
        if pos + 8 + chunk_length > length:
            raise MeshError(
                f"glb: chunk {k} claims {chunk_length} bytes but "
                f"{_at_most(max(length - pos - 8, 0), 'byte is', 'bytes are')} left",
                path,
            )
        if k == 0:
            if chunk_type != 0x4E4F534A:
                raise MeshError("glb: first chunk is not JSON", path)
            json_chunk = data[pos + 8 : pos + 8 + chunk_length]
        elif chunk_type == 0x004E4942 and not bin_length:
            bin_length = chunk_length
        pos += 8 + chunk_length
        k += 1
    if json_chunk is None:
        raise MeshError("glb: no JSON chunk", path)
    return json_chunk, bin_length


def _parse_json(text: bytes, path: Path, what: str):
    try:
        tree = json.loads(text)
    except UnicodeDecodeError:
        raise MeshError(f"{what}: JSON is not UTF-8 text", path) from None
    except (json.JSONDecodeError, RecursionError) as exc:
        msg = exc.msg.lower() if isinstance(exc, json.JSONDecodeError) else "nested too deeply"
        line = exc.lineno if isinstance(exc, json.JSONDecodeError) else None
        raise MeshError(f"not valid json: {msg}", path, line) from None
    if not isinstance(tree, dict):
        raise MeshError(f"{what}: JSON is not an object", path)
    return tree


def _uint(value, key: str, path: Path, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise MeshError(
            f"{what}: {key}: expected a non-negative integer, got {_quote(json.dumps(value))}", path
        )
    return value


def _list(tree: dict, key: str, path: Path, what: str) -> list:
    value = tree.get(key, [])
    if not isinstance(value, list) or not all(isinstance(x, dict) for x in value):
        raise MeshError(f"{what}: {key}: expected a list of objects", path)
    return value


def _uri_bytes(uri, key: str, directory: Path, path: Path, what: str) -> int:
    """Bytes a buffer's URI provides: decoded base64, or an external regular file."""
    if not isinstance(uri, str):
        raise MeshError(f"{what}: {key}: expected a string", path)
    index = uri.find("base64,")
    if index >= 0:
        payload = uri[index + 7 :]
        try:
            base64.b64decode(payload[:4096] + "=" * (-len(payload[:4096]) % 4), validate=False)
        except (binascii.Error, ValueError):
            raise MeshError(f"{what}: {key}: bad base64 data", path) from None
        return len(payload) * 3 // 4
    target = directory / uri
    if not target.is_file():  # a device or FIFO would be read without end
        problem = "not a regular file" if target.exists() else "no such file"
        raise MeshError(f"{what}: {key}: {problem} {_quote(uri)}", path)
    return target.stat().st_size


def check_gltf_tree(
    tree: dict, bin_length: int | None, directory: Path, path: Path, what: str
) -> None:
    """Buffers, buffer views and accessor counts of a glTF document against the real bytes.

    Parameters
    ----------
    bin_length : int or None
        The GLB BIN chunk's length (buffer 0 when it has no URI); None for .gltf.
    """
    buffers = _list(tree, "buffers", path, what)
    views = _list(tree, "bufferViews", path, what)
    accessors = _list(tree, "accessors", path, what)
    have = []
    for i, b in enumerate(buffers):
        key = f"buffers[{i}]"
        length = _uint(b.get("byteLength", 0), f"{key}.byteLength", path, what)
        if "uri" in b:
            avail = _uri_bytes(b["uri"], f"{key}.uri", directory, path, what)
        elif i == 0 and bin_length is not None:
            avail = bin_length
        else:
            avail = 0
        if length > avail:
            raise MeshError(
                f"{what}: {key}.byteLength: {length} but only "
                f"{_at_most(avail, 'byte is', 'bytes are')} there",
                path,
            )
        have.append(length)
    view_length = []
    for i, v in enumerate(views):
        key = f"bufferViews[{i}]"
        buf = _uint(v.get("buffer"), f"{key}.buffer", path, what)
        if buf >= len(have):
            raise MeshError(
                f"{what}: {key}.buffer: {buf} out of range "
                f"({_at_most(len(have), 'buffer', 'buffers')})",
                path,
            )
        offset = _uint(v.get("byteOffset", 0), f"{key}.byteOffset", path, what)
        length = _uint(v.get("byteLength"), f"{key}.byteLength", path, what)
        if "byteStride" in v:
            stride = _uint(v["byteStride"], f"{key}.byteStride", path, what)
            if stride == 0:
                raise MeshError(f"{what}: {key}.byteStride: must be positive", path)
        if offset + length > have[buf]:
            raise MeshError(
                f"{what}: {key}: bytes {offset} to {offset + length} are beyond "
                f"the end of buffer {buf} ({have[buf]} bytes)",
                path,
            )
        view_length.append(length)
    total = sum(have)
    for i, a in enumerate(accessors):
        key = f"accessors[{i}]"
        count = _uint(a.get("count"), f"{key}.count", path, what)
        comp = a.get("componentType")
        if comp not in GLTF_COMPONENT or isinstance(comp, bool):
            raise MeshError(
                f"{what}: {key}.componentType: unknown {_quote(json.dumps(comp))}", path
            )
        kind = a.get("type")
        if not isinstance(kind, str) or kind not in GLTF_TYPE:
            raise MeshError(f"{what}: {key}.type: unknown {_quote(json.dumps(kind))}", path)
        item = GLTF_COMPONENT[comp] * GLTF_TYPE[kind]
        offset = _uint(a.get("byteOffset", 0), f"{key}.byteOffset", path, what)
        if "bufferView" in a:
            view = _uint(a["bufferView"], f"{key}.bufferView", path, what)
            if view >= len(views):
                raise MeshError(
                    f"{what}: {key}.bufferView: {view} out of range "
                    f"({_at_most(len(views), 'buffer view', 'buffer views')})",
                    path,
                )
            stride = views[view].get("byteStride", item)
            need = offset + (count - 1) * stride + item if count else 0
            if need > view_length[view]:
                raise MeshError(
                    f"{what}: {key}.count: {count} items need {need} bytes but "
                    f"buffer view {view} has {view_length[view]}",
                    path,
                )
        elif count * item > max(total, 1 << 16):
            # no buffer view: zeros of this size would be allocated
            raise MeshError(
                f"{what}: {key}.count: {count} items without a buffer view "
                f"({count * item} bytes, more than the file's data)",
                path,
            )
        if "sparse" in a:
            sparse = a["sparse"]
            if not isinstance(sparse, dict):
                raise MeshError(f"{what}: {key}.sparse: expected an object", path)
            n = _uint(sparse.get("count"), f"{key}.sparse.count", path, what)
            if n > count:
                raise MeshError(
                    f"{what}: {key}.sparse.count: {n} is more than the accessor's count ({count})",
                    path,
                )


def check_gltf(data: bytes, path: Path) -> None:
    """A .gltf file: JSON, then :func:`check_gltf_tree` (external buffers by file size)."""
    tree = _parse_json(data, path, "gltf")
    check_gltf_tree(tree, None, path.parent, path, "gltf")


def check_glb(data: bytes, path: Path) -> None:
    """A .glb file: its chunk lengths, then :func:`check_gltf_tree` on its JSON chunk."""
    json_chunk, bin_length = _glb_chunks(data, path)
    tree = _parse_json(json_chunk, path, "glb")
    check_gltf_tree(tree, bin_length, path.parent, path, "glb")


CHECKS = {"off": check_off, "stl": check_stl, "gltf": check_gltf, "glb": check_glb}
#: Checks of a file's first :data:`~termshade.io.text.BLOCK` bytes and size, made before
#: it is read (the text formats are sniffed by :func:`~termshade.io.text.sniff_file`).
HEAD_CHECKS = {"stl": check_stl_head, "glb": check_glb_head}

__all__ = [
    "CHECKS",
    "HEAD_CHECKS",
    "check_glb",
    "check_glb_head",
    "check_gltf",
    "check_gltf_tree",
    "check_off",
    "check_stl",
    "check_stl_head",
    "plain_off",
    "plain_stl",
]
