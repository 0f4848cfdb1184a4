"""A command's process keeps the memory it frees, for its next arrays (glibc).

glibc's ``malloc`` serves each block of 128 KiB or more by its own ``mmap`` and
gives it back at ``free``; it raises that threshold (up to 32 MiB) only after the
first such block is freed, and trims the heap's free top beyond twice that. A frame's
arrays are a few MiB each, so the first frame of a process maps and faults in every
page of every temporary anew: 20,000 page faults, about 20 ms of a 640x480 render on
the numpy path (70 ms against 47 ms with this). :func:`keep_freed_memory` sets both
from the start: blocks under :data:`MMAP_FROM` come from the heap, and up to
:data:`KEEP` of free heap top is kept instead of trimmed. So the process holds on to
what its largest frame needed (plus what fragmentation pins, as glibc's own moving
threshold does after a first frame): the memory of a long job stays at its peak, it
does not grow with the job's length.

The switch ``TERMSHADE_HEAP=0`` (:mod:`termshade.speedups`) leaves malloc as it is;
so does any C library but glibc. Nothing else changes: the frames are the same bytes.
"""

from __future__ import annotations

import os
from collections.abc import Callable

from termshade import speedups

M_TRIM_THRESHOLD = -1
"""``mallopt`` parameter (glibc ``malloc.h``): free heap kept at its top before trimming."""

M_MMAP_THRESHOLD = -3
"""``mallopt`` parameter: the size from which a block is mapped on its own."""

MMAP_FROM = 32 << 20
"""Blocks from 32 MiB (glibc's own ceiling of its moving threshold) are mapped alone."""

KEEP = 64 << 20
"""Up to 64 MiB of free heap top is kept for the next frame (a 640x480 frame's
temporaries are about 20 MiB; blocks from 32 MiB are mapped alone anyway)."""


def glibc(confstr: Callable[[str], str | None] | None = None) -> bool:
    """True when the process runs on the GNU C library (``os.confstr`` says so; a
    system without ``confstr`` is not glibc)."""
    ask = confstr or getattr(os, "confstr", None)
    if ask is None:
        return False
    try:
        return (ask("CS_GNU_LIBC_VERSION") or "").startswith("glibc")
    except (ValueError, OSError):
        return False


def keep_freed_memory(env: dict[str, str] | os._Environ[str] = os.environ) -> bool:
    """Tell glibc's malloc to serve frame-sized blocks from a heap it keeps (see the
    module docstring); returns whether it took both settings. Call it once, early in a
    command (it sets the whole process's allocator)."""
    if not speedups.on(speedups.HEAP, env) or not glibc():
        return False
    import ctypes  # numpy imports it too

    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mallopt.restype = ctypes.c_int
    return mallopt(M_MMAP_THRESHOLD, MMAP_FROM) == 1 and mallopt(M_TRIM_THRESHOLD, KEEP) == 1
