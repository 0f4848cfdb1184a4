"""Built-in models and load_mesh's choice between a built-in name and a path."""

from __future__ import annotations

import numpy as np
import pytest

from termshade.errors import MeshError
from termshade.io import BUILTIN_NAMES, builtin_mesh, load_mesh
from termshade.io.builtin import TORUS_TILT

CLOSED = ["cube", "prism", "sphere", "torus"]


def cross(mesh):
    v = mesh.vertices[mesh.faces]
    return np.cross(
        v[:, 2] - v[:, 1], v[:, 0] - v[:, 1]
    )  # docs/spec/shading.md §4: (P3 - P2) x (P1 - P2)


def signed_volume(mesh) -> float:
    v = mesh.vertices[mesh.faces]
    return float(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6.0)


def check_arrays(mesh):
    f = mesh.n_triangles
    assert mesh.vertices.dtype == np.float64 and mesh.vertices.shape[1] == 3
    assert mesh.faces.dtype == np.int64 and mesh.faces.shape == (f, 3)
    assert mesh.polygon.dtype == np.int64 and (np.diff(mesh.polygon) >= 0).all()
    assert mesh.edges.dtype == np.uint8 and mesh.face_material.dtype == np.int32
    assert mesh.faces.max() < len(mesh.vertices)
    assert ((mesh.face_material >= -1) & (mesh.face_material < len(mesh.materials))).all()
    if mesh.normals is not None:
        assert mesh.face_normals.shape == (f, 3) and mesh.face_normals.max() < len(mesh.normals)


@pytest.mark.parametrize("name", BUILTIN_NAMES)
def test_arrays(name):
    mesh = builtin_mesh(name)
    check_arrays(mesh)
    assert mesh.name == name
    assert (mesh.face_material >= 0).all() if name == "tux" else (mesh.face_material == -1).all()


@pytest.mark.parametrize("name", CLOSED)
def test_closed_models_are_counter_clockwise_from_outside(name):
    mesh = builtin_mesh(name)
    assert signed_volume(mesh) > 0
    n = cross(mesh)
    assert (np.linalg.norm(n, axis=1) > 1e-9).all()  # no degenerate triangles
    centroid = mesh.vertices[mesh.faces].mean(axis=1)
    if name == "torus":  # away from the tube's centre line (its axis tilted about x)
        tilt = np.radians(TORUS_TILT)
        axis = np.array([0.0, np.cos(tilt), np.sin(tilt)])
        ring = centroid - np.outer(centroid @ axis, axis)
        ring /= np.linalg.norm(ring, axis=1, keepdims=True)
        centroid = centroid - ring
    assert (np.einsum("ij,ij->i", n, centroid) > 0).all()


@pytest.mark.parametrize("name", CLOSED)
def test_analytic_normals_agree_with_faces(name):
    mesh = builtin_mesh(name)
    n = cross(mesh)
    corner = mesh.normals[mesh.face_normals]  # (F, 3, 3)
    assert (np.einsum("ij,ikj->ik", n, corner) > 0).all()
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)


@pytest.mark.parametrize("name", CLOSED + ["tux"])
def test_closed_models_are_watertight(name):
    mesh = builtin_mesh(name)
    directed = mesh.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    pairs = {tuple(e) for e in directed.tolist()}
    assert len(pairs) == len(directed)  # each directed edge once
    assert all((b, a) in pairs for a, b in pairs)  # ... and its twin once


def wire_edges(mesh) -> set[frozenset]:
    out = set()
    for f, bits in zip(mesh.faces.tolist(), mesh.edges.tolist(), strict=True):
        for i in range(3):
            if bits >> i & 1:
                out.add(frozenset((f[i], f[(i + 1) % 3])))
    return out


def test_cube():
    mesh = builtin_mesh("cube")
    assert mesh.vertices.shape == (8, 3) and mesh.n_triangles == 12 and mesh.n_polygons == 6
    assert len(wire_edges(mesh)) == 12
    assert mesh.normals.shape == (6, 3)
    assert signed_volume(mesh) == pytest.approx(8.0)
    n = cross(mesh)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    assert np.allclose(n, mesh.normals[mesh.face_normals[:, 0]])


@pytest.mark.parametrize("sides", [3, 4, 12, 40])
def test_prism(sides):
    mesh = builtin_mesh("prism", sides=sides)
    assert mesh.vertices.shape == (2 * sides, 3)
    assert mesh.n_polygons == sides + 2 and mesh.n_triangles == 2 * sides + 2 * (sides - 2)
    assert len(wire_edges(mesh)) == 3 * sides
    assert np.allclose(np.hypot(mesh.vertices[:, 0], mesh.vertices[:, 2]), 1.0)
    assert mesh.vertices[:, 1].min() == -1.0 and mesh.vertices[:, 1].max() == 1.0
    side = mesh.polygon < sides
    radial = mesh.normals[mesh.face_normals[side]]
    assert np.allclose(radial[..., 1], 0.0)  # radial normals on the sides
    ends = mesh.normals[mesh.face_normals[~side]]
    assert np.allclose(np.abs(ends[..., 1]), 1.0)  # axial on the caps


def test_sphere_and_torus_normals():
    s = builtin_mesh("sphere", segments=8, rings=4)
    assert s.n_polygons == 8 * 4 and s.n_triangles == 8 * 2 + 8 * 2 * 2
    assert np.allclose(s.normals, s.vertices)
    t = builtin_mesh("torus")
    assert t.n_polygons == 32 * 16 and t.n_triangles == 1024
    volume = 2 * np.pi**2 * 1.0 * 0.4**2
    assert signed_volume(t) == pytest.approx(volume, rel=0.05)


def test_teapot_from_package_data():
    mesh = builtin_mesh("teapot")
    assert mesh.vertices.shape == (3644, 3) and mesh.n_triangles == 6320
    assert mesh.normals is not None and mesh.normals.shape == (3241, 3)


def test_teapot_corners_at_one_position_share_a_normal():
    """The patches repeat their shared edges' vertices; the normals are per position
    (no seam), each the normalised sum of the cross products of the faces there."""
    mesh = builtin_mesh("teapot")
    v, f, n, fn = mesh.vertices, mesh.faces, mesh.normals, mesh.face_normals
    assert n is not None and fn is not None
    _, position = np.unique(v, axis=0, return_inverse=True)
    position = position.reshape(-1)[f].reshape(-1)
    normal = fn.reshape(-1)
    assert len(np.unique(position)) == 3241
    # one normal per position, and the seams' repeated vertices have the same one
    assert len(np.unique(np.stack([position, normal]), axis=1)[0]) == 3241
    count = np.unique(v, axis=0, return_counts=True)[1]
    repeated = np.flatnonzero(count > 1)  # positions written by two or more patches
    assert len(repeated) == 393 and (count - 1).sum() == 3644 - 3241
    # a seam vertex, by hand: the faces at its position, their cross products summed
    corner = int(np.flatnonzero(np.isin(position, repeated))[0])
    here = position == position[corner]
    faces = np.unique(np.flatnonzero(here) // 3)
    p1, p2, p3 = (v[f[faces, k]] for k in range(3))
    total = np.cross(p2 - p1, p3 - p1).sum(axis=0)
    assert n[normal[corner]] == pytest.approx(total / np.linalg.norm(total), abs=1e-6)


def test_tux_from_package_data_with_its_materials():
    mesh = builtin_mesh("tux")
    assert mesh.vertices.shape == (4001, 3) and mesh.n_triangles == 7998 and mesh.normals is None
    assert mesh.warnings == ()  # tux.mtl was found beside tux.obj
    assert [m.name for m in mesh.materials] == ["black", "orange", "white"]
    assert mesh.materials[1].color == pytest.approx((0.8, 0.205095, 0.005634))
    assert mesh.materials[1].exponent == 225.0 and mesh.materials[1].specular_coefficient == 0.5
    assert np.bincount(mesh.face_material).tolist() == [4482, 2852, 664]
    assert signed_volume(mesh) > 0  # counter-clockwise from outside
    assert (np.linalg.norm(cross(mesh), axis=1) > 0).all()


def test_triangle_is_the_worked_example():
    mesh = builtin_mesh("triangle")
    assert mesh.vertices.tolist() == [[0, 1, 1], [-1, -1, -1], [1, -1, -1]]
    assert mesh.faces.tolist() == [[0, 1, 2]] and mesh.normals is None
    assert cross(mesh).tolist() == [[0, -4, 4]]


@pytest.mark.parametrize(
    "name, params, message",
    [
        ("prism", {"sides": 2}, "prism: sides must be at least 3, got 2"),
        ("prism", {"sides": 3.5}, "prism: sides must be an integer, got 3.5"),
        ("sphere", {"rings": 1}, "sphere: rings must be at least 2, got 1"),
        ("torus", {"minor": 2.0}, "torus: minor must be less than major"),
        ("torus", {"major": -1.0}, "torus: major must be a positive number, got -1.0"),
        ("cube", {"sides": 4}, "cube: unknown parameter 'sides' (known: none)"),
        (
            "dodecahedron",
            {},
            "unknown built-in model 'dodecahedron' "
            "(known: cube, prism, sphere, torus, teapot, tux, triangle)",
        ),
    ],
)
def test_bad_parameters(name, params, message):
    with pytest.raises(MeshError) as err:
        builtin_mesh(name, **params)
    assert str(err.value) == message


def test_builtin_name_wins_over_a_file_without_extension(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "cube").write_text("not a mesh")
    assert load_mesh("cube").name == "cube"
    with pytest.raises(MeshError, match="unknown mesh format"):
        load_mesh("./cube")
    (tmp_path / "cube.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert load_mesh("cube.obj").n_triangles == 1
    assert load_mesh(tmp_path / "cube.obj").n_triangles == 1


def test_parameters_for_a_file_are_an_error(tmp_path):
    with pytest.raises(MeshError, match="apply only to built-in models"):
        load_mesh(str(tmp_path / "x.obj"), sides=5)
    assert load_mesh("prism", sides=5).n_polygons == 7
