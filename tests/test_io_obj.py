"""The OBJ reader: statements, face forms, polygons, materials, real models.

The real models are the package's own (``src/termshade/data``: teapot, Tux),
always there; the developer models of ``../shared/models`` beside the clone,
where present, add more coverage and are skipped without it.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from termshade.errors import MeshError
from termshade.io.obj import read_obj

DATA = Path(__file__).parent / "data" / "io"
PACKAGE_DATA = Path(__file__).resolve().parents[1] / "src" / "termshade" / "data"
MODELS = Path(__file__).resolve().parents[2] / "shared" / "models"  # ../shared beside the clone
SQUARE = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"


def obj(tmp_path: Path, text: str | bytes, name: str = "m.obj") -> Path:
    path = tmp_path / name
    path.write_bytes(text.encode() if isinstance(text, str) else text)
    return path


def area2(points: np.ndarray) -> float:
    """Signed area of a 2-D polygon (shoelace)."""
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def inside(poly: np.ndarray, p: np.ndarray) -> bool:
    """Point strictly inside a 2-D polygon (even-odd ray casting)."""
    hit = False
    for a, b in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        if (a[1] > p[1]) != (b[1] > p[1]):
            x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
            hit ^= p[0] < x
    return hit


# --- statements and face forms ---------------------------------------------


@pytest.mark.parametrize(
    "face",
    [
        "f 1 2 3",
        "f 1/1 2/2 3/3",
        "f 1//1 2//1 3//1",
        "f 1/1/1 2/2/1 3/3/1",
        "f -4 -3 -2",
        "f -4/-3/-1 -3/-2/-1 -2/-1/-1",
    ],
)
def test_face_forms(tmp_path, face):
    text = SQUARE + "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n" + face + "\n"
    mesh = read_obj(obj(tmp_path, text))
    assert mesh.faces.tolist() == [[0, 1, 2]]
    assert mesh.vertices.dtype == np.float64 and mesh.faces.dtype == np.int64
    assert mesh.polygon.tolist() == [0] and mesh.edges.tolist() == [7]
    assert mesh.face_material.tolist() == [-1] and mesh.face_material.dtype == np.int32
    if "//" in face or face.count("/") == 6:
        assert mesh.face_normals.tolist() == [[0, 0, 0]]
        assert mesh.normals.tolist() == [[0, 0, 1]]
    else:
        assert mesh.normals is None and mesh.face_normals is None


def test_negative_indices_are_relative_to_the_line(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nf -4 -3 -1\n"
    mesh = read_obj(obj(tmp_path, text))
    assert mesh.faces.tolist() == [[0, 1, 2], [0, 1, 3]]


def test_positive_index_may_name_a_later_vertex(tmp_path):
    mesh = read_obj(obj(tmp_path, "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n"))
    assert mesh.faces.tolist() == [[0, 1, 2]]


def test_comments_groups_and_unknown_statements(tmp_path):
    text = (
        "# header\no thing\ng a b\ns 1\nv 0 0 0 # trailing\nv 1 0 0 1.0\nv 0 1 0\n"
        "l 1 2\np 1\ncstype bezier\nvp 0.5\nusemap none\nf 1 2 3 # the face\n#f 1 2 3\n"
    )
    mesh = read_obj(obj(tmp_path, text))
    assert mesh.faces.tolist() == [[0, 1, 2]]
    assert mesh.vertices[1].tolist() == [1.0, 0.0, 0.0]


def test_crlf_tabs_spaces_and_continuation(tmp_path):
    text = "v\t0  0   0\r\nv 1 0 0\r\n  v 0 1 0 \r\nv 0 0 1\r\nf 1 2 \\\r\n 3\r\nf 1 \\\n2 4\r\n"
    mesh = read_obj(obj(tmp_path, text))
    assert mesh.faces.tolist() == [[0, 1, 2], [0, 1, 3]]


def test_error_line_counts_continued_lines(tmp_path):
    text = "v 0 0 \\\n 0\nv 1 0 0\nv 0 1 0\nf 1 2 \\\n 3\nf 1 2 7\n"
    with pytest.raises(MeshError) as err:
        read_obj(obj(tmp_path, text))
    assert err.value.line == 7


@pytest.mark.parametrize(
    "text, value",
    [
        ("1", 1.0),
        ("-2.5", -2.5),
        ("+.5", 0.5),
        ("3.", 3.0),
        ("1e3", 1000.0),
        ("-1.25E-2", -0.0125),
        ("0.1", 0.1),
        ("123456789.123456789", 123456789.123456789),
        ("1e-300", 1e-300),
        ("2.2250738585072014e-308", 2.2250738585072014e-308),
        ("1.7976931348623157e308", 1.7976931348623157e308),
        ("0.000000000000000000000000000001234", 1.234e-30),
        ("00012", 12.0),
    ],
)
def test_number_parsing(tmp_path, text, value):
    mesh = read_obj(obj(tmp_path, f"v {text} 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"))
    assert mesh.vertices[0, 0] == pytest.approx(value, rel=4e-16, abs=0)


def test_random_numbers_within_one_ulp(tmp_path):
    rng = np.random.default_rng(1)
    values = rng.standard_normal(3000) * 10.0 ** rng.integers(-12, 12, 3000)
    text = (
        "".join(f"v {float(a)!r} {b:.6f} {c:.9e}\n" for a, b, c in values.reshape(-1, 3))
        + "f 1 2 3\n"
    )
    mesh = read_obj(obj(tmp_path, text))
    expected = np.array([[float(w) for w in line.split()[1:]] for line in text.splitlines()[:-1]])
    ulp = np.spacing(np.abs(expected))
    assert np.all(np.abs(mesh.vertices - expected) <= ulp)


def test_degenerate_faces_are_kept(tmp_path):
    mesh = read_obj(obj(tmp_path, SQUARE + "f 1 1 2\nf 1 2 1 3\nv 2 0 0\nf 1 2 5\n"))
    assert mesh.n_triangles == 4 and mesh.n_polygons == 3


def test_partial_normals_give_none(tmp_path):
    text = SQUARE + "vn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 4\n"
    mesh = read_obj(obj(tmp_path, text))
    assert mesh.normals is None and mesh.face_normals is None


# --- polygons ----------------------------------------------------------------


def test_quad_is_a_fan_with_polygon_edges(tmp_path):
    mesh = read_obj(obj(tmp_path, SQUARE + "f 1 2 3 4\n"))
    assert mesh.faces.tolist() == [[0, 1, 2], [0, 2, 3]]
    assert mesh.polygon.tolist() == [0, 0]
    assert mesh.edges.tolist() == [0b011, 0b110]


def test_convex_ngon_fan(tmp_path):
    angles = np.linspace(0, 2 * np.pi, 7)[:-1]
    text = "".join(f"v {np.cos(a)} {np.sin(a)} 0\n" for a in angles) + "f 1 2 3 4 5 6\nf 1 2 3\n"
    mesh = read_obj(obj(tmp_path, text))
    assert mesh.faces.tolist() == [[0, k, k + 1] for k in range(1, 5)] + [[0, 1, 2]]
    assert mesh.polygon.tolist() == [0, 0, 0, 0, 1]
    assert mesh.edges.tolist() == [3, 2, 2, 6, 7]


NONCONVEX = {
    # L shape starting next to the reflex corner, so a fan from vertex 1 leaves it
    "L": [(1, 2), (0, 2), (0, 0), (2, 0), (2, 1), (1, 1)],
    # arrow pointing right, tail notch at the first vertex
    "arrow": [(1, 1), (0, 0), (2, 1), (2, 0), (4, 1.5), (2, 3), (2, 2), (0, 2)],
    # comb with collinear vertices on its base
    "comb": [(0, 0), (1, 0), (2, 0), (3, 0), (3, 2), (2, 2), (2, 1), (1, 1), (1, 2), (0, 2)],
}


@pytest.mark.parametrize("shape", sorted(NONCONVEX))
@pytest.mark.parametrize("plane", ["xy", "tilted"])
def test_nonconvex_polygon_is_covered_exactly(tmp_path, shape, plane):
    pts = np.array(NONCONVEX[shape], dtype=float)
    p3 = np.column_stack([pts, np.zeros(len(pts))])
    if plane == "tilted":
        c, s = np.cos(0.7), np.sin(0.7)
        p3 = p3 @ np.array([[1, 0, 0], [0, c, s], [0, -s, c]]).T + [3, -1, 2]
    text = "".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in p3.tolist())
    text += "f " + " ".join(str(k + 1) for k in range(len(pts))) + "\n"
    mesh = read_obj(obj(tmp_path, text))
    n = len(pts)
    assert mesh.n_triangles == n - 2 and (mesh.polygon == 0).all()
    tri2 = pts[mesh.faces]
    areas = [area2(t) for t in tri2]
    assert min(areas) > 0  # counter-clockwise kept, none flipped
    assert sum(areas) == pytest.approx(area2(pts))  # together they cover the polygon
    for t in tri2:  # ... and none reaches outside it
        assert inside(pts, t.mean(axis=0))
    # the polygon edges are exactly the file's edges
    found = set()
    for f, bits in zip(mesh.faces, mesh.edges, strict=True):
        for i in range(3):
            if bits >> i & 1:
                found.add((int(f[i]), int(f[(i + 1) % 3])))
    assert found == {(k, (k + 1) % n) for k in range(n)}
    # and a fan from the first vertex would have drawn outside
    fan = [np.array([pts[0], pts[k], pts[k + 1]]) for k in range(1, n - 1)]
    assert any(area2(t) <= 0 or not inside(pts, t.mean(axis=0)) for t in fan)


def test_nonconvex_keeps_normals_per_corner(tmp_path):
    pts = NONCONVEX["L"]
    text = "".join(f"v {x} {y} 0\nvn 0 0 {k + 1}\n" for k, (x, y) in enumerate(pts))
    text += "f " + " ".join(f"{k + 1}//{k + 1}" for k in range(len(pts))) + "\n"
    mesh = read_obj(obj(tmp_path, text))
    assert (mesh.face_normals == mesh.faces).all()


def test_clockwise_polygon_stays_clockwise(tmp_path):
    pts = NONCONVEX["L"][::-1]
    text = "".join(f"v {x} {y} 0\n" for x, y in pts)
    text += "f " + " ".join(str(k + 1) for k in range(len(pts))) + "\n"
    mesh = read_obj(obj(tmp_path, text))
    areas = [area2(np.array(pts, float)[f]) for f in mesh.faces]
    assert max(areas) < 0 and sum(areas) == pytest.approx(area2(np.array(pts, float)))


def test_polygon_with_collinear_and_repeated_corners(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nf 1 2 3 4 5 1\nf 1 2 3\n"
    mesh = read_obj(obj(tmp_path, text))
    assert mesh.n_triangles == 4 + 1


# --- materials ---------------------------------------------------------------


def test_mtl_materials_and_face_material():
    mesh = read_obj(DATA / "materials.obj")
    red, blue = mesh.materials
    assert red.name == "red" and red.color == (1.0, 0.0, 0.0)
    assert red.specular_coefficient == pytest.approx(0.4) and red.exponent == 50.0 and red.k == 1.0
    assert blue.name == "shiny blue" and blue.color == (0.0, 0.0, 1.0)
    assert blue.specular_coefficient == pytest.approx(0.9) and blue.exponent == 200.0
    assert mesh.face_material.tolist() == [-1, 0, 1, 1, -1]
    assert mesh.polygon.tolist() == [0, 1, 2, 2, 3]
    assert len(mesh.warnings) == 1
    assert mesh.warnings[0].endswith("materials.obj:12: unknown material 'nosuch'")


def test_missing_mtl_is_a_warning(tmp_path):
    path = obj(tmp_path, "mtllib nothere.mtl\n" + SQUARE + "usemtl red\nf 1 2 3\n")
    mesh = read_obj(path)
    assert mesh.face_material.tolist() == [-1]
    assert mesh.warnings == (
        f"{path}:1: no such material file 'nothere.mtl'",
        f"{path}:6: unknown material 'red'",
    )


def test_unknown_materials_are_one_warning(tmp_path):
    body = SQUARE + "usemtl red\nf 1 2 3\nusemtl blue\nf 1 3 4\nusemtl red\nf 2 3 4\n"
    path = obj(tmp_path, "mtllib nothere.mtl\n" + body)
    assert read_obj(path).warnings == (
        f"{path}:1: no such material file 'nothere.mtl'",
        f"{path}:6: unknown materials 'red', 'blue'",
    )


def test_mtllib_several_files_and_spaces(tmp_path):
    (tmp_path / "a b.mtl").write_text("newmtl one\nKd 0.5 0.5 0.5\n")
    (tmp_path / "c.mtl").write_text("newmtl two\nKd 0.25\n")
    mesh = read_obj(
        obj(
            tmp_path,
            "mtllib a b.mtl c.mtl\n" + SQUARE + "usemtl two\nf 1 2 3\nusemtl one\nf 1 3 4\n",
        )
    )
    assert [m.name for m in mesh.materials] == ["one", "two"]
    assert mesh.materials[1].color == (0.25, 0.25, 0.25)
    assert mesh.face_material.tolist() == [1, 0] and mesh.warnings == ()


# --- real models: the package's, and ../shared's where present ---------------


def shared(name: str) -> Path:
    path = MODELS / name
    if not path.exists():
        pytest.skip(f"{path} not available")
    return path


def test_tux_with_quads_texture_coordinates_and_normals():
    mesh = read_obj(shared("linux-mascot-tux.obj"))
    assert mesh.n_triangles == 41184 and mesh.n_polygons == 20592
    assert len(mesh.vertices) == 20594 and mesh.normals.shape == (20594, 3)
    assert [m.name for m in mesh.materials] == ["black", "orange", "white"]
    assert mesh.materials[1].color == pytest.approx((0.8, 0.205095, 0.005634))
    assert mesh.materials[1].specular_coefficient == 0.5 and mesh.materials[1].exponent == 225.0
    assert set(np.unique(mesh.face_material)) == {0, 1, 2} and mesh.warnings == ()


def test_suzanne():
    mesh = read_obj(shared("suzanne.obj"))
    assert mesh.n_triangles == 968 and mesh.n_polygons == 500
    assert mesh.normals.shape == (507, 3) and mesh.face_normals.shape == (968, 3)
    wire_edges = sum(bin(int(b)).count("1") for b in mesh.edges)
    assert wire_edges == 468 * 4 + 32 * 3


@pytest.mark.parametrize(
    "where, name, nv, nf",
    [
        ("package", "teapot.obj", 3644, 6320),
        ("package", "tux.obj", 4001, 7998),
        ("shared", "stanford-bunny.obj", 35947, 69451),
    ],
)
def test_triangle_files_match_a_plain_parse(where, name, nv, nf):
    path = PACKAGE_DATA / name if where == "package" else shared(name)
    mesh = read_obj(path)
    assert mesh.vertices.shape == (nv, 3) and mesh.n_triangles == nf
    lines = path.read_text().splitlines()
    v = np.array([[float(w) for w in ln.split()[1:4]] for ln in lines if ln.startswith("v ")])
    corners = [ln.split()[1:4] for ln in lines if ln.startswith("f ")]
    f = np.array([[int(w.split("/")[0]) - 1 for w in c] for c in corners])
    assert np.array_equal(mesh.vertices, v) and np.array_equal(mesh.faces, f)
    assert (mesh.edges == 7).all() and np.array_equal(mesh.polygon, np.arange(nf))
    vn = [[float(w) for w in ln.split()[1:4]] for ln in lines if ln.startswith("vn ")]
    if not vn:  # tux and the bunny
        assert mesh.normals is None
        return
    fn = np.array([[int(w.split("/")[2]) - 1 for w in c] for c in corners])  # the teapot
    assert np.array_equal(mesh.normals, vn) and np.array_equal(mesh.face_normals, fn)


def test_line_continuation_in_a_crlf_file(tmp_path):
    path = tmp_path / "c.obj"
    path.write_bytes(b"v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 \\\r\n3\r\n")
    np.testing.assert_array_equal(read_obj(path).faces, [[0, 1, 2]])


# --- a file read in parts, on several threads ----------------------------------


def _in_parts(monkeypatch: pytest.MonkeyPatch, parts: int) -> None:
    from termshade.io import _parallel

    monkeypatch.setattr(_parallel, "MIN_PART", 1)
    monkeypatch.setattr(_parallel, "cpu_count", lambda: parts)


PARTED = (
    "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
    "usemtl red\nf 1//1 2//1 3//1\n# a comment \\\n continued\n"
    "v 2 0 0\nf -1//-1 -4//1 -3//1 -2//1\nusemtl blue\nvt 0 0\n"
    "f 5/1/1 2/1/1 3/1/1\nv 3 3 3\nf -1//1 1//1 2//1\n"
)


@pytest.mark.parametrize("parts", [2, 3, 5, 40])
def test_a_file_read_in_parts_gives_the_same_mesh(tmp_path, monkeypatch, parts):
    (tmp_path / "m.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n")
    path = obj(tmp_path, PARTED)
    whole = read_obj(path)
    _in_parts(monkeypatch, parts)
    from termshade.io._parallel import MAX_PARTS, part_bounds

    assert len(part_bounds(path.read_bytes())) - 1 == min(parts, MAX_PARTS)
    split = read_obj(path)
    for field in (
        "vertices",
        "faces",
        "polygon",
        "edges",
        "normals",
        "face_normals",
        "face_material",
    ):
        assert np.array_equal(getattr(whole, field), getattr(split, field)), field
    assert split.materials == whole.materials
    # negative indices count back within the whole file, not within a part
    assert split.faces.tolist()[-1] == [5, 0, 1]
    assert [m.name for m in split.materials] == ["red", "blue"]


def test_a_file_read_in_parts_reports_its_first_error(tmp_path, monkeypatch):
    lines = [f"v {k} 0 0" for k in range(50)] + ["f 1 2 x"] + ["f 1 2 3"] * 30 + ["f 1 2 99"]
    path = obj(tmp_path, "\n".join(lines) + "\n")
    _in_parts(monkeypatch, 4)
    with pytest.raises(MeshError) as info:
        read_obj(path)
    assert str(info.value) == f"{path}:51: f: bad vertex reference 'x'"
    lines[50] = "f 1 2 3"  # now only the last part has an error
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(MeshError) as info:
        read_obj(path)
    assert str(info.value) == f"{path}:82: f: vertex index 99 out of range (50 vertices)"


def test_a_binary_byte_in_any_part_is_found(tmp_path, monkeypatch):
    path = obj(tmp_path, SQUARE * 20 + "f 1 2 3\n" + "v 0 0 \0\n" + "f 1 2 3\n" * 20)
    _in_parts(monkeypatch, 3)
    with pytest.raises(MeshError, match=r":82: not a text file"):
        read_obj(path)


# ------------------------------------------------------------------ files from the real world

REAL = Path(__file__).parent / "data"
BACKENDS = ["plain", "numba"]


def _read(path: Path, backend: str):
    from termshade import kernels

    with kernels.forced(backend):
        return read_obj(path)


@pytest.mark.parametrize("backend", BACKENDS)
def test_windows_cp1252_file_with_latin1_names(backend):
    """cp1252 and CRLF, accents in comments, groups and objects; mtllib and usemtl names
    in Latin-1 bytes matching an MTL file whose names are cp1252 and UTF-8 bytes."""
    data = (REAL / "windows_cp1252.obj").read_bytes()
    assert b"\r\n" in data and "Côté_façade".encode("cp1252") in data
    mesh = _read(REAL / "windows_cp1252.obj", backend)
    assert mesh.warnings == ()
    assert [m.name for m in mesh.materials] == ["rouge_foncé", "vert_forêt"]
    assert [m.color for m in mesh.materials] == [(0.8, 0.1, 0.1), (0.1, 0.6, 0.2)]
    np.testing.assert_array_equal(mesh.face_material, [0, 1])
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3]])


@pytest.mark.parametrize("backend", BACKENDS)
def test_mtllib_named_by_its_raw_latin1_bytes(tmp_path, backend):
    """A material file unpacked with its Latin-1 name as is (not converted to UTF-8)."""
    raw = "matières.mtl".encode("latin-1")
    (tmp_path / os.fsdecode(raw)).write_bytes("newmtl bleu\nKd 0 0 1\n".encode("latin-1"))
    path = obj(tmp_path, b"mtllib " + raw + b"\r\n" + SQUARE.encode() + b"usemtl bleu\nf 1 2 3\n")
    mesh = _read(path, backend)
    assert mesh.warnings == () and mesh.materials[0].color == (0.0, 0.0, 1.0)
    (tmp_path / os.fsdecode(raw)).unlink()
    mesh = _read(path, backend)
    assert mesh.warnings == (
        f"{path}:1: no such material file 'matières.mtl'",
        f"{path}:6: unknown material 'bleu'",
    )


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(
    "name", ["obj_latin1_comment.obj", "bom_utf8.obj", "mac_cr.obj", "odd_spacing.obj"]
)
def test_real_world_forms_read_as_the_plain_file(backend, name):
    """Each file has the mesh of the same statements written plainly (LF, single spaces)."""
    mesh = _read(REAL / name, backend)
    plain = {
        "obj_latin1_comment.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "bom_utf8.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "mac_cr.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\n",
        "odd_spacing.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 2 4\n",
    }[name]
    from termshade.io.obj import parse_obj

    expected = parse_obj(plain.encode(), Path("plain.obj"))
    np.testing.assert_array_equal(mesh.vertices, expected.vertices)
    np.testing.assert_array_equal(mesh.faces, expected.faces)
    assert mesh.warnings == ()


@pytest.mark.parametrize("backend", BACKENDS)
def test_errors_count_cr_alone_and_crlf_lines(tmp_path, backend):
    path = obj(tmp_path, b"\xef\xbb\xbfv 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 9\r")
    with pytest.raises(MeshError) as err:
        _read(path, backend)
    assert str(err.value) == f"{path}:4: f: vertex index 9 out of range (3 vertices)"
    path = obj(tmp_path, "# é\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 x\r\n".encode("cp1252"))
    with pytest.raises(MeshError) as err:
        _read(path, backend)
    assert str(err.value) == f"{path}:4: v: expected a number, got 'x'"


@pytest.mark.parametrize("backend", BACKENDS)
def test_very_long_lines(tmp_path, backend):
    """A 1 MB comment, a 40 000-corner polygon, a 100 000-digit number; quotes stay short."""
    n = 40_000
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False)
    verts = "".join(f"v {np.cos(a):.9f} {np.sin(a):.9f} 0\n" for a in angle)
    text = (
        "# "
        + "é" * 500_000
        + "\n"
        + verts
        + "v 0."
        + "1" * 100_000
        + " 0 0\n"
        + "f "
        + " ".join(str(k) for k in range(1, n + 1))
        + "\n"
    )
    mesh = _read(obj(tmp_path, text), backend)
    assert mesh.n_triangles == n - 2 and len(mesh.vertices) == n + 1
    assert mesh.vertices[-1, 0] == 0.1111111111111111
    path = obj(tmp_path, SQUARE + "f 1 2 3 " + "x" * 1_000_000 + "\n")
    with pytest.raises(MeshError) as err:
        _read(path, backend)
    assert len(str(err.value)) < len(str(path)) + 80
    assert str(err.value).startswith(f"{path}:5: f: bad vertex reference 'xxx")


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(
    "data, line",
    [
        (b"v 0 0 0\n\x00\x01\x02", 2),
        (SQUARE.encode() + b"\x1b\x01\x02\x03\x04\x05\x06\x07\x08" * 3, 5),  # control bytes, no NUL
    ],
)
def test_binary_is_not_a_text_file(tmp_path, backend, data, line):
    path = obj(tmp_path, data)
    with pytest.raises(MeshError) as err:
        _read(path, backend)
    assert str(err.value) == f"{path}:{line}: not a text file"


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("ending", ["\r", "\r\n", "\n"])
def test_mtl_with_bom_line_ends_long_comments_and_comments_after_values(tmp_path, backend, ending):
    mtl = (
        "\ufeff# " + "ü" * 200_000 + "\nnewmtl Côté\n\tKd  0.5\t0.25 1 # bleu\nNs 8#x\n"
        "newmtl façade\nKd 1 1 1"
    ).replace("\n", ending)
    (tmp_path / "m.mtl").write_bytes(mtl.encode("utf-8")[:3] + mtl[1:].encode("cp1252"))
    path = obj(
        tmp_path, "mtllib m.mtl\n" + SQUARE + "usemtl Côté\nf 1 2 3\nusemtl façade\nf 1 3 4\n"
    )
    mesh = _read(path, backend)
    assert mesh.warnings == ()
    assert [(m.name, m.color) for m in mesh.materials] == [
        ("Côté", (0.5, 0.25, 1.0)),
        ("façade", (1.0, 1.0, 1.0)),
    ]
    assert mesh.materials[0].exponent == 8.0
    np.testing.assert_array_equal(mesh.face_material, [0, 1])
    (tmp_path / "m.mtl").write_bytes(mtl.replace("Ns 8", "Ns x").encode("utf-8"))
    with pytest.raises(MeshError) as err:
        _read(path, backend)
    assert str(err.value) == f"{tmp_path / 'm.mtl'}:4: Ns: expected a number, got 'x'"
