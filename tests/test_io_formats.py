"""read_mesh: format dispatch, trimesh formats, and every malformed file in data/bad."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from termshade import kernels
from termshade.errors import MeshError
from termshade.io import load_mesh, read_mesh

BAD = Path(__file__).parent / "data" / "bad"

# file in data/bad -> the message after "path:" in str(err) (":LINE: message" or " message")
EXPECTED = {
    "empty.obj": " no faces",
    "glb_garbage.glb": " glb: 15 bytes are too short for the header and first chunk header (20 bytes)",
    "gltf_bad.gltf": " cannot read gltf: malformed file (UnboundLocalError)",
    "gltf_not_json.gltf": "1: not valid json: expecting value",
    "mtl_bad_kd.obj": "3: Kd: expected 1 or 3 numbers, got 'Kd 1 x'",
    "obj_bad_normal.obj": "4: vn: expected 3 numbers, got 'vn 0 0'",
    "obj_bad_number.obj": "4: v: expected a number, got 'abc'",
    "obj_bad_reference.obj": "4: f: bad vertex reference '2/x'",
    "obj_binary.obj": "5: not a text file",
    "obj_directory.obj": " is a directory",
    "obj_few_numbers.obj": "4: v: expected 3 numbers, got 'v 1 2'",
    "obj_index_range.obj": "4: f: vertex index 9 out of range (3 vertices)",
    "obj_control_bytes.obj": "1: not a text file",
    "mtl_binary.obj": "3: not a text file",
    "off_binary.off": "3: not a text file",
    "ply_binary_header.ply": "4: not a text file",
    "obj_nan.obj": "4: v: coordinate is not finite",
    "obj_negative_range.obj": "4: f: vertex index -4 out of range (3 vertices)",
    "obj_no_faces.obj": " no faces",
    "obj_normal_range.obj": "5: f: normal index 2 out of range (1 normal)",
    "obj_overflow.obj": "4: v: coordinate is not finite",
    "obj_texture_range.obj": "5: f: texture index 2 out of range (1 texture coordinate)",
    "obj_two_vertices.obj": "4: f: expected at least 3 vertices, got 'f 1 2'",
    "obj_zero_index.obj": "4: f: vertex index 0 in '0' (indices start at 1)",
    "off_bad_count.off": "2: off: header claims 8 vertices but the 6 bytes after it hold at most 1",
    "off_nan.off": " coordinate is not finite",
    "ply_ascii_truncated.ply": "13: ply: data ends inside element face, item 1 of 1",
    "ply_bad_count.ply": "13: ply: face: list count 'x' is not a non-negative integer",
    "ply_bad_index.ply": "13: ply: face: vertex index '2.5' is not an integer",
    "ply_bad_number.ply": "11: ply: vertex: 'x' is not a number",
    "ply_big_endian_truncated.ply": " ply: data ends inside element face, item 1 of 1",
    "ply_binary_inf.ply": " ply: element vertex, item 2 of 3: coordinate is not finite",
    "ply_float_count.ply": "8: ply: list count type float is not an integer type",
    "ply_float_indices.ply": "8: ply: vertex_indices must be a list of integers",
    "ply_count_too_large.ply": "3: ply: element vertex: count '99999999999999999999' is too large",
    "ply_int_not_integer.ply": "11: ply: vertex: '1.5' is not an integer (the property is int)",
    "ply_uchar_range.ply": "11: ply: vertex: 300 is out of range for uchar",
    "ply_count_range.ply": "13: ply: face: 256 is out of range for uchar",
    "ply_version.ply": "2: ply: format version '2.0' is not 1.0 (the only one)",
    "ply_duplicate_property.ply": "5: ply: element vertex: property x appears twice",
    "ply_huge_list_int.ply": "13: ply: data ends inside element face, item 1 of 1",
    "ply_huge_list.ply": "13: ply: face: 999999999999 is out of range for uchar",
    "ply_index_range.ply": "13: ply: face: vertex index 7 out of range (3 vertices)",
    "ply_nan.ply": "12: ply: vertex: coordinate 'nan' is not finite",
    "ply_negative_index.ply": " ply: element face, item 1 of 1: vertex index -1 out of range "
    "(3 vertices)",
    "ply_no_end_header.ply": " ply: no end_header line",
    "ply_no_indices.ply": "7: ply: element face has no list property vertex_indices",
    "ply_no_z.ply": "3: ply: element vertex has no property z",
    "ply_truncated.ply": " ply: data ends inside element face, item 9 of 12",
    "ply_two_vertices.ply": "13: ply: face: a face of 2 vertices (at least 3 needed)",
    "ply_unknown_line.ply": "4: ply: unknown header line 'bogus line'",
    "ply_zero_faces.ply": " no faces",
    "stl_garbage.stl": " no faces",
    "stl_nan.stl": " coordinate is not finite",
    "stl_binary_empty.stl": " no faces",  # binary STL, read with numpy: a count of 0
    "stl_binary_nan.stl": " coordinate is not finite",
    # header counts checked against the file's size before anything is allocated
    "ply_huge_vertex_count.ply": "3: ply: element vertex: header claims 1000000000 but the 26 "
    "bytes of data hold at most 4",
    "ply_huge_face_count.ply": "7: ply: element face: header claims 1000000000 but the 49 bytes "
    "of data hold at most 13",
    "ply_bad_property.ply": "5: ply: expected 'property TYPE NAME' or 'property list TYPE TYPE "
    "NAME', got 'property bogus y'",
    "off_huge_face_count.off": "2: off: header claims 1000000000 faces but the 26 bytes after it "
    "hold at most 4 after 3 vertices",
    "stl_huge_count.stl": " stl: binary header claims 1000000000 triangles (84 + 50 * 1000000000 "
    "= 50000000084 bytes) but the file has 134",
    "glb_huge_chunk.glb": " glb: chunk 1 claims 1000000000 bytes but 12 bytes are left",
    "gltf_huge_accessor.gltf": " gltf: accessors[0].count: 1000000000 items without a buffer view "
    "(12000000000 bytes, more than the file's data)",
    "gltf_accessor_past_view.gltf": " gltf: accessors[0].count: 1000000000 items need 12000000000 "
    "bytes but buffer view 0 has 36",
    "gltf_dev_zero.gltf": " gltf: buffers[0].uri: not a regular file "
    "'../../../../../../../../../../../../....'",
    "gltf_huge_buffer.gltf": " gltf: buffers[0].byteLength: 1000000000 but only 36 bytes are there",
}
# files whose error names another file of the folder (a malformed MTL)
ERROR_FILE = {"mtl_bad_kd.obj": "mtl_bad_kd.mtl", "mtl_binary.obj": "mtl_binary.mtl"}
# files that are only read through another one
HELPERS = {"mtl_bad_kd.mtl", "mtl_binary.mtl"}


def test_every_bad_file_has_an_expected_message():
    present = set(os.listdir(BAD)) - HELPERS
    assert present == set(EXPECTED), "add each new file of tests/data/bad to EXPECTED"
    assert len(EXPECTED) >= 20
    formats = {name.rsplit(".", 1)[1] for name in EXPECTED} | {
        name.rsplit(".", 1)[1] for name in HELPERS
    }
    assert formats >= {"obj", "mtl", "ply", "stl", "off", "gltf", "glb"}


@pytest.mark.parametrize("backend", ["plain", "numba"])
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bad_file_message(name, backend):
    path = BAD / name
    with pytest.raises(MeshError) as err, kernels.forced(backend):
        load_mesh(str(path))
    where = BAD / ERROR_FILE.get(name, name)
    assert str(err.value) == f"{where}:{EXPECTED[name]}"
    assert Path(err.value.path).name == where.name
    assert "\n" not in str(err.value)


def test_missing_file_and_unknown_extension(tmp_path):
    with pytest.raises(MeshError) as err:
        read_mesh(tmp_path / "nothing.ply")
    assert str(err.value) == f"{tmp_path / 'nothing.ply'}: no such file"
    with pytest.raises(MeshError) as err:
        read_mesh(tmp_path / "a.xyz")
    assert (
        err.value.message
        == "unknown mesh format '.xyz' (known: .obj, .ply, .stl, .off, .gltf, .glb)"
    )


def box_export(tmp_path: Path, ext: str) -> Path:
    import trimesh

    path = tmp_path / f"box{ext}"
    # written here: given a path, trimesh leaves the file of a glTF export open
    exported = trimesh.creation.box().export(file_type=ext[1:])
    files = exported if isinstance(exported, dict) else {path.name: exported}
    for name, data in files.items():  # glTF: the JSON (model.gltf) and its buffers
        target = path if name == "model.gltf" else tmp_path / name
        target.write_bytes(data.encode() if isinstance(data, str) else data)
    return path


@pytest.mark.parametrize("ext", [".ply", ".off", ".glb", ".gltf", ".STL", ".Obj"])
def test_trimesh_formats_and_case(tmp_path, ext):
    path = box_export(tmp_path, ext.lower())
    path = path.rename(path.with_suffix(ext))
    mesh = read_mesh(path)
    assert mesh.n_triangles == 12 and mesh.faces.dtype == np.int64
    assert mesh.vertices.dtype == np.float64 and mesh.vertices.shape[1] == 3
    assert (mesh.edges == 7).all() and np.array_equal(mesh.polygon, np.arange(12))
    assert mesh.face_material.tolist() == [-1] * 12
    assert np.allclose(np.abs(mesh.vertices), 0.5)


def test_stl_corners_are_welded_by_first_use(tmp_path):
    # STL stores 3 corners per triangle (36 for a box) and no vertex list: equal
    # corners are one vertex, numbered by first use, so the box has its 8 corners and
    # every face keeps its place and its positions
    import trimesh

    mesh = read_mesh(box_export(tmp_path, ".stl"))
    soup = trimesh.load(str(tmp_path / "box.stl"), process=False)
    assert mesh.vertices.shape == (8, 3) and mesh.n_triangles == 12
    assert np.array_equal(mesh.vertices[mesh.faces], np.asarray(soup.vertices)[soup.faces])
    firsts = mesh.faces.reshape(-1)
    assert np.array_equal(
        np.unique(firsts, return_index=True)[1], np.sort(np.unique(firsts, return_index=True)[1])
    )  # vertex k first appears before vertex k + 1
    assert firsts[:3].tolist() == [0, 1, 2]


def test_ply_normals(tmp_path):
    path = tmp_path / "n.ply"
    path.write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n"
    )
    mesh = read_mesh(path)
    assert mesh.normals.tolist() == [[0, 0, 1]] * 3
    assert mesh.face_normals.tolist() == [[0, 1, 2]]
    mesh = read_mesh(box_export(tmp_path, ".off"))
    assert mesh.normals is None and mesh.face_normals is None


def test_gltf_scene_applies_node_transforms(tmp_path):
    import trimesh

    scene = trimesh.Scene()
    scene.add_geometry(
        trimesh.creation.box(), transform=trimesh.transformations.translation_matrix([5, 0, 0])
    )
    scene.add_geometry(trimesh.creation.box())
    scene.export(tmp_path / "s.glb")
    mesh = read_mesh(tmp_path / "s.glb")
    assert mesh.n_triangles == 24
    assert mesh.vertices[:, 0].max() == pytest.approx(5.5)


def test_read_mesh_does_not_import_trimesh_for_obj():
    import subprocess
    import sys

    code = (
        "import sys; from termshade.io import load_mesh; load_mesh('triangle'); "
        "print('trimesh' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# ------------------------------------------------------------------ files from the real world

REAL = Path(__file__).parent / "data"


@pytest.mark.parametrize("name", ["windows_cp1252.off", "mac_cr.off"])
def test_off_bom_crlf_cr_alone_latin1_comments_and_comments_after_data(name):
    data = (REAL / name).read_bytes()
    assert "façade".encode("cp1252") in data and b"0 0 0 # first" in data
    mesh = read_mesh(REAL / name)
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3]])


def test_off_count_errors_name_the_line_of_a_cr_alone_file(tmp_path):
    path = tmp_path / "a.off"
    path.write_bytes(b"OFF\r# \xe9\r8 1 0\r0 0 0\r")
    with pytest.raises(MeshError) as err:
        read_mesh(path)
    assert str(err.value) == (
        f"{path}:3: off: header claims 8 vertices but the 6 bytes after it hold at most 1"
    )


def test_ascii_stl_with_a_latin1_name(tmp_path):
    path = tmp_path / "a.stl"
    path.write_bytes(
        "solid Côté\r\nfacet normal 0 0 1\r\nouter loop\r\nvertex 0 0 0\r\n"
        "vertex 1 0 0\r\nvertex 0 1 0\r\nendloop\r\nendfacet\r\nendsolid Côté\r\n".encode("cp1252")
    )
    mesh = read_mesh(path)
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


ASCII_STL = (
    "solid x\r\nfacet normal 0 0 1\r\nouter loop\r\nvertex 0 0 0\r\nvertex 1 0 0\r\n"
    "vertex 0 1 0\r\nendloop\r\nendfacet\r\nendsolid x\r\n"
)


@pytest.mark.parametrize(
    "data",
    [
        b"\xef\xbb\xbf" + ASCII_STL.encode(),  # a UTF-8 mark (was: a binary header's count)
        ASCII_STL.replace("\r\n", "\r").encode(),  # CR alone (trimesh: unmatched data)
        ASCII_STL.replace("\r\n", "\r", 4).encode(),  # mixed (trimesh logged a traceback)
        b"\xfe\xff" + ASCII_STL.encode("utf-16-be"),
    ],
)
def test_ascii_stl_with_a_mark_or_any_line_ends(tmp_path, data, caplog):
    path = tmp_path / "a.stl"
    path.write_bytes(data)
    mesh = read_mesh(path)
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert not caplog.records


def test_a_malformed_ascii_stl_is_one_error_and_nothing_logged(tmp_path, caplog):
    path = tmp_path / "a.stl"
    path.write_bytes(ASCII_STL.replace("vertex 0 1 0", "vertex 0 1 x").encode())
    with pytest.raises(MeshError) as err:
        read_mesh(path)
    assert str(err.value).startswith(f"{path}: cannot read stl: ")
    # a bad facet normal: trimesh logs a traceback (which Python printed on standard error
    # under the command line) and reads the facets
    path.write_bytes(ASCII_STL.replace("normal 0 0 1", "normal 0 0 x").encode())
    mesh = read_mesh(path)
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2]])
    assert not caplog.records


@pytest.mark.parametrize("mark, codec", [(b"\xef\xbb\xbf", "utf-8"), (b"\xff\xfe", "utf-16-le")])
def test_gltf_with_a_byte_order_mark(tmp_path, mark, codec):
    import base64
    import json

    buf = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes()
    buf += np.array([0, 1, 2, 0], np.uint16).tobytes()
    tree = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [
            {
                "byteLength": len(buf),
                "uri": "data:application/octet-stream;base64," + base64.b64encode(buf).decode(),
            }
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6},
        ],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": 3,
                "type": "VEC3",
                "min": [0, 0, 0],
                "max": [1, 1, 0],
            },
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],
    }
    path = tmp_path / "a.gltf"
    path.write_bytes(mark + json.dumps(tree, indent=1).replace("\n", "\r\n").encode(codec))
    mesh = read_mesh(path)
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2]])


def test_an_ascii_stl_that_is_binary_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "a.stl"
    path.write_bytes(b"solid x\n" + bytes(range(256)) * 4)
    with pytest.raises(MeshError) as err:
        read_mesh(path)
    assert str(err.value) == f"{path}:2: not a text file"


def test_gltf_in_latin1_is_text_but_not_utf8(tmp_path):
    path = tmp_path / "a.gltf"
    path.write_bytes(
        '{\r\n"asset": {"version": "2.0", "generator": "Modeleur \xe9t\xe9"}}'.encode("latin-1")
    )
    with pytest.raises(MeshError) as err:
        read_mesh(path)
    assert str(err.value) == f"{path}:2: gltf: JSON is not UTF-8 text"


def test_binary_stl_is_read_as_trimesh_reads_it(tmp_path):
    # numpy reads the records; the corners come out as trimesh's, then are welded
    import trimesh

    from termshade.io.formats import binary_stl

    sphere = trimesh.creation.icosphere(subdivisions=2)
    path = tmp_path / "s.stl"
    path.write_bytes(sphere.export(file_type="stl"))
    soup = trimesh.load(str(path), process=False)
    mine = binary_stl(path.read_bytes())
    assert np.array_equal(mine.vertices, np.asarray(soup.vertices))
    assert np.array_equal(mine.faces, np.asarray(soup.faces))
    mesh = read_mesh(path)
    assert mesh.vertices.shape == (len(sphere.vertices), 3)  # 3 x 320 corners -> 162
