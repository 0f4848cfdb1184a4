"""Write a mesh as binary STL for a peer viewer of ``bench_peers.py``.

Usage::

    python benchmarks/peer_meshes.py MESH OUT.stl [--radius R] [--z-up]

Reads MESH with trimesh (``process=False``: vertex order and faces as in the
file) and writes its triangles as a binary STL (80-byte header, triangle count,
then per triangle a zero normal, three float32 vertices and a zero attribute
word). ``--radius R`` centres the model on its bounding box's centre and scales
it so that its farthest vertex is R from there, for a peer that draws the file
at a fixed camera; ``--z-up`` turns a y-up model (OBJ's custom) to z up by a
rotation about x, ``(x, y, z) -> (x, -z, y)``, which keeps the winding.
Folders above OUT are made. For the TermGL demo (a fixed camera, model scale
0.12, the file ``demo/utah_teapot.stl`` below the folder it runs in)
``--radius 11 --z-up`` fills most of its 80x40-cell picture.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

STL_RECORD = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])


def stl_bytes(triangles: np.ndarray) -> bytes:
    """Binary STL of ``triangles``, shape (n, 3, 3), normals and attributes zero."""
    records = np.zeros(len(triangles), dtype=STL_RECORD)
    records["vertices"] = triangles
    header = b"termshade benchmarks/peer_meshes.py".ljust(80, b" ")
    return header + np.uint32(len(triangles)).tobytes() + records.tobytes()


def fit(vertices: np.ndarray, radius: float) -> np.ndarray:
    """Centre on the bounding box's centre; the farthest vertex at ``radius``."""
    centred = vertices - (vertices.min(0) + vertices.max(0)) / 2
    return centred * (radius / np.linalg.norm(centred, axis=1).max())


def z_up(vertices: np.ndarray) -> np.ndarray:
    """y up -> z up: a rotation by +90 degrees about x, ``(x, y, z) -> (x, -z, y)``."""
    return np.stack([vertices[:, 0], -vertices[:, 2], vertices[:, 1]], axis=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mesh", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("--radius", type=float, default=None)
    parser.add_argument("--z-up", action="store_true")
    args = parser.parse_args()

    import trimesh

    mesh = trimesh.load(args.mesh, force="mesh", process=False)
    vertices = np.asarray(mesh.vertices, np.float64)
    faces = np.asarray(mesh.faces, np.int64)
    if args.radius is not None:
        vertices = fit(vertices, args.radius)
    if args.z_up:
        vertices = z_up(vertices)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_bytes(stl_bytes(vertices[faces].astype(np.float32)))
    print(f"{args.out}: {len(faces)} triangles")


if __name__ == "__main__":
    main()
