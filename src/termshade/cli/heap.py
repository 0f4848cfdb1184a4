"""A command's process keeps the memory it frees, for its next arrays (glibc).

glibc's ``malloc`` serves each block of 128 KiB or more by its own ``mmap`` and
gives it back at ``free``; it raises that threshold (up to 32 MiB) only after the
first such block is freed. A frame's arrays are a few MiB each, so the first frame of
a process maps and faults in every page of every temporary again: 20,000 page faults,
about 20 ms of a 640x480 render on the numpy path (70 ms against 47 ms with this).
:func:`keep_freed_memory` starts the process where glibc would end up after its first
frames: blocks under :data:`MMAP_FROM` come from the heap, and up to :data:`KEEP` of
freed heap is kept instead of trimmed. The heap then stays at the job's peak, however
long it runs; it does not grow with the job's length.

The switch ``TERMSHADE_HEAP=0`` (:mod:`termshade.speedups`) leaves malloc as it is;
so does any C library but glibc. Nothing else changes: the frames are the same bytes.
"""

from __future__ import annotations

import os

from termshade import speedups

M_TRIM_THRESHOLD = -1
"""``mallopt`` parameter (glibc ``malloc.h``): free heap kept at its top before trimming."""

M_MMAP_THRESHOLD = -3
"""``mallopt`` parameter: the size from which a block is mapped on its own."""

MMAP_FROM = 32 << 20
"""Blocks from 32 MiB (glibc's own ceiling of its moving threshold) are mapped alone."""

KEEP = 256 << 20
"""Up to 256 MiB of freed heap is kept for the next frame."""


def glibc(confstr=os.confstr) -> bool:
    """True when the process runs on the GNU C library."""
    try:
        return (confstr("CS_GNU_LIBC_VERSION") or "").startswith("glibc")
    except (ValueError, OSError, AttributeError):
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
    return bool(mallopt(M_MMAP_THRESHOLD, MMAP_FROM) == 1 and mallopt(M_TRIM_THRESHOLD, KEEP) == 1)
