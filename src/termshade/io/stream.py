"""Files that are not regular files: named pipes are read as streams, devices refused.

A mesh (or scene) path may be a named pipe (``mkfifo``, ``<(cat model.obj)``,
``/dev/stdin``): it is read to its end, at most :data:`STREAM_LIMIT` bytes, as
standard input is for the model ``-``, its format from its extension or else from
its first bytes (:func:`sniff_mesh_format`). A pipe that nothing writes to for
:data:`PIPE_WAIT` seconds is an error, so a pipe without a writer does not hang the
command (on a terminal, a note says what it waits for after half a second). A
character or block device (``/dev/zero``, ``/dev/null``, a disk) or a
socket is refused at once (:func:`special_kind`): reading one has no end, or no use.
"""

from __future__ import annotations

import os
import select
import stat
import sys
from pathlib import Path
from typing import BinaryIO

from termshade.errors import MeshError, TermshadeError
from termshade.io.text import BOM, to_utf8

#: Largest mesh read from a stream (standard input or a named pipe), bytes.
STREAM_LIMIT = 1 << 31
#: Seconds a named pipe may stay silent (no writer yet, or one that writes nothing).
PIPE_WAIT = 10.0
#: Seconds of silence after which a terminal is told what the command waits for.
NOTE_AFTER = 0.5
_CHUNK = 1 << 20


def special_kind(mode: int) -> str | None:
    """What a file of ``st_mode`` is when it is not a regular file or a directory:
    ``"a named pipe"``, ``"a character device"``, ``"a block device"``, ``"a socket"``;
    None for a regular file or a directory."""
    if stat.S_ISFIFO(mode):
        return "a named pipe"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return None


def stat_kind(path: str | os.PathLike[str]) -> str | None:
    """:func:`special_kind` of the file at ``path`` (links followed); None when it
    cannot be looked at (the reader then says why)."""
    try:
        return special_kind(os.stat(path).st_mode)
    except (OSError, ValueError):
        return None


def refuse_device(
    path: str | os.PathLike[str], kind: str, error: type[TermshadeError] = MeshError
) -> TermshadeError:
    """The one-line error for a device or socket given as a file."""
    return error(f"not a regular file ({kind}); give a file, a named pipe or '-'", path)


def read_pipe(
    path: str | os.PathLike[str],
    limit: int = STREAM_LIMIT,
    wait: float = PIPE_WAIT,
    error: type[TermshadeError] = MeshError,
) -> bytes:
    """The bytes of the named pipe ``path``, to its end.

    Raises ``error`` when nothing comes through it for ``wait`` seconds (no writer,
    or a writer that writes nothing), or when it sends more than ``limit`` bytes.
    Memory: what was sent, and one chunk of 1 MiB.
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # returns at once, writer or not
    except OSError as exc:
        raise error(f"cannot read: {(exc.strerror or str(exc)).lower()}", path) from None
    chunks: list[bytes] = []
    total = 0
    try:
        poller = select.poll()
        poller.register(fd, select.POLLIN)
        first = min(wait, NOTE_AFTER)
        quiet = not poller.poll(int(1000 * first))
        if quiet:
            _note(f"termshade: waiting for something to write to {os.fspath(path)}")
        timeout = wait - first  # of the first wait, what is left; then the whole wait
        while True:
            if quiet and not poller.poll(int(timeout * 1000)):
                raise error(
                    f"nothing came through the named pipe in {wait:g} s "
                    "(is anything writing to it?)",
                    path,
                )
            quiet, timeout = True, wait
            try:
                chunk = os.read(fd, _CHUNK)
            except BlockingIOError:  # a writer is there, its data is not yet
                continue
            if not chunk:  # every writer has closed it
                break
            total += len(chunk)
            if total > limit:
                raise error(f"a named pipe may send at most {limit:,} bytes", path)
            chunks.append(chunk)
    finally:
        os.close(fd)
    return b"".join(chunks)


def _note(text: str) -> None:
    """``text`` on standard error when that is a terminal (as ``record``'s progress)."""
    try:
        if sys.stderr.isatty():
            print(text, file=sys.stderr, flush=True)
    except (AttributeError, ValueError, OSError):
        pass


def read_stream(stream: BinaryIO, limit: int = STREAM_LIMIT) -> bytes:
    """At most ``limit`` bytes of ``stream`` (standard input), read to its end in chunks;
    :class:`MeshError` naming ``-`` when it holds more."""
    chunks: list[bytes] = []
    total = 0
    while True:
        chunk = stream.read(_CHUNK)
        if not chunk:
            return b"".join(chunks)
        total += len(chunk)
        if total > limit:
            raise MeshError(f"a mesh on standard input may have at most {limit:,} bytes", "-")
        chunks.append(chunk)


def sniff_mesh_format(head: bytes) -> str:
    """The mesh format of a file by its first bytes: ``ply``, ``glb``, ``gltf``, ``off``,
    ``stl`` (binary or ASCII ``solid``), else ``obj``. A UTF-16 text is judged by its
    characters."""
    if head[:4] == b"glTF":
        return "glb"
    text = to_utf8(head, final=False)
    start = text.removeprefix(BOM).lstrip()
    if start[:3].lower() == b"ply":
        return "ply"
    if start[:1] == b"{":
        return "gltf"
    if start[:3] in (b"OFF", b"COF", b"NOF") or start[:4] == b"STOF":
        return "off"
    if start[:5].lower() == b"solid" or (len(text) >= 84 and b"\0" in text[:84]):
        return "stl"
    return "obj"


def mesh_format_of(path: Path, data: bytes, known: tuple[str, ...]) -> str:
    """The format of a stream's bytes: its name's extension when that is a known one
    (``known``, with dots), else :func:`sniff_mesh_format`."""
    ext = path.suffix.lower()
    return ext[1:] if ext in known else sniff_mesh_format(data[:4096])


__all__ = [
    "PIPE_WAIT",
    "STREAM_LIMIT",
    "mesh_format_of",
    "read_pipe",
    "read_stream",
    "refuse_device",
    "sniff_mesh_format",
    "special_kind",
    "stat_kind",
]
