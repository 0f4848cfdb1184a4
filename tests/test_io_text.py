"""io.text: binary files refused from their first bytes, line ends, names in two encodings."""

from __future__ import annotations

import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import pytest

from termshade import kernels
from termshade.errors import MeshError
from termshade.io import load_mesh
from termshade.io.text import (
    BLOCK,
    binary_offset,
    candidate_paths,
    check_text,
    decode_name,
    line_feeds,
    line_of,
    sniff_file,
    text_lines,
    to_utf8,
    wide_encoding,
)

TERMSHADE = Path(sys.executable).with_name("termshade")
BACKENDS = ["plain", "numba"]
TEXT_FORMATS = [".obj", ".ply", ".off", ".gltf"]


def sparse(path: Path, size: int = 2 << 30, head: bytes = b"") -> Path:
    """A sparse file of ``size`` bytes: ``head``, then zeros that take no disk space."""
    path.write_bytes(head)
    with open(path, "r+b") as f:
        f.truncate(size)
    return path


def load_bounded(path: Path) -> tuple[MeshError, float, int]:
    """The error of loading ``path``, the seconds it took and the peak bytes Python allocated."""
    tracemalloc.start()
    start = time.perf_counter()
    try:
        with pytest.raises(MeshError) as err:
            load_mesh(str(path))
    finally:
        seconds = time.perf_counter() - start
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return err.value, seconds, peak


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("ext", TEXT_FORMATS + [".stl", ".glb"])
def test_a_sparse_two_gigabyte_file_is_refused_at_once(tmp_path, backend, ext):
    path = sparse(tmp_path / f"x{ext}")
    with kernels.forced(backend):
        err, seconds, peak = load_bounded(path)
    assert seconds < 0.5 and peak < 4 << 20, (seconds, peak)
    if ext in TEXT_FORMATS:
        assert str(err) == f"{path}:1: not a text file"
    elif ext == ".stl":
        assert str(err) == (
            f"{path}: stl: binary header claims 0 triangles (84 + 50 * 0 = 84 "
            f"bytes) but the file has {2 << 30}"
        )
    else:
        assert str(err) == f"{path}: glb: not a GLB file (no 'glTF' magic)"


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_text_head_before_a_hole_is_refused_at_the_hole(tmp_path, backend):
    head = b"# a header\r\nv 0 0 0\rv 1 0 0\n" + b"# padding\n" * (2 * BLOCK // 10)
    path = sparse(tmp_path / "x.obj", head=head)
    with kernels.forced(backend):
        err, seconds, peak = load_bounded(path)
    assert seconds < 0.5 and peak < 4 << 20, (seconds, peak)
    assert str(err) == f"{path}:{line_of(head, len(head))}: not a text file"


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_sparse_mtl_file_is_refused_at_once(tmp_path, backend):
    path = tmp_path / "m.obj"
    path.write_bytes(b"mtllib x.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    with kernels.forced(backend):
        load_mesh(str(path))  # no such material file: a warning; the kernels are loaded
        sparse(tmp_path / "x.mtl")
        err, seconds, peak = load_bounded(path)
    assert seconds < 0.5 and peak < 4 << 20, (seconds, peak)
    assert str(err) == f"{tmp_path / 'x.mtl'}:1: not a text file"


@pytest.mark.timeout(60)
def test_render_refuses_a_sparse_file_in_one_line(tmp_path):
    path = sparse(tmp_path / "x.obj")
    start = time.perf_counter()
    done = subprocess.run(
        [str(TERMSHADE), "render", str(path), "-o", str(tmp_path / "o.txt")],
        capture_output=True,
        text=True,
        timeout=50,
    )
    alone = time.perf_counter() - start
    start = time.perf_counter()
    missing = subprocess.run(
        [str(TERMSHADE), "render", str(tmp_path / "none.obj")],
        capture_output=True,
        text=True,
        timeout=50,
    )
    baseline = time.perf_counter() - start  # the same command on a missing file: start-up only
    assert done.returncode == 2 and missing.returncode == 2
    assert done.stderr == f"termshade: error: {path}:1: not a text file\n"
    assert alone < baseline + 1.0, (alone, baseline)


@pytest.mark.parametrize(
    "block, expected",
    [
        (b"v 1 2 3\n", -1),
        ("# caf\xe9 \xfc \u20ac\r\nv 1 2 3\r\n".encode("cp1252"), -1),  # Latin-1 / cp1252 text
        (b"v 1 2 3\n\x1a", -1),  # a DOS end-of-file mark
        (b"\tv\x0b1\x0c2 3\r\n", -1),  # white space control bytes
        (b"v 1 2 3\n\0", 8),  # a NUL byte
        (bytes(range(1, 9)) * 4 + b"v 1 2 3\n" * 4, 0),  # 32 of 64 bytes are control bytes
        (b"v 1 2 3\n" * 100 + b"\x01\x02" * 8, -1),  # 16 of 816: text
    ],
)
def test_binary_offset(block, expected):
    assert binary_offset(block) == expected


def test_check_text_finds_a_nul_beyond_the_first_block(tmp_path):
    data = b"v 0 0 0\n" * (BLOCK // 4) + b"\0"
    with pytest.raises(MeshError) as err:
        check_text(data, tmp_path / "a.obj")
    assert err.value.line == BLOCK // 4 + 1
    check_text(data, tmp_path / "a.obj", end=len(data) - 1)  # the text part is text


@pytest.mark.parametrize("data", [b"a\nb\r\nc\rd", b"\r\r\n\n\r", b"x", b"", b"a\r\n\r\nb\r"])
def test_line_of_counts_lf_crlf_and_cr_alone(data):
    for offset in range(len(data) + 1):
        expected = len(text_lines(data[:offset]))
        if 0 < offset < len(data) and data[offset - 1 : offset + 1] == b"\r\n":
            expected -= 1  # the LF of a CR LF belongs to the line the CR ends
        assert line_of(data, offset) == expected, offset


def test_text_lines():
    assert text_lines(b"\xef\xbb\xbfa\r\nb\rc\nd") == [b"a", b"b", b"c", b"d"]
    assert text_lines(b"a\n") == [b"a", b""]


def test_decode_name_utf8_else_latin1():
    assert decode_name("Côté_façade".encode()) == "Côté_façade"
    assert decode_name("Côté_façade".encode("cp1252")) == "Côté_façade"
    assert decode_name(b"plain") == "plain"


def test_candidate_paths_include_the_raw_latin1_name(tmp_path):
    assert candidate_paths(tmp_path, "a.mtl") == [tmp_path / "a.mtl"]
    paths = candidate_paths(tmp_path, "matériaux.mtl")
    assert paths[0] == tmp_path / "matériaux.mtl"
    assert Path(paths[1]).name.encode("utf-8", "surrogateescape") == "matériaux.mtl".encode(
        "latin-1"
    )


def test_sniff_file_returns_the_size_and_passes_what_it_cannot_judge(tmp_path):
    path = tmp_path / "a.obj"
    path.write_bytes(b"v 0 0 0\n")
    assert sniff_file(path) == 8
    assert sniff_file(tmp_path / "missing.obj") == 0
    assert sniff_file(tmp_path) == 0


# ------------------------------------------------- UTF-16 / UTF-32, and CRs alone mixed in

DATA = Path(__file__).parent / "data"
SQUARE = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]


def test_to_utf8_decodes_wide_encodings_with_a_byte_order_mark():
    text = "# Côté €\r\nv 1 2 3\n"
    assert to_utf8(b"\xff\xfe" + text.encode("utf-16-le")) == text.encode()
    assert to_utf8(b"\xfe\xff" + text.encode("utf-16-be")) == text.encode()
    assert to_utf8(b"\xff\xfe\x00\x00" + text.encode("utf-32-le")) == text.encode()
    assert to_utf8(b"\x00\x00\xfe\xff" + text.encode("utf-32-be")) == text.encode()
    assert to_utf8(text.encode("utf-16-le")) == text.encode("utf-16-le")  # no mark: as is
    assert to_utf8(b"\xff\xfe" + "v\0".encode("utf-16-le")) == b"v\0"  # a NUL stays binary
    assert to_utf8(b"\xff\xfev\x00\x00\xd8", final=True) == "v\ufffd".encode()  # lone half
    assert to_utf8(b"\xff\xfev\x00\x41", final=False) == b"v"  # a block cut in a character
    assert wide_encoding(b"\xef\xbb\xbfv") is None


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", ["utf16le_bom.obj", "utf16be_bom.obj", "utf32le_bom.obj"])
def test_a_utf16_obj_reads_with_its_utf16_mtl(backend, name):
    """Windows' "Unicode" (UTF-16 with a mark): names with accents match the MTL's, which
    is UTF-16 big-endian."""
    assert (DATA / name).read_bytes()[:2] in (b"\xff\xfe", b"\xfe\xff")
    with kernels.forced(backend):
        mesh = load_mesh(str(DATA / name))
    assert mesh.warnings == ()
    assert [m.name for m in mesh.materials] == ["rouge_foncé", "vert_forêt"]
    assert [m.color for m in mesh.materials] == [(0.8, 0.1, 0.1), (0.1, 0.6, 0.2)]
    assert mesh.vertices.tolist() == SQUARE and mesh.faces.tolist() == [[0, 1, 2], [0, 2, 3]]
    assert mesh.face_material.tolist() == [0, 1]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", ["utf16le_bom.ply", "utf16le_bom.off", "utf16le_bom.stl"])
def test_utf16_ply_off_and_stl_read_as_their_text(backend, name):
    with kernels.forced(backend):
        mesh = load_mesh(str(DATA / name))
    assert mesh.vertices.tolist() == SQUARE or name.endswith(".stl")
    assert len(mesh.faces) == 2
    if name.endswith(".stl"):  # STL: three corners per facet
        assert mesh.vertices[mesh.faces].tolist() == [
            [[0, 0, 0], [1, 0, 0], [1, 1, 0]],
            [[0, 0, 0], [1, 1, 0], [0, 1, 0]],
        ]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(
    "ext, text, message",
    [
        (".obj", "# é\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 x\r\nf 1 2 3\r\n", "4: v: expected a number"),
        (".obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "4: f: vertex index 9 out of range"),
        (
            ".ply",
            "ply\nformat ascii 1.0\ncomment é\nelement vertex 1\nproperty float x\n"
            "property float y\nproperty float z\nbogus\nend_header\n",
            "8: ply: unknown header line 'bogus'",
        ),
        (".off", "OFF\n# é\n8 1 0\n0 0 0\n", "3: off: header claims 8 vertices"),
        (".obj", "v 0 0 0\nv 1 0 0\0\n", "2: not a text file"),  # a NUL character
    ],
)
def test_utf16_errors_name_the_line_of_the_text(tmp_path, backend, ext, text, message):
    path = tmp_path / f"a{ext}"
    path.write_bytes(b"\xff\xfe" + text.encode("utf-16-le"))
    with kernels.forced(backend), pytest.raises(MeshError) as err:
        load_mesh(str(path))
    assert str(err.value).startswith(f"{path}:{message}"), str(err.value)


def test_a_binary_ply_with_a_utf16_header_is_refused_in_one_line(tmp_path):
    head = (
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    path = tmp_path / "b.ply"
    path.write_bytes(b"\xff\xfe" + head.encode("utf-16-le") + bytes(49))
    with pytest.raises(MeshError) as err:
        load_mesh(str(path))
    assert str(err.value) == (
        f"{path}:2: ply: a UTF-16 file must be 'format ascii' (a binary body is not text)"
    )


def test_a_sparse_utf16_file_is_refused_at_its_hole_with_the_line(tmp_path):
    head = b"\xff\xfe" + "# é\r\nv 0 0 0\r\nv 1 0 0\r\n".encode("utf-16-le")
    path = sparse(tmp_path / "x.obj", 2 << 30, head + b"\0" * (BLOCK - len(head)))
    # the first block is text (it ends before the hole of a 4 KiB-block file system)
    err, seconds, peak = load_bounded(path)
    assert seconds < 0.5 and peak < 4 << 20, (seconds, peak)
    assert str(err) == f"{path}:4: not a text file"


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", ["mixed_cr.obj", "mixed_cr.ply", "mixed_cr.off"])
def test_a_cr_alone_in_a_lf_file_ends_a_line_in_every_reader(backend, name):
    """An old Mac file with lines appended on Unix: each CR that is not before a LF ends a
    line, as LF and CR LF do (the statements are not run together)."""
    data = (DATA / name).read_bytes()
    assert b"\n" in data and data.count(b"\r") > data.count(b"\r\n")
    with kernels.forced(backend):
        mesh = load_mesh(str(DATA / name))
    assert mesh.vertices.tolist() == SQUARE and mesh.faces.tolist() == [[0, 1, 2], [0, 2, 3]]


def test_a_cr_alone_in_a_lf_mtl_file_ends_a_line(tmp_path):
    from termshade.io.mtl import read_mtl

    warnings: list[str] = []
    materials = read_mtl(DATA / "mixed_cr.mtl", warnings)
    assert [(m.name, m.color, m.exponent) for m in materials] == [
        ("red", (1.0, 0.0, 0.0), 10.0),
        ("green", (0.0, 1.0, 0.0), 20.0),
    ]
    assert warnings == []


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(
    "ext, data, line",
    [
        (".obj", b"v 0 0 0\nv 1 0 0\rv 0 1 x\nf 1 2 3\n", 3),
        (".obj", b"v 0 0 0\r\nv 1 0 0\rv 0 1 0\r\nf 1 2 9\n", 4),
        (".ply", b"ply\nformat ascii 1.0\rcomment x\rbogus\nend_header\n", 4),
        (
            ".ply",
            b"ply\nformat ascii 1.0\relement vertex 2\rproperty float x\nproperty float y\r"
            b"property float z\nelement face 1\rproperty list uchar int vertex_indices\n"
            b"end_header\n0 0 0\r1 1 x\n3 0 1 0\n",
            11,
        ),
        (".off", b"OFF\r\n3 1 0\r0 0 0\n1 0 0\r0 1 x\n3 0 1 2\n", None),
        (".off", b"OFF\n# x\r9 1 0\n0 0 0\n", 3),
        (".gltf", b'{\n"asset": {"version": "2.0"},\r"scenes": [}\n', 3),
    ],
)
def test_errors_count_a_cr_alone_in_a_lf_file_as_a_line(tmp_path, backend, ext, data, line):
    path = tmp_path / f"a{ext}"
    path.write_bytes(data)
    with kernels.forced(backend), pytest.raises(MeshError) as err:
        load_mesh(str(path))
    assert err.value.line == line, str(err.value)


def test_line_feeds_keeps_offsets_and_cr_lf():
    assert line_feeds(b"a\rb\r\nc\nd\r") == b"a\nb\r\nc\nd\n"
    assert line_feeds(b"a\rb\r") == b"a\nb\n"  # CR alone throughout (classic Mac OS)
    assert line_feeds(b"a\r\nb\r\n") == b"a\r\nb\r\n"
    assert line_feeds(b"a\r\r\nb") == b"a\n\r\nb"  # a CR before a CR LF is a line end
    for data in (b"a\rb\r\nc\nd\r", b"a\r\r\nb\n\r"):
        assert line_of(line_feeds(data), len(data)) == line_of(data, len(data))


@pytest.mark.parametrize("chunk", [1, 2, 3, 7, 1 << 22])
def test_lone_crs_across_chunk_ends(monkeypatch, chunk):
    from termshade.io import text

    monkeypatch.setattr(text, "_CR_CHUNK", chunk)
    data = b"a\r\nb\rc\r\r\nd\n\re\r"
    expected = [i for i, c in enumerate(data) if c == 13 and data[i + 1 : i + 2] != b"\n"]
    assert text.lone_crs(data).tolist() == expected == [4, 6, 11, 13]
    assert text.line_feeds(data) == b"a\r\nb\nc\n\r\nd\n\ne\n"
