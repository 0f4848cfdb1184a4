"""How ``src/termshade/data/tux.obj`` was made (kept for the record; users never run it).

``python docs/make_tux.py SOURCE.obj OUT.obj [TRIANGLES]`` decimates the CC0
Tux model (``linux-mascot-tux.obj``, 41,184 triangles, see
``src/termshade/data/SOURCES.md``) to about TRIANGLES triangles (default
8000). Needs the ``fast-simplification`` package, which termshade itself does
not depend on.

Each material's faces are simplified on their own with their borders kept,
so the edges where two materials meet stay exactly as they are on both sides
(the result is closed like the original), and the parts are joined again by
exact position. The file's normals and texture coordinates are dropped: the
pipeline computes smooth vertex normals (area-weighted, docs/spec/shading.md §4).
"""

from __future__ import annotations

import sys

import fast_simplification
import numpy as np


def read(path: str) -> tuple[np.ndarray, dict[str, list[tuple[int, int, int]]]]:
    """Positions (V, 3) float64 and, per material in file order, fan-split triangles."""
    vertices, groups, current = [], {}, None
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                vertices.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("usemtl"):
                current = line.split()[1]
                groups.setdefault(current, [])
            elif line.startswith("f "):
                idx = [int(t.split("/")[0]) - 1 for t in line.split()[1:]]
                for k in range(1, len(idx) - 1):  # the file's polygons are convex quads
                    groups.setdefault(current, []).append((idx[0], idx[k], idx[k + 1]))
    return np.array(vertices), groups


def decimate(vertices: np.ndarray, groups: dict, target: int) -> tuple[list, dict]:
    """Simplify each material's triangles, borders kept; join the parts by position."""
    total = sum(len(g) for g in groups.values())
    out_vertices, index_of, out_groups = [], {}, {}
    for name, triangles in groups.items():
        tri = np.array(triangles)
        used, local = np.unique(tri, return_inverse=True)
        points, faces = fast_simplification.simplify(
            vertices[used],
            local.reshape(-1, 3).astype(np.int32),
            target_count=max(4, round(target * len(tri) / total)),
            preserve_border=True,
            agg=3,
        )
        remap = np.empty(len(points), np.int64)
        for i, p in enumerate(points):  # kept border vertices are bit-for-bit the input's
            remap[i] = index_of.setdefault(tuple(p), len(out_vertices))
            if remap[i] == len(out_vertices):
                out_vertices.append(p)
        out_groups[name] = remap[faces]
    return out_vertices, out_groups


def write(path: str, vertices: list, groups: dict) -> None:
    def num(x: float) -> str:
        return ("%.6f" % x).rstrip("0").rstrip(".") if x else "0"

    with open(path, "w") as f:
        f.write(
            "# Tux, the Linux mascot, by Vido89 (CC0 1.0, public domain); "
            "decimated, see SOURCES.md\nmtllib tux.mtl\n"
        )
        for p in vertices:
            f.write(f"v {num(p[0])} {num(p[1])} {num(p[2])}\n")
        for name, faces in groups.items():
            f.write(f"usemtl {name}\n")
            for a, b, c in faces + 1:
                f.write(f"f {a} {b} {c}\n")


def main() -> None:
    source, out = sys.argv[1], sys.argv[2]
    target = int(sys.argv[3]) if len(sys.argv) > 3 else 8000
    vertices, groups = read(source)
    write(out, *decimate(vertices, groups, target))


if __name__ == "__main__":
    main()
