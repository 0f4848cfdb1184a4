"""Reading a large text file on several cores: where to cut it.

The parsing kernels release the GIL (``nogil=True``), so plain threads
(:mod:`termshade.threads`) run them in parallel. A part always ends just
after a line feed, so no statement is split between two parts.

``TERMSHADE_PARSE_THREADS=N`` (:mod:`termshade.speedups`) caps the threads;
with 1 a file is read in one part, with the same result.
"""

from __future__ import annotations

from termshade import speedups
from termshade.threads import cpu_count

#: Smallest part worth a thread of its own (bytes): below it, one thread.
MIN_PART = 4 << 20
MAX_PARTS = 8


def max_threads() -> int:
    """How many threads may read one file: one per CPU, at most :data:`MAX_PARTS` and
    at most ``TERMSHADE_PARSE_THREADS``."""
    return min(cpu_count(), MAX_PARTS, speedups.parse_threads() or MAX_PARTS)


def part_bounds(data: bytes, parts: int | None = None) -> list[int]:
    """Offsets splitting ``data`` into about equal parts at line feeds.

    Parameters
    ----------
    data : bytes
    parts : int, optional
        How many parts to aim for; by default :func:`max_threads`, each at
        least :data:`MIN_PART` bytes.

    Returns
    -------
    list of int
        ``[0, b1, ..., len(data)]``, strictly increasing; each inner bound is
        just after a line feed.
    """
    n = len(data)
    if parts is None:
        parts = max(1, min(max_threads(), n // MIN_PART))
    bounds = [0]
    for j in range(1, parts):
        cut = data.find(b"\n", max(bounds[-1], j * n // parts))
        if cut < 0 or cut + 1 >= n:
            break
        if cut + 1 > bounds[-1]:
            bounds.append(cut + 1)
    bounds.append(n)
    return bounds
