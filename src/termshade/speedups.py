"""The switches of the speed tricks: each has a plain fallback that gives identical results.

========================== ===================================================================
``TERMSHADE_WARM_CACHE=0``  cached kernels load through numba's own ``cache=True``
                            (:class:`termshade.jit.WarmCache` off)
``TERMSHADE_REHEARSAL=0``   no rehearsal threads: nothing loads a frame's or a reader's
                            kernels ahead on another thread (:func:`termshade.api.rehearsal`,
                            :func:`termshade.threads.alongside`)
``TERMSHADE_PARSE_THREADS`` at most this many threads read one OBJ or PLY file
                            (:mod:`termshade.io._parallel`); ``1``: one thread
``TERMSHADE_FAST_PATHS=0``  no special-case shortcuts: all-triangle meshes go through the
                            triangulation kernel, lone triangles through the polygon loop
                            of ``geometry._face_kernel``, binary PLY bodies through the
                            parsing kernel instead of numpy records
``TERMSHADE_MESH_CACHE=0``  every mesh file is parsed: none is loaded from the copies kept
                            in ``~/.cache/termshade/meshes`` (:mod:`termshade.io.meshcache`)
``TERMSHADE_TABLE_CACHE=0`` a palette's colour pairs are computed in each run, none kept in
                            ``~/.cache/termshade/tables`` (:mod:`termshade.io.tables`)
``TERMSHADE_CLASS_CACHE=0`` every dataclass of termshade's compiles its methods, none is
                            taken from ``~/.cache/termshade/classes-*.marshal``
                            (:mod:`termshade.classcache`)
``TERMSHADE_HEAP=0``        glibc's malloc keeps its own settings: a command's first frame
                            maps and faults in its arrays anew (:mod:`termshade.cli.heap`)
``TERMSHADE_HUGE_PAGES=0``  the heap a first frame uses is not marked for transparent huge
                            pages; its first touch faults 4 KiB at a time
                            (:func:`termshade.cli.heap.huge_heap_ahead`)
``TERMSHADE_RASTER_...=0``  ``TERMSHADE_RASTER_THREADS=0``: the plain raster's first passes
                            over a large mesh run on one thread, not two
                            (:func:`termshade.plain.raster.in_halves`)
========================== ===================================================================

Unset, or any other value, leaves a trick on. The switches are read when the
trick is about to be used, so a test (or a user) may set them at any time.
This module imports nothing of termshade and never imports numba.
"""

from __future__ import annotations

import os

WARM_CACHE = "TERMSHADE_WARM_CACHE"
REHEARSAL = "TERMSHADE_REHEARSAL"
PARSE_THREADS = "TERMSHADE_PARSE_THREADS"
FAST_PATHS = "TERMSHADE_FAST_PATHS"
MESH_CACHE = "TERMSHADE_MESH_CACHE"
TABLE_CACHE = "TERMSHADE_TABLE_CACHE"
HEAP = "TERMSHADE_HEAP"
HUGE_PAGES = "TERMSHADE_HUGE_PAGES"
CLASS_CACHE = "TERMSHADE_CLASS_CACHE"
RASTER_THREADS = "TERMSHADE_RASTER_THREADS"


def on(name: str, env: dict[str, str] | os._Environ[str] = os.environ) -> bool:
    """False when the switch ``name`` (one of this module's constants) is ``0``."""
    return env.get(name, "1").strip() != "0"


def parse_threads(env: dict[str, str] | os._Environ[str] = os.environ) -> int | None:
    """The user's ``TERMSHADE_PARSE_THREADS`` (at least 1), or None when unset or not
    a whole number (as many as the CPUs allow)."""
    value = env.get(PARSE_THREADS, "").strip()
    return max(1, int(value)) if value.isdigit() else None
