"""The speed tricks' switches: each fallback gives what the trick gives."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys

import numpy as np
import pytest

import termshade
from termshade import api, geometry, kernels, speedups, threads
from termshade.io import _parallel, load_mesh
from termshade.io._triangulate import split_polygons
from termshade.mesh import Mesh
from termshade.plain import geometry as plain_geometry


def test_switches_are_on_unless_0():
    assert speedups.on(speedups.REHEARSAL, {})
    assert speedups.on(speedups.REHEARSAL, {speedups.REHEARSAL: "1"})
    assert not speedups.on(speedups.REHEARSAL, {speedups.REHEARSAL: " 0 "})
    assert speedups.parse_threads({}) is None
    assert speedups.parse_threads({speedups.PARSE_THREADS: "3"}) == 3
    assert speedups.parse_threads({speedups.PARSE_THREADS: "0"}) == 1
    assert speedups.parse_threads({speedups.PARSE_THREADS: "many"}) is None


def assert_same_mesh(a: Mesh, b: Mesh) -> None:
    for field in dataclasses.fields(Mesh):
        x, y = getattr(a, field.name), getattr(b, field.name)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y), field.name
        else:
            assert x == y, field.name


def grid_text(n: int, ply: bool) -> bytes:
    """An n x n vertex grid of 2 (n - 1)^2 triangles as OBJ or ASCII PLY text."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    v = np.stack([i.ravel() / n, j.ravel() / n, np.sin(i.ravel() * 0.1) * 0.01], 1)
    k = (i[:-1, :-1] * n + j[:-1, :-1]).ravel()
    f = np.concatenate([np.stack([k, k + n, k + 1], 1), np.stack([k + 1, k + n, k + n + 1], 1)])
    if ply:
        head = (
            f"ply\nformat ascii 1.0\nelement vertex {len(v)}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face {len(f)}\n"
            "property list uchar int vertex_indices\nend_header\n"
        )
        body = "".join(f"{x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in v.tolist())
        body += "".join(f"3 {a} {b} {c}\n" for a, b, c in f.tolist())
        return (head + body).encode()
    body = "".join(f"v {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in v.tolist())
    body += "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f.tolist())
    return body.encode()


@pytest.fixture(scope="module")
def big_files(tmp_path_factory):
    """An OBJ and an ASCII PLY large enough to be read in parts (over 2 MIN_PART)."""
    root = tmp_path_factory.mktemp("big")
    paths = {}
    for suffix in ("obj", "ply"):
        path = root / f"grid.{suffix}"
        path.write_bytes(grid_text(360, suffix == "ply"))
        assert path.stat().st_size > 2 * _parallel.MIN_PART
        paths[suffix] = path
    return paths


@pytest.mark.parametrize("backend", ["numba", "plain"])
@pytest.mark.parametrize("suffix", ["obj", "ply"])
def test_one_parse_thread_reads_the_same_mesh(big_files, suffix, backend, monkeypatch):
    monkeypatch.setattr(_parallel, "cpu_count", lambda: 4)  # parts even on a 1-CPU machine
    path = big_files[suffix]
    with kernels.forced(backend):
        monkeypatch.delenv(speedups.PARSE_THREADS, raising=False)
        assert _parallel.max_threads() == 4
        assert len(_parallel.part_bounds(path.read_bytes())) > 2  # more than one part
        threaded = load_mesh(str(path))
        monkeypatch.setenv(speedups.PARSE_THREADS, "1")
        assert _parallel.max_threads() == 1
        assert len(_parallel.part_bounds(path.read_bytes())) == 2  # one part
        one = load_mesh(str(path))
    assert_same_mesh(threaded, one)


def test_parse_threads_cap_the_parts(monkeypatch):
    monkeypatch.setattr(_parallel, "cpu_count", lambda: 8)
    data = b"v 1 2 3\n" * (8 * _parallel.MIN_PART // 8)
    assert len(_parallel.part_bounds(data)) - 1 == 8
    monkeypatch.setenv(speedups.PARSE_THREADS, "3")
    assert len(_parallel.part_bounds(data)) - 1 == 3


def test_without_rehearsals_nothing_runs_on_the_side(monkeypatch):
    ran = []
    scene = termshade.make_scene("cube")
    assert api.rehearsal(lambda small: ran.append(small), scene) is not None  # on numba
    monkeypatch.setenv(speedups.REHEARSAL, "0")
    assert api.rehearsal(lambda small: ran.append("again"), scene) is None
    assert threads.alongside(lambda: ran.append("side"), lambda: 42) == 42
    assert "again" not in ran and "side" not in ran


def run_cli(args: list[str], **env: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "termshade", *args],
        capture_output=True,
        env={**os.environ, "TERMSHADE_KERNELS": "numba", **env},
        timeout=300,
    )


def test_a_render_without_rehearsals_writes_the_same_bytes(tmp_path):
    model = tmp_path / "m.ply"
    model.write_bytes(grid_text(12, ply=True))
    args = ["render", str(model), "--cols", "40", "--rows", "12", "--color", "always"]
    with_rehearsal = run_cli(args)
    without = run_cli(args, TERMSHADE_REHEARSAL="0")
    assert with_rehearsal.returncode == 0 and without.returncode == 0, without.stderr
    assert with_rehearsal.stdout and with_rehearsal.stdout == without.stdout


# --- special-case fast paths ------------------------------------------------------------


def binary_ply(mesh: Mesh, order: str) -> bytes:
    fmt = {"<": "binary_little_endian", ">": "binary_big_endian"}[order]
    head = (
        f"ply\nformat {fmt} 1.0\nelement vertex {len(mesh.vertices)}\n"
        "property float x\nproperty float y\nproperty float z\n"
        f"element face {len(mesh.faces)}\nproperty list uchar int vertex_indices\n"
        "end_header\n"
    ).encode()
    verts = mesh.vertices.astype(order + "f4").tobytes()
    rec = np.zeros(len(mesh.faces), [("n", "u1"), ("v", order + "i4", (3,))])
    rec["n"], rec["v"] = 3, mesh.faces
    return head + verts + rec.tobytes()


@pytest.mark.parametrize("backend", ["numba", "plain"])
@pytest.mark.parametrize("order", ["<", ">"])
def test_binary_ply_without_the_record_shortcut_reads_the_same_mesh(
    tmp_path, order, backend, monkeypatch
):
    path = tmp_path / "t.ply"
    path.write_bytes(binary_ply(termshade.make_scene("teapot").mesh, order))
    with kernels.forced(backend):
        fast = load_mesh(str(path))
        monkeypatch.setenv(speedups.FAST_PATHS, "0")
        slow = load_mesh(str(path))
    assert len(fast.faces) > 1000
    assert_same_mesh(fast, slow)


@pytest.mark.parametrize("backend", ["numba", "plain"])
def test_all_triangles_through_the_triangulation_give_the_same_faces(backend, monkeypatch):
    mesh = termshade.make_scene("teapot").mesh
    n = len(mesh.faces)
    face_start = np.arange(0, 3 * n + 1, 3, dtype=np.int64)
    cv = mesh.faces.reshape(-1).copy()
    with kernels.forced(backend):
        fast = split_polygons(mesh.vertices, face_start, cv, cv)
        monkeypatch.setenv(speedups.FAST_PATHS, "0")
        slow = split_polygons(mesh.vertices, face_start, cv, cv)
    assert np.shares_memory(fast[0], cv) and not np.shares_memory(slow[0], cv)
    for a, b in zip(fast, slow, strict=True):
        assert a.dtype == b.dtype and np.array_equal(a, b)


@pytest.mark.parametrize(
    "build", [geometry.build_render_mesh, plain_geometry.build_render_mesh], ids=["numba", "plain"]
)
@pytest.mark.parametrize(
    "model, crease", [("teapot", 180.0), ("cube", 180.0), ("prism", 30.0), ("torus", 30.0)]
)
def test_lone_triangles_through_the_polygon_loop_give_the_same_mesh(
    build, model, crease, monkeypatch
):
    mesh = termshade.make_scene(model).mesh
    fast = build(mesh, crease)
    monkeypatch.setenv(speedups.FAST_PATHS, "0")
    slow = build(mesh, crease)
    for field in dataclasses.fields(fast):
        a, b = getattr(fast, field.name), getattr(slow, field.name)
        if isinstance(a, np.ndarray):
            # bitwise, -0.0 and NaN payloads included
            assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), field.name
        else:
            assert a == b, field.name
