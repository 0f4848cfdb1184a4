"""The bytes of text mesh files: refusing binary early, line ends and names.

Mesh files come from many tools and systems, so the text readers (OBJ, MTL,
PLY headers, OFF, glTF) take what such files are:

- any bytes in comments, and names (groups, materials, ``mtllib`` files) in
  UTF-8 or, when they are not valid UTF-8, Latin-1 (:func:`decode_name`);
- a UTF-8 byte order mark, ``\\n``, ``\\r\\n`` or ``\\r`` alone as line end, also
  mixed in one file (:func:`line_of` counts lines the same way), no final line end;
- UTF-16 or UTF-32 with a byte order mark (Windows' "Unicode"), decoded to UTF-8
  before anything else is done with the bytes (:func:`to_utf8`);
- "not a text file" only for what is binary: a NUL byte, or more than
  :data:`CONTROL_SHARE` of the first :data:`BLOCK` bytes being control bytes
  other than white space (:func:`binary_offset`).

:func:`sniff_file` decides that from a file's first block (and, for a sparse
file, from where its first hole is) before the file is read, so a 2 GB file
of zeros is refused after reading 64 KiB.
"""

from __future__ import annotations

import codecs
import os
import stat
from collections.abc import Callable
from pathlib import Path

import numpy as np

from termshade.errors import MeshError

#: Bytes sniffed at the start of a file.
BLOCK = 1 << 16
#: Largest share of control bytes in the first block of a text file.
CONTROL_SHARE = 0.1
#: Fewest control bytes that can make a block binary (a short file may end in ^Z).
CONTROL_MIN = 8
#: Control bytes that are not white space (tab, LF, VT, FF, CR are).
CONTROL = bytes(range(9)) + bytes(range(14, 32)) + b"\x7f"
BOM = b"\xef\xbb\xbf"
#: Byte order marks of the wide Unicode encodings and their codecs (UTF-32 LE first: its
#: mark starts with UTF-16 LE's).
WIDE_BOMS = (
    (b"\xff\xfe\x00\x00", "utf-32-le"),
    (b"\x00\x00\xfe\xff", "utf-32-be"),
    (b"\xff\xfe", "utf-16-le"),
    (b"\xfe\xff", "utf-16-be"),
)


def wide_encoding(head: bytes) -> str | None:
    """The codec of a file starting with ``head`` when it is UTF-16 or UTF-32 with a byte
    order mark (``"utf-16-le"``, ...), else None."""
    for mark, codec in WIDE_BOMS:
        if head.startswith(mark):
            return codec
    return None


def to_utf8(data: bytes, *, final: bool = True) -> bytes:
    """``data`` as UTF-8 when it is UTF-16 or UTF-32 with a byte order mark, else as is.

    The mark is dropped, so lines and their numbers stay the file's; a sequence that is
    not valid in the encoding becomes U+FFFD (it can only be in a comment or a name), and
    a NUL character stays a NUL byte (binary). ``final=False``: ``data`` is a file's
    first block, which may end inside a character (that part is left out).
    """
    codec = wide_encoding(data)
    if codec is None:
        return data
    skip = 4 if codec.startswith("utf-32") else 2
    decoder = codecs.getincrementaldecoder(codec)("replace")
    return decoder.decode(memoryview(data)[skip:], final).encode("utf-8", "surrogatepass")


def binary_offset(block: bytes) -> int:
    """Offset of the byte that shows ``block`` is not text, or -1.

    That is the first NUL byte, or, when more than :data:`CONTROL_SHARE` of
    the block's bytes (and at least :data:`CONTROL_MIN`) are control bytes
    other than white space, the first of those.
    """
    nul = block.find(b"\0")
    if nul >= 0:
        return nul
    controls = len(block) - len(block.translate(None, CONTROL))
    if controls >= CONTROL_MIN and controls > CONTROL_SHARE * len(block):
        return min(k for k in (block.find(bytes([c])) for c in CONTROL) if k >= 0)
    return -1


def line_of(data: bytes, offset: int) -> int:
    """1-based line of byte ``offset``; a line ends in LF, CR LF or a CR alone."""
    lf = data.count(b"\n", 0, offset)
    cr = data.count(b"\r", 0, offset)
    return 1 + lf + (cr - data.count(b"\r\n", 0, offset + 1) if cr else 0)


def check_text(data: bytes, path: Path, end: int | None = None) -> None:
    """MeshError "not a text file" (with its line) unless ``data[:end]`` is text.

    The control-byte share is judged on the first :data:`BLOCK` bytes, NUL
    bytes everywhere.
    """
    text = data if end is None else data[:end]
    at = binary_offset(text[:BLOCK])
    if at < 0 and len(text) > BLOCK:
        at = text.find(b"\0", BLOCK)
    if at >= 0:
        raise MeshError("not a text file", path, line_of(data, at))


def sniff_file(path: Path, text_end: Callable[[bytes], int] | None = None) -> int:
    """Refuse a binary file from its first bytes, before it is read; returns its size.

    Parameters
    ----------
    path : Path
    text_end : callable, optional
        ``text_end(block)``: where the text part of the file ends in its first
        block (a PLY header); by default the whole file is text, and then a
        sparse file's first hole (zeros on disk) is a NUL byte too.

    Returns
    -------
    int
        The file's size; 0 when it is not a regular file or cannot be
        opened (the reader then says why, or checks the bytes it gets).
    """
    try:
        with open(path, "rb") as f:
            info = os.fstat(f.fileno())
            if not stat.S_ISREG(info.st_mode):
                return 0
            raw = f.read(BLOCK)
            block = to_utf8(raw, final=len(raw) == info.st_size)
            end = len(block) if text_end is None else text_end(block)
            at = binary_offset(block[:end])
            if at < 0 and text_end is None and info.st_size > len(raw):
                at = _first_hole(f.fileno(), info.st_size)
                if at >= 0:
                    line = _line_in_file(f, at, wide_encoding(raw))
                    raise MeshError("not a text file", path, line)
    except OSError:
        return 0
    if at >= 0:
        raise MeshError("not a text file", path, line_of(block, at))
    return info.st_size


def _first_hole(fd: int, size: int) -> int:
    """Offset of the first hole of a sparse file (its bytes read as zeros), or -1."""
    try:
        hole = os.lseek(fd, 0, os.SEEK_HOLE)
    except (OSError, AttributeError):  # no SEEK_HOLE here: the reader finds the zeros
        return -1
    return hole if hole < size else -1


def _line_in_file(f, offset: int, codec: str | None = None) -> int:
    """:func:`line_of` ``offset`` in an open file, read in blocks (memory stays small);
    ``codec``: the file is in this wide encoding (:func:`wide_encoding`)."""
    f.seek(0)
    line, last_cr, done = 1, False, 0
    decoder = None if codec is None else codecs.getincrementaldecoder(codec)("replace")
    while done < offset:
        chunk = f.read(min(1 << 20, offset - done))
        if not chunk:
            break
        done += len(chunk)
        if decoder is not None:
            chunk = decoder.decode(chunk).encode("utf-8", "surrogatepass")
            if not chunk:
                continue
        if last_cr and chunk[:1] == b"\n":
            line -= 1  # the CR LF split between two blocks is one line end
        line += line_of(chunk, len(chunk)) - 1
        last_cr = chunk[-1:] == b"\r"
    return line


def decode_name(raw: bytes) -> str:
    """A name from a file: UTF-8 when it is valid UTF-8, else Latin-1."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def candidate_paths(directory: Path, name: str) -> list[Path]:
    """Where a file named ``name`` in a mesh file may be: the name as text, and,
    for a Latin-1 name, the name's raw bytes (a file unpacked without conversion)."""
    paths = [directory / name]
    try:
        raw = name.encode("latin-1")
    except UnicodeEncodeError:
        return paths
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError:
        paths.append(directory / os.fsdecode(raw))
    return paths


_CR_TO_LF = bytes.maketrans(b"\r", b"\n")
#: Bytes looked at at once for a CR alone (a few MB of temporaries, whatever the file).
_CR_CHUNK = 1 << 22


def lone_crs(data: bytes) -> np.ndarray:
    """Offsets (int64) of the CR bytes of ``data`` that are not followed by a LF."""
    buf = np.frombuffer(data, np.uint8)
    found = []
    for start in range(0, len(buf), _CR_CHUNK):
        part = buf[start : start + _CR_CHUNK + 1]  # one byte more: a CR at the chunk's end
        lone = part[:-1] == 13
        lone &= part[1:] != 10
        if lone.any():
            found.append(np.flatnonzero(lone) + start)
    if len(buf) and buf[-1] == 13:
        found.append(np.array([len(buf) - 1]))
    return np.concatenate(found).astype(np.int64) if found else np.zeros(0, np.int64)


def line_feeds(data: bytes) -> bytes:
    """``data`` with every CR that ends a line alone (classic Mac OS, or mixed into a file
    of LF or CR LF lines) made a LF; offsets kept, CR LF left as it is.

    Costs a memchr on a file without CR; in a CR LF file, a vectorised pass in chunks
    (about 17 ms on 16 MB) finds whether any CR is alone.
    """
    if b"\r" not in data:
        return data
    if b"\n" not in data:
        return data.translate(_CR_TO_LF)
    where = lone_crs(data)
    if not where.size:
        return data
    out = bytearray(data)
    np.frombuffer(out, np.uint8)[where] = 10
    return bytes(out)


def text_lines(data: bytes) -> list[bytes]:
    """The lines of ``data`` (LF, CR LF or CR alone end a line), byte order mark removed."""
    if data.startswith(BOM):
        data = data[len(BOM) :]
    if b"\r" in data:
        data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    return data.split(b"\n")


def without_bom(data: bytes) -> bytes:
    """``data`` with a leading UTF-8 byte order mark blanked (offsets kept)."""
    return b"   " + data[3:] if data.startswith(BOM) else data


__all__ = [
    "BLOCK",
    "BOM",
    "CONTROL_SHARE",
    "WIDE_BOMS",
    "binary_offset",
    "candidate_paths",
    "check_text",
    "decode_name",
    "line_feeds",
    "line_of",
    "sniff_file",
    "text_lines",
    "to_utf8",
    "wide_encoding",
    "without_bom",
]
