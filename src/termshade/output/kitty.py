"""The kitty graphics protocol: escape sequences that show an RGBA image.

Data only: the bytes of the commands, no terminal I/O (the viewer and the CLI
write them; shared memory and temporary files are made by
:mod:`termshade.graphics`). Protocol reference:
https://sw.kovidgoyal.net/kitty/graphics-protocol/

A command is ``ESC _ G <key=value,...> ; <base64 payload> ESC \\``. A payload
longer than :data:`CHUNK` base64 bytes is sent in chunks: every chunk but the
last has ``m=1``; the keys go with the first chunk only.

Animation without blank frames: two image ids are used in turn. Frame n is
transmitted and placed under one id, then the other id's image (frame n - 1)
is deleted, so the terminal always has a whole picture to show
(:func:`frame`).
"""

from __future__ import annotations

import base64
import zlib
from collections.abc import Callable
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # numpy is imported where arrays are read: the query needs none of it
    import numpy as np

START = b"\x1b_G"
END = b"\x1b\\"

CHUNK = 4096
"""Base64 bytes per chunk (the protocol's limit)."""

QUERY_ID = 31
"""Image id of the support query (:data:`QUERY`)."""

QUERY = START + b"i=31,s=1,v=1,a=q,t=d,f=24;" + base64.b64encode(b"\0\0\0") + END
"""Asks whether the terminal understands the protocol: one RGB pixel, sent with
``a=q`` (checked, not stored). A terminal that does answers ``ESC _ G i=31;OK ESC \\``."""

IMAGE_IDS = (0x7E5A, 0x7E5B)
"""The two image ids the viewer's frames alternate between."""

ZLIB_LEVEL = 1
"""zlib level of compressed payloads: level 1 is 3-4x faster than 6 and the
rendered frames (flat background, smooth shading) shrink nearly as much."""


def command(keys: dict[str, object], payload: bytes = b"") -> bytes:
    """One graphics command with ``keys`` and a raw ``payload`` (base64-encoded
    here), split into chunks of :data:`CHUNK` base64 bytes.

    Examples
    --------
    >>> command({"a": "d", "d": "I", "i": 7})
    b'\\x1b_Ga=d,d=I,i=7\\x1b\\\\'
    """
    head = ",".join(f"{k}={v}" for k, v in keys.items()).encode("ascii")
    data = base64.b64encode(payload)
    if len(data) <= CHUNK:
        return START + head + (b";" + data if data else b"") + END
    parts = [data[i : i + CHUNK] for i in range(0, len(data), CHUNK)]
    out = [START, head, b",m=1;", parts[0], END]
    for part in parts[1:-1]:
        out += [START, b"m=1;", part, END]
    out += [START, b"m=0;", parts[-1], END]
    return b"".join(out)


def pixels(rgba: np.ndarray, opaque: bool = False) -> tuple[int, bytes]:
    """The pixel format and raw bytes of an image: ``f=24`` (RGB) when ``opaque``
    or every alpha is 255, else ``f=32`` (RGBA).

    Parameters
    ----------
    rgba : ndarray, shape (H, W, 4), uint8
    """
    import numpy as np

    if opaque or bool(np.all(rgba[..., 3] == 255)):
        return 24, np.ascontiguousarray(rgba[..., :3]).tobytes()
    return 32, np.ascontiguousarray(rgba).tobytes()


def image(
    rgba: np.ndarray,
    *,
    cols: int,
    rows: int,
    image_id: int | None = None,
    placement_id: int | None = None,
    compress: bool = True,
    move_cursor: bool = True,
    opaque: bool = False,
    z: int | None = None,
) -> bytes:
    """Transmit an image and show it at the cursor, scaled to ``cols`` x ``rows``
    cells (``a=T``, direct transmission).

    Parameters
    ----------
    rgba : ndarray, shape (H, W, 4), uint8
        Alpha 0 shows the terminal's background.
    cols, rows : int
        Cells the image covers; 0 x 0: its own size (no ``c``, ``r``).
    image_id, placement_id : int, optional
        Ids of the image and its placement (a later command can replace or delete
        them); without, the terminal picks one.
    compress : bool
        zlib-compress the pixels (``o=z``).
    move_cursor : bool
        False: the cursor stays where it was (``C=1``), as the viewer wants.
    opaque : bool
        Send RGB without alpha.
    z : int, optional
        z-index of the placement (negative: under the text).
    """
    height, width = rgba.shape[:2]
    fmt, raw = pixels(rgba, opaque)
    keys: dict[str, object] = {"a": "T", "f": fmt, "s": width, "v": height}
    if cols and rows:
        keys |= {"c": cols, "r": rows}
    if compress:
        raw = zlib.compress(raw, ZLIB_LEVEL)
        keys["o"] = "z"
    if image_id is not None:
        keys["i"] = image_id
    if placement_id is not None:
        keys["p"] = placement_id
    if z is not None:
        keys["z"] = z
    keys["q"] = 2
    if not move_cursor:
        keys["C"] = 1
    return command(keys, raw)


def shared_image(
    name: str,
    size: int,
    *,
    width: int,
    height: int,
    fmt: int,
    cols: int,
    rows: int,
    image_id: int,
    placement_id: int,
    medium: str = "s",
) -> bytes:
    """Show an image whose raw pixels the terminal reads from a POSIX shared-memory
    object (``medium="s"``) or a temporary file (``"t"``) named ``name``, of
    ``size`` bytes; the terminal removes it after reading."""
    keys: dict[str, object] = {
        "a": "T",
        "t": medium,
        "f": fmt,
        "s": width,
        "v": height,
        "S": size,
        "c": cols,
        "r": rows,
        "i": image_id,
        "p": placement_id,
        "q": 2,
        "C": 1,
    }
    return command(keys, name.encode("utf-8"))


def delete(image_id: int | None = None) -> bytes:
    """Delete the image ``image_id`` and free its data (``a=d,d=I``); None: every
    image the terminal shows (``d=A``)."""
    if image_id is None:
        return command({"a": "d", "d": "A", "q": 2})
    return command({"a": "d", "d": "I", "i": image_id, "q": 2})


def frame(
    rgba: np.ndarray,
    cols: int,
    rows: int,
    serial: int,
    compress: bool = True,
    z: int | None = None,
    writer: Callable[[bytes], str] | None = None,
) -> bytes:
    """Frame number ``serial`` of an animation at the cursor, without a blank in
    between: shown under ``IMAGE_IDS[serial % 2]``, then the previous frame's
    image deleted. The cursor does not move.

    ``writer(raw) -> name``: the raw pixels go to the terminal that way (shared
    memory, :func:`termshade.graphics.write_shm`) and the stream only names them
    (:func:`shared_image`); None: in the stream (:func:`image`)."""
    new, old = IMAGE_IDS[serial % 2], IMAGE_IDS[(serial + 1) % 2]
    if writer is None:
        shown = image(
            rgba,
            cols=cols,
            rows=rows,
            image_id=new,
            placement_id=1,
            compress=compress,
            move_cursor=False,
            z=z,
        )
    else:
        fmt, raw = pixels(rgba)
        height, width = rgba.shape[:2]
        shown = shared_image(
            writer(raw),
            len(raw),
            width=width,
            height=height,
            fmt=fmt,
            cols=cols,
            rows=rows,
            image_id=new,
            placement_id=1,
        )
    return shown + (delete(old) if serial > 0 else b"")


def decode(data: bytes) -> list[tuple[dict[str, str], bytes]]:
    """The commands in ``data`` as (keys, raw payload), chunks joined: the inverse
    of :func:`command`, for tests and for reading a ``.kitty`` file."""
    out: list[tuple[dict[str, str], bytes]] = []
    pending: tuple[dict[str, str], list[bytes]] | None = None
    pos = 0
    while (start := data.find(START, pos)) >= 0:
        end = data.index(END, start)
        body = data[start + len(START) : end]
        head, _, payload = body.partition(b";")
        keys = dict(kv.split("=", 1) for kv in head.decode("ascii").split(",") if kv)
        more = keys.pop("m", "0") == "1"
        if pending is None:
            pending = (keys, [payload])
        else:
            pending[1].append(payload)
        if not more:
            out.append((pending[0], base64.b64decode(b"".join(pending[1]))))
            pending = None
        pos = end + len(END)
    return out
