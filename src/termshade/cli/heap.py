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

A first touch costs 0.3-1 ms per MiB on this machine kind (a virtual machine: each
4 KiB page faults on its own), so before a large first frame the heap it will use is
also marked for transparent huge pages (:func:`frame_ahead`): the teapot's first
640x480 render in a new process, 50 -> 37-40 ms (the second one: 31).

The switch ``TERMSHADE_HEAP=0`` (:mod:`termshade.speedups`) leaves malloc as it is;
so does any C library but glibc; ``TERMSHADE_HUGE_PAGES=0`` keeps the heap settings
without the huge pages. Nothing else changes: the frames are the same bytes.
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


AHEAD = 30 << 20
"""Most heap prepared for huge pages (:func:`frame_ahead`): under :data:`MMAP_FROM`, so
that it comes from the heap."""

BYTES_PER_PIXEL = 64
"""About what a frame's arrays and temporaries take a pixel (640x480: ~20 MiB)."""

HUGE_FROM = 200_000
"""Frames of this many pixels or more start on huge pages (a 640x480 PNG: 307,200)."""

HUGE_PAGE = 2 << 20
"""A transparent huge page on x86-64 and most arm64 kernels."""

MADV_HUGEPAGE = 14
"""``madvise`` advice (Linux ``mman-common.h``): back the range with huge pages."""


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
    global _KEEPING
    _KEEPING = mallopt(M_MMAP_THRESHOLD, MMAP_FROM) == 1 and mallopt(M_TRIM_THRESHOLD, KEEP) == 1
    return _KEEPING


_KEEPING = False  # keep_freed_memory took its settings in this process
_AHEAD = False  # frame_ahead marked a range


def frame_ahead(pixels: int, env: dict[str, str] | os._Environ[str] = os.environ) -> bool:
    """Before a large first frame (``pixels`` at least :data:`HUGE_FROM`) in a process whose
    heap is kept (:func:`keep_freed_memory`): :func:`huge_heap_ahead` for about its arrays
    (:data:`BYTES_PER_PIXEL` each, at most :data:`AHEAD`), once. A small frame is left to
    4 KiB pages: it would touch a few KiB of each 2 MiB page and pay for zeroing all of it
    (the viewer's 160x48 first frame: 36 -> 45 ms with huge pages). Returns whether a
    range was marked now."""
    global _AHEAD
    if _AHEAD or not _KEEPING or pixels < HUGE_FROM or not speedups.on(speedups.HUGE_PAGES, env):
        return False
    _AHEAD = huge_heap_ahead(min(BYTES_PER_PIXEL * pixels, AHEAD))
    return _AHEAD


def huge_heap_ahead(size: int = AHEAD) -> bool:
    """Grow the heap by ``size`` bytes without touching them, ask the kernel to back that
    range with transparent huge pages (``madvise(MADV_HUGEPAGE)``), and free it, so that
    the next arrays are carved from it: their first touch then faults 2 MiB at a time
    instead of 4 KiB (where the kernel's THP mode is ``always`` or ``madvise``; under
    ``never`` it changes nothing). Returns whether the kernel took the advice."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    try:
        malloc, free, madvise = libc.malloc, libc.free, libc.madvise
    except AttributeError:
        return False
    malloc.restype, malloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t]
    free.restype, free.argtypes = None, [ctypes.c_void_p]
    madvise.restype = ctypes.c_int
    madvise.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
    block = malloc(size)
    if not block:
        return False
    try:  # the whole huge pages inside the block (its header and the heap's top aside)
        start = -(-block // HUGE_PAGE) * HUGE_PAGE
        end = (block + size) // HUGE_PAGE * HUGE_PAGE
        return end > start and madvise(start, end - start, MADV_HUGEPAGE) == 0
    finally:
        free(block)  # kept at the heap's top: KEEP is larger
