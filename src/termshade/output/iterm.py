"""iTerm2 inline images: ``OSC 1337 ; File=... : <base64 PNG> BEL``.

Data only. Reference: https://iterm2.com/documentation-images.html. iTerm2,
WezTerm and mintty show such an image at the cursor, scaled to the cells given.
"""

from __future__ import annotations

import base64
import re

START = b"\x1b]1337;File="
BEL = b"\x07"


def image(png: bytes, cols: int | str, rows: int | str) -> bytes:
    """Show the PNG ``png`` at the cursor, stretched over ``cols`` x ``rows`` cells
    (``preserveAspectRatio=0``: the caller renders it in the cells' proportion).
    A size may also be given in pixels, ``"640px"``."""
    head = f"inline=1;size={len(png)};width={cols};height={rows};preserveAspectRatio=0:"
    return START + head.encode("ascii") + base64.b64encode(png) + BEL


_IMAGE = re.compile(rb"\x1b\]1337;File=([^:\x07]*):([A-Za-z0-9+/=]*)\x07")


def decode(data: bytes) -> list[tuple[dict[str, str], bytes]]:
    """The images in ``data`` as (arguments, PNG bytes): the inverse of :func:`image`."""
    out = []
    for m in _IMAGE.finditer(data):
        args = dict(kv.split("=", 1) for kv in m.group(1).decode("ascii").split(";") if kv)
        out.append((args, base64.b64decode(m.group(2))))
    return out
