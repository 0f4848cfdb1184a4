"""Reading on several threads: where a file is cut."""

from __future__ import annotations

from termshade.io._parallel import part_bounds


def test_part_bounds_split_after_line_feeds_only():
    data = b"v 1 2 3\n" * 1000
    bounds = part_bounds(data, 7)
    assert bounds[0] == 0 and bounds[-1] == len(data) and len(bounds) == 8
    assert all(data[b - 1 : b] == b"\n" for b in bounds[1:-1])
    assert part_bounds(b"no line feed at all", 4) == [0, 19]
    assert part_bounds(b"", 3) == [0, 0]
