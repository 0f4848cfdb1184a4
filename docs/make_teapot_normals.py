"""How the vertex normals of ``src/termshade/data/teapot.obj`` were made (kept for the record).

``python docs/make_teapot_normals.py [teapot.obj]`` rewrites the file in place with a
normal list. The Utah teapot is 32 Bezier patches; the file (alecjacobson/
common-3d-test-models, see ``data/SOURCES.md``) tessellates each patch on its own, so
the 403 vertices on the patches' shared edges are written once per patch (3644
vertices, 3241 positions). The spec's vertex normals average the faces around a
*vertex*, so each side of a shared edge averaged only its own patch: a visible seam
across the body and down its side. The spec lets built-in models set their normals
(docs/spec/shading.md section 4); these are the spec's rule applied to positions
instead of vertices: at each position the sum of the cross products ``(P2 - P1) x (P3 -
P1)`` of every triangle touching it (twice its area times its unit normal), normalised.
Every shared edge is smooth (the faces across one differ by at most 33 degrees), so no
crease is kept. Vertices and faces keep their order; each face corner names its
position's normal (``f v//n``), so vertex ``v`` of the file is still vertex ``v``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

TEAPOT = Path(__file__).resolve().parent.parent / "src" / "termshade" / "data" / "teapot.obj"


def read(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and 1-based faces (F, 3) of an OBJ of ``v`` and triangle ``f`` lines
    (a ``v//n`` corner is read as its vertex)."""
    vertices, faces = [], []
    for line in path.read_text().splitlines():
        part = line.split()
        if part and part[0] == "v":
            vertices.append([float(x) for x in part[1:4]])
        elif part and part[0] == "f":
            faces.append([int(c.split("/")[0]) for c in part[1:4]])
    return np.array(vertices), np.array(faces, np.int64)


def position_normals(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals (P, 3) of the distinct positions, and each vertex's position (V,)."""
    positions, at = np.unique(vertices, axis=0, return_inverse=True)
    at = at.reshape(-1)
    p1, p2, p3 = (vertices[faces[:, k] - 1] for k in range(3))
    cross = np.cross(p2 - p1, p3 - p1)
    total = np.zeros((len(positions), 3))
    for k in range(3):
        np.add.at(total, at[faces[:, k] - 1], cross)
    return total / np.linalg.norm(total, axis=1, keepdims=True), at


def main(argv: list[str]) -> int:
    path = Path(argv[0]) if argv else TEAPOT
    vertices, faces = read(path)
    normals, at = position_normals(vertices, faces)
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices]
    lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in normals]
    for face in faces:
        lines.append("f " + " ".join(f"{v}//{at[v - 1] + 1}" for v in face))
    path.write_text("\n".join(lines) + "\n")
    print(f"{path}: {len(vertices)} vertices, {len(normals)} normals, {len(faces)} faces")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
