"""termshade's PLY reader: ASCII and both binary byte orders, polygons, normals, skipping."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from termshade.errors import MeshError
from termshade.io import read_mesh
from termshade.io.ply import read_ply

HEAD = "ply\nformat {fmt} 1.0\nelement vertex {nv}\n{vprops}element face {nf}\n{fprops}end_header\n"


def write(tmp_path: Path, name: str, data: bytes | str) -> Path:
    path = tmp_path / name
    path.write_bytes(data.encode() if isinstance(data, str) else data)
    return path


@pytest.mark.parametrize("encoding", ["ascii", "binary"])
def test_same_mesh_as_trimesh_writes_it(tmp_path, encoding):
    import trimesh

    ico = trimesh.creation.icosphere(subdivisions=2)
    path = write(tmp_path, "ico.ply", trimesh.exchange.ply.export_ply(ico, encoding=encoding))
    mesh = read_mesh(path)
    np.testing.assert_allclose(mesh.vertices, ico.vertices, atol=1e-6)  # float32 in the file
    np.testing.assert_array_equal(mesh.faces, ico.faces)
    assert mesh.faces.dtype == np.int64 and mesh.vertices.dtype == np.float64
    np.testing.assert_array_equal(mesh.polygon, np.arange(len(ico.faces)))
    assert (mesh.edges == 7).all() and (mesh.face_material == -1).all()


def _binary(order: str) -> bytes:
    head = HEAD.format(
        fmt=f"binary_{order}_endian",
        nv=4,
        vprops="property double x\nproperty float y\nproperty short z\n"
        "property uchar red\nproperty list uchar int junk\n",
        nf=1,
        fprops="property uchar flags\nproperty list ushort uint vertex_index\n",
    )
    e = "<" if order == "little" else ">"
    body = b""
    for x, y, z in [(0.0, 0.0, 0), (1.5, 0.0, 0), (1.5, 2.0, 3), (0.0, 2.0, -3)]:
        body += struct.pack(e + "dfhBBii", x, y, z, 200, 2, 7, -7)
    body += struct.pack(e + "BH4I", 9, 4, 0, 1, 2, 3)
    return head.encode() + body


@pytest.mark.parametrize("order", ["little", "big"])
def test_binary_types_byte_orders_and_dropped_properties(tmp_path, order):
    mesh = read_ply(write(tmp_path, f"{order}.ply", _binary(order)))
    assert mesh.vertices.tolist() == [[0, 0, 0], [1.5, 0, 0], [1.5, 2, 3], [0, 2, -3]]
    assert mesh.faces.tolist() == [[0, 1, 2], [0, 2, 3]]  # the quad, split as in OBJ
    assert mesh.polygon.tolist() == [0, 0] and mesh.edges.tolist() == [3, 6]
    assert mesh.normals is None


def test_ascii_polygons_normals_other_elements_and_token_stream(tmp_path):
    head = (
        "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info x\r\n"
        "element vertex 6\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
        "property float nx\r\nproperty float ny\r\nproperty float nz\r\n"
        "property uchar confidence\r\n"
        "element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\n"
        "element face 2\r\nproperty list uchar int vertex_indices\r\n"
        "property list uchar float texcoord\r\nend_header\r\n"
    )
    # a non-convex pentagon (ear clipping) and a triangle; values split over lines freely
    body = (
        "0 0 0 0 0 1 9\n4 0 0 0 0 1 9\n4 4 0 0 0 1 9\n2 1 0 0 0 1 9\n0 4 0 0 0 1 9\n"
        "0 0 0\n0 0 1 9\n"
        "0 1\n"
        "5 0 1 2 3 4 0\n3 0 1 5\n2 0.5 0.5\n"
    )
    mesh = read_ply(write(tmp_path, "poly.ply", head + body))
    assert mesh.vertices.shape == (6, 3)
    assert (mesh.vertices[0] == mesh.vertices[5]).all()  # repeated positions not merged
    assert mesh.polygon.tolist() == [0, 0, 0, 1]
    assert mesh.normals.tolist() == [[0, 0, 1]] * 6
    np.testing.assert_array_equal(mesh.face_normals, mesh.faces)
    # the pentagon's triangles cover its area exactly (shoelace: 16 - 6 = 10)
    v = mesh.vertices
    area = sum(abs(np.cross(v[b] - v[a], v[c] - v[a])[2]) / 2 for a, b, c in mesh.faces[:3])
    assert area == pytest.approx(10.0)


def test_normals_only_with_all_three_components(tmp_path):
    head = HEAD.format(
        fmt="ascii",
        nv=3,
        nf=1,
        vprops="property float x\nproperty float y\nproperty float z\n"
        "property float nx\nproperty float ny\n",
        fprops="property list uchar int vertex_indices\n",
    )
    mesh = read_ply(write(tmp_path, "n.ply", head + "0 0 0 1 0\n1 0 0 1 0\n0 1 0 1 0\n3 0 1 2\n"))
    assert mesh.normals is None and mesh.face_normals is None


def test_integer_coordinates_and_scientific_notation(tmp_path):
    head = HEAD.format(
        fmt="ascii",
        nv=3,
        nf=1,
        vprops="property int x\nproperty int y\nproperty double z\n",
        fprops="property list uchar int vertex_indices\n",
    )
    mesh = read_ply(write(tmp_path, "i.ply", head + "0 0 -1e-3\n7 0 2.5E2\n0 -7 0\n3 0 1 2\n"))
    assert mesh.vertices.tolist() == [[0, 0, -0.001], [7, 0, 250], [0, -7, 0]]


@pytest.mark.parametrize("order", ["<", ">"])
def test_binary_records_path_equals_the_kernel(tmp_path, order):
    # equal-length lists are read as numpy records; the kernel must agree value for value
    from termshade.io import _plyparse as K
    from termshade.io import ply

    rng = np.random.default_rng(7)
    nv, nf, m = 40, 30, 5
    fmt = "binary_little_endian" if order == "<" else "binary_big_endian"
    head = HEAD.format(
        fmt=fmt,
        nv=nv,
        nf=nf,
        vprops="property double x\nproperty float y\nproperty int z\n"
        "property float nx\nproperty float ny\nproperty float nz\n",
        fprops="property list uchar int vertex_indices\nproperty uchar c\n",
    )
    body = b"".join(
        struct.pack(order + "dfifff", *r[:2], int(r[2] * 10), *r[3:])
        for r in rng.normal(size=(nv, 6))
    )
    body += b"".join(struct.pack(order + "B5iB", m, *rng.integers(0, nv, m), 1) for _ in range(nf))
    path = write(tmp_path, "r.ply", head.encode() + body)
    data = path.read_bytes()
    header = ply.read_header(data, path)
    counts, starts, table, nv_, nf_, normals = ply._tables(header, path)
    fast = ply._binary_records(data, header, table, starts, nv_)
    err = np.zeros(7, np.int64)
    slow = K.parse_binary(
        np.frombuffer(data, np.uint8),
        header.body,
        counts,
        starts,
        table,
        nv_,
        nf_,
        normals,
        order == ">",
        err,
    )
    assert fast is not None and err[0] == 0
    for a, b in zip(fast, slow, strict=True):
        np.testing.assert_array_equal(a, b)
    assert read_ply(path).n_triangles == 3 * nf


def test_binary_lists_of_different_lengths(tmp_path):
    head = HEAD.format(
        fmt="binary_little_endian",
        nv=5,
        nf=2,
        vprops="property float x\nproperty float y\nproperty float z\n",
        fprops="property list uchar int vertex_indices\n",
    )
    body = b"".join(
        struct.pack("<3f", *v) for v in [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0)]
    )
    body += struct.pack("<B4i", 4, 0, 1, 2, 3) + struct.pack("<B3i", 3, 1, 4, 2)
    mesh = read_ply(write(tmp_path, "mixed.ply", head.encode() + body))
    assert mesh.faces.tolist() == [[0, 1, 2], [0, 2, 3], [1, 4, 2]]
    assert mesh.polygon.tolist() == [0, 0, 1]


def test_two_list_properties_in_binary_faces(tmp_path):
    # MeshLab writes texture coordinates as a second list of each face
    head = HEAD.format(
        fmt="binary_little_endian",
        nv=3,
        nf=1,
        vprops="property float x\nproperty float y\nproperty float z\n",
        fprops="property list uchar int vertex_indices\nproperty list uchar float texcoord\n",
    )
    body = b"".join(struct.pack("<3f", *v) for v in [(0, 0, 0), (1, 0, 0), (0, 1, 0)])
    body += struct.pack("<B3iB6f", 3, 0, 1, 2, 6, 0, 0, 1, 0, 0, 1)
    assert read_ply(write(tmp_path, "uv.ply", head.encode() + body)).faces.tolist() == [[0, 1, 2]]


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian"])
def test_element_without_properties_takes_no_time_whatever_its_count(tmp_path, fmt):
    head = (
        "ply\nformat " + fmt + " 1.0\ncomment une tête, see end_header below\n"
        "element pad 1000000000000000000\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    if fmt == "ascii":
        body = b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
    else:
        body = b"".join(struct.pack("<3f", *v) for v in [(0, 0, 0), (1, 0, 0), (0, 1, 0)])
        body += struct.pack("<B3i", 3, 0, 1, 2)
    mesh = read_ply(write(tmp_path, "pad.ply", head.encode() + body))
    assert mesh.faces.tolist() == [[0, 1, 2]]


@pytest.mark.parametrize("lists", ["equal", "mixed"])
def test_non_finite_normals_are_dropped_with_a_warning(tmp_path, lists):
    vprops = (
        "property float x\nproperty float y\nproperty float z\nproperty float nx\n"
        "property float ny\nproperty float nz\n"
    )
    fprops = "property list uchar int vertex_indices\n"
    rows = [
        (0, 0, 0, 0, 0, 1),
        (1, 0, 0, 0, float("nan"), 1),
        (0, 1, 0, 0, 0, 1),
        (1, 1, 0, 0, 0, 1),
    ]
    faces = [[0, 1, 2], [1, 3, 2]] if lists == "equal" else [[0, 1, 3, 2]]
    head = HEAD.format(
        fmt="binary_little_endian", nv=4, nf=len(faces), vprops=vprops, fprops=fprops
    )
    body = b"".join(struct.pack("<6f", *r) for r in rows)
    body += b"".join(struct.pack(f"<B{len(f)}i", len(f), *f) for f in faces)
    binary = read_ply(write(tmp_path, "b.ply", head.encode() + body))
    text = HEAD.format(fmt="ascii", nv=4, nf=len(faces), vprops=vprops, fprops=fprops)
    text += "".join(" ".join(str(x) for x in r) + "\n" for r in rows)
    text += "".join(" ".join(str(x) for x in [len(f), *f]) + "\n" for f in faces)
    ascii_ = read_ply(write(tmp_path, "a.ply", text))
    for mesh in (binary, ascii_):
        assert mesh.normals is None and mesh.face_normals is None
        assert (
            len(mesh.warnings) == 1
            and "vertex 1 has a normal that is not finite" in mesh.warnings[0]
        )


def _ply_bytes(fmt: str, verts: np.ndarray, polys: list[list[int]], extra: bool) -> bytes:
    """PLY of double vertices and int polygons, with an extra property and element."""
    vprops = "property double x\nproperty double y\nproperty double z\n"
    vprops += "property uchar red\n" if extra else ""
    head = HEAD.format(
        fmt=fmt,
        nv=len(verts),
        nf=len(polys),
        vprops=vprops,
        fprops="property list uchar int vertex_indices\n",
    )
    if extra:
        head = head.replace("end_header\n", "element note 2\nproperty short a\nend_header\n")
    if fmt == "ascii":
        rows = [" ".join(repr(float(c)) for c in v) + (" 7" if extra else "") for v in verts]
        rows += [" ".join(str(x) for x in [len(p), *p]) for p in polys]
        rows += ["1", "-2"] if extra else []
        return (head + "\n".join(rows) + "\n").encode()
    e = "<" if fmt == "binary_little_endian" else ">"
    body = b"".join(
        struct.pack(e + "3d", *v) + (struct.pack("B", 7) if extra else b"") for v in verts
    )
    body += b"".join(struct.pack(f"{e}B{len(p)}i", len(p), *p) for p in polys)
    body += struct.pack(e + "2h", 1, -2) if extra else b""
    return head.encode() + body


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    st.integers(3, 12).flatmap(
        lambda nv: st.tuples(
            st.lists(
                st.tuples(*[st.floats(-1e6, 1e6, allow_nan=False)] * 3), min_size=nv, max_size=nv
            ),
            st.lists(
                st.lists(st.integers(0, nv - 1), min_size=3, max_size=3), min_size=1, max_size=8
            ),
        )
    ),
    st.sampled_from(["ascii", "binary_little_endian", "binary_big_endian"]),
    st.booleans(),
)
def test_round_trip_of_triangles_in_every_format(tmp_path_factory, mesh, fmt, extra):
    verts, tris = np.array(mesh[0], np.float64), mesh[1]
    path = tmp_path_factory.mktemp("rt") / "m.ply"
    path.write_bytes(_ply_bytes(fmt, verts, tris, extra))
    got = read_ply(path)
    if fmt == "ascii":  # decimal text: exact up to 2^53 * 10^+-22, else within one ulp
        np.testing.assert_array_max_ulp(got.vertices, verts, maxulp=1)
    else:
        np.testing.assert_array_equal(got.vertices, verts)
    np.testing.assert_array_equal(got.faces, np.array(tris, np.int64))


def test_byte_order_mark_and_integer_coordinates_in_range(tmp_path):
    head = HEAD.format(
        fmt="ascii",
        nv=3,
        nf=1,
        vprops="property char x\nproperty short y\nproperty uint z\n",
        fprops="property list uchar int vertex_indices\n",
    )
    data = (
        b"\xef\xbb\xbf" + (head + "-128 -32768 4294967295\n127 32767 0\n0 1 0\n3 0 1 2\n").encode()
    )
    mesh = read_ply(write(tmp_path, "bom.ply", data))
    assert mesh.vertices.tolist() == [[-128, -32768, 4294967295], [127, 32767, 0], [0, 1, 0]]


# --- a large ASCII body read as two parts (vertices | faces) on two threads ----------

SPLIT_CASES = {
    "lines": "0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n4 0 1 3 2\n",
    "crlf and blank lines": "0 0 0\r\n1 0 0\r\n\r\n0 1 0\r\n1 1 0\r\n3 0 1 2\r\n3 1 3 2\r\n",
    "items span lines": "0 0\n0 1 0 0\n0 1\n0 1 1 0 3 0 1 2\n3 1 3 2\n",  # the guess fails
    "two items a line": "0 0 0 1 0 0\n0 1 0 1 1 0\n3 0 1 2\n3 1 3 2\n",
    "bad vertex and bad face": "0 0 0\n1 x 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 9\n",
    "bad face only": "0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 9\n",
    "truncated vertices": "0 0 0\n1 0 0\n0 1 0\n",
    "truncated faces": "0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3\n",
    "no final newline": "0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2",
}


@pytest.mark.parametrize("case", SPLIT_CASES)
def test_a_large_ascii_body_in_two_parts_reads_as_one(tmp_path, monkeypatch, case):
    from termshade.io import ply

    head = (
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
        "end_header\n"
    )
    path = tmp_path / "m.ply"
    path.write_bytes((head + SPLIT_CASES[case]).encode())

    def read():
        try:
            m = read_ply(path)
            return [m.vertices.tolist(), m.faces.tolist(), m.polygon.tolist()]
        except MeshError as exc:
            return str(exc)

    whole = read()
    monkeypatch.setattr(ply, "SPLIT_BODY", 0)
    assert read() == whole


# ------------------------------------------------------------------ files from the real world

REAL = Path(__file__).parent / "data"


def _read(path: Path, backend: str):
    from termshade import kernels

    with kernels.forced(backend):
        return read_ply(path)


@pytest.mark.parametrize("backend", ["plain", "numba"])
@pytest.mark.parametrize("name", ["windows_cp1252.ply", "mac_cr.ply"])
def test_bom_crlf_cr_alone_latin1_comments_tabs_no_final_newline(backend, name):
    data = (REAL / name).read_bytes()
    assert "façade".encode("cp1252") in data
    mesh = _read(REAL / name, backend)
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3]])


@pytest.mark.parametrize("backend", ["plain", "numba"])
@pytest.mark.parametrize("ending", [b"\r", b"\r\n", b"\n"])
def test_binary_body_after_a_header_of_any_line_end(tmp_path, backend, ending):
    """The header's line end is its first line's: after 'end_header' CR, a body whose first
    byte is LF (0x0a) is data."""
    head = HEAD.format(
        fmt="binary_little_endian",
        nv=3,
        vprops="property float x\nproperty float y\nproperty float z\n",
        nf=1,
        fprops="property list uchar int vertex_indices\n",
    )
    verts = np.array([[1.0000001, 0, 0], [1, 0, 0], [0, 1, 0]], "<f4")
    verts.view("u1")[0, 0] = 0x0A  # the body starts with a LF byte
    body = verts.tobytes() + b"\x03" + np.array([0, 1, 2], "<i4").tobytes()
    path = write(tmp_path, "b.ply", head.encode().replace(b"\n", ending) + body)
    mesh = _read(path, backend)
    np.testing.assert_array_equal(mesh.vertices, verts.astype(np.float64))
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2]])


@pytest.mark.parametrize("backend", ["plain", "numba"])
def test_ascii_errors_count_cr_alone_lines(tmp_path, backend):
    text = (REAL / "mac_cr.ply").read_bytes().replace(b"1\t1  0", b"1\tx  0")
    path = write(tmp_path, "cr.ply", text)
    with pytest.raises(MeshError) as err:
        _read(path, backend)
    assert str(err.value) == f"{path}:14: ply: vertex: 'x' is not a number"
