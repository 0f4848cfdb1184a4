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
    line_of,
    sniff_file,
    text_lines,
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
