"""The numpy twins of the OBJ and PLY parse kernels read files as the kernels do.

Same arrays (bit for bit) for valid files, the same error message (line
included) for malformed ones: the files in tests/data/bad, the shared test
models, and generated files with many rare and malformed forms.
"""

from __future__ import annotations

import itertools
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

try:
    import termshade
except ImportError:  # not installed: use the checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from termshade.errors import MeshError
from termshade.io import _objparse, _plyparse, _triangulate, obj, ply
from termshade.io._parallel import part_bounds
from termshade.plain import objparse, objscalar, plyparse, plyscalar
from termshade.plain import triangulate as ptriangulate

DATA = Path(__file__).resolve().parent / "data"
SHARED = Path("/work/shared/models")
FIELDS = ("vertices", "faces", "polygon", "edges", "normals", "face_normals", "face_material")


def use_twins() -> None:
    """The readers' kernels replaced by the twins (for the whole process)."""
    obj.K = objparse
    ply.K = plyparse
    _triangulate.triangulate = ptriangulate.triangulate


@contextmanager
def twins():
    saved = obj.K, ply.K, _triangulate.triangulate
    use_twins()
    try:
        yield
    finally:
        obj.K, ply.K, _triangulate.triangulate = saved


def outcome(parse, data: bytes, path: Path):
    """The mesh's arrays as bytes (or None), its warnings; or the error message."""
    try:
        mesh = parse(data, path)
    except MeshError as exc:
        return str(exc)
    arrays = []
    for name in FIELDS:
        a = getattr(mesh, name)
        arrays.append(None if a is None else (a.dtype.str, a.shape, a.tobytes()))
    return arrays, mesh.warnings, [m.name for m in mesh.materials]


def assert_same(parse, data: bytes, path: Path) -> None:
    kernel = outcome(parse, data, path)
    with twins():
        twin = outcome(parse, data, path)
    assert twin == kernel


def files(*patterns):
    found = []
    for folder in (DATA / "bad", DATA, SHARED, Path(termshade.__file__).parent / "data"):
        for pattern in patterns:
            found += sorted(folder.glob(pattern)) if folder.is_dir() else []
    return found


@pytest.mark.parametrize("path", files("*.obj"), ids=lambda p: p.name)
def test_obj_files(path):
    assert_same(obj.parse_obj, path.read_bytes() if path.is_file() else b"", path)


@pytest.mark.parametrize("path", files("*.ply"), ids=lambda p: p.name)
def test_ply_files(path):
    assert_same(ply.parse_ply, path.read_bytes(), path)


# ------------------------------------------------------------------ generated OBJ

number = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False, width=64).map(repr),
    st.floats(-1e3, 1e3).map(lambda x: f"{x:.6f}"),
    st.floats(-1e3, 1e3).map(lambda x: f"{x:.9e}"),
    st.integers(-(10**20), 10**20).map(str),
    st.sampled_from(
        [
            "0",
            "-0",
            "+1",
            ".5",
            "-.5",
            "5.",
            "1e5",
            "1E-5",
            "1.e3",
            "00012.5000",
            "1e400",
            "-1e-400",
            "12345678901234567890.5",
            "0.000000000000000000001234",
            "1e+999999",
            "1e",
            ".",
            "-",
            "+-1",
            "1.2.3",
            "1e5.5",
            "nan",
            "-inf",
            "Infinity",
            "0x10",
            "1_0",
            "1,5",
            "1#c",
            "7\\",
        ]
    ),
)


def corner(nv: int):
    i = st.integers(-nv - 2, nv + 2).map(str)
    return st.one_of(
        i,
        st.tuples(i, i).map("/".join),
        st.tuples(i, i).map("//".join),
        st.tuples(i, i, i).map("/".join),
        st.sampled_from(
            [
                "1/+/1",
                "1/-/1",
                "1/",
                "1//",
                "/1",
                "1/1/1/1",
                "+1",
                "-1",
                "a",
                "1a",
                "0",
                "1234567890123",
            ]
        ),
    )


@st.composite
def obj_text(draw):
    nv = draw(st.integers(1, 6))
    lines = [f"v {draw(number)} {draw(number)} {draw(number)}" for _ in range(nv)]
    space = st.sampled_from([" ", "  ", "\t", " \x0b", "\x0c "])
    for _ in range(draw(st.integers(0, 25))):
        kind = draw(
            st.sampled_from(
                ["v", "vn", "vt", "f", "f", "usemtl", "mtllib", "#", "g", "", "o", "vp"]
            )
        )
        if kind in ("v", "vn", "vt"):
            args = draw(st.lists(number, min_size=0, max_size=5))
        elif kind == "f":
            args = draw(st.lists(corner(nv), min_size=0, max_size=6))
        elif kind in ("usemtl", "mtllib"):
            args = draw(st.lists(st.sampled_from(["red", "a b", "x.mtl", "#c", ""]), max_size=2))
        else:
            args = draw(st.lists(st.sampled_from(["1", "x", "#", "é"]), max_size=3))
        sep = draw(space)
        line = sep.join([kind] + args)
        if draw(st.booleans()):
            line = draw(space) + line + draw(st.sampled_from(["", " ", "\r", " # note"]))
        lines.append(line)
    lines.append(f"f 1 {min(2, nv)} {nv}")
    ending = draw(st.sampled_from(["\n", "\r\n"]))
    text = ending.join(lines) + draw(st.sampled_from(["", ending]))
    if draw(st.booleans()):
        text = text.replace("v ", "v\\\n ", 1)  # a continued line
    data = text.encode()
    if draw(st.booleans()):  # files from other systems
        data = data.replace("é".encode(), draw(st.sampled_from([b"\xe9", b"\xe9\x00", b"\x01"])))
    if draw(st.booleans()):
        data = b"\xef\xbb\xbf" + data
    if ending == "\n" and b"\r" not in data and draw(st.booleans()):
        data = data.replace(b"\n", b"\r")  # CR alone (classic Mac OS)
    return data


@pytest.mark.slow
@given(obj_text())
@settings(max_examples=400, deadline=None)
def test_generated_obj(data):
    assert_same(obj.parse_obj, data, Path("generated.obj"))


@given(obj_text(), st.integers(2, 5))
@settings(max_examples=150, deadline=None)
def test_obj_kernels_on_parts(data, parts):
    """scan_counts and fill on parts of the bytes (as on several threads): same arrays."""
    buf = np.frombuffer(obj._blank_continuations(data), np.uint8)
    bounds = part_bounds(bytes(buf), parts)
    results = []
    for module in (_objparse, objparse):
        scans = [module.scan_counts(buf, a, b) for a, b in itertools.pairwise(bounds)]
        per = np.array(scans).reshape(-1, 7)
        counts = per.sum(axis=0)
        starts = np.cumsum(per, axis=0) - per
        nv, nvn, nvt, nf, nc, nu, nl = (int(c) for c in counts)
        out = [
            np.zeros((nv, 3)),
            np.zeros((nvn, 3)),
            np.zeros(nf + 1, np.int64),
            np.full(nc, -7, np.int64),
            np.full(nc if nvt else 0, -7, np.int64),
            np.full(nc if nvn else 0, -7, np.int64),
            np.zeros(nu, np.int64),
            np.zeros((nu, 2), np.int64),
            np.zeros((nl, 2), np.int64),
        ]
        errs = np.zeros((len(bounds) - 1, 8), np.int64)
        for j, (a, b) in enumerate(itertools.pairwise(bounds)):
            module.fill(buf, a, b, starts[j], counts, _objparse.POW10, *out, errs[j])
        results.append((counts, out, errs))
    (ck, ok_, ek), (ct, ot, et) = results
    np.testing.assert_array_equal(ck, ct)
    np.testing.assert_array_equal(ek, et)
    if not ek[:, 0].any():
        for a, b in zip(ok_, ot, strict=True):
            assert a.tobytes() == b.tobytes()


@given(st.lists(number, min_size=1, max_size=8))
@settings(max_examples=300, deadline=None)
def test_parse_float(tokens):
    data = " ".join(tokens).encode() + b"\n"
    buf = np.frombuffer(data, np.uint8)
    i = 0
    while i < buf.size - 1:
        k = _objparse.parse_float(buf, i, buf.size, _objparse.POW10)
        t = objscalar.parse_float(buf, i, buf.size, _objparse.POW10)
        assert (np.float64(k[0]).tobytes(), k[1], k[2]) == (np.float64(t[0]).tobytes(), t[1], t[2])
        i = data.find(b" ", i) + 1 or buf.size


# ------------------------------------------------------------------ generated PLY

TYPES = ["char", "uchar", "short", "ushort", "int", "uint", "float", "double"]


@st.composite
def ply_file(draw):
    """A PLY file of a few vertices and faces, extra properties and elements, and
    (sometimes) a broken value."""
    fmt = draw(st.sampled_from(["ascii", "ascii", "binary_little_endian", "binary_big_endian"]))
    nv = draw(st.integers(3, 6))
    nf = draw(st.integers(1, 5))
    extra = draw(
        st.sampled_from(
            [
                [],
                ["red uchar"],
                ["nx float", "ny float", "nz float"],
                ["w double", "nx float", "ny float", "nz float"],
            ]
        )
    )
    vprops = [
        ("x", "float"),
        ("y", draw(st.sampled_from(["float", "double", "int"]))),
        ("z", "float"),
    ] + [tuple(p.split()) for p in extra]
    count_type = draw(st.sampled_from(["uchar", "int", "ushort"]))
    index_type = draw(st.sampled_from(["int", "uint", "short"]))
    lengths = draw(st.lists(st.integers(3, 5), min_size=nf, max_size=nf))
    if draw(st.booleans()):
        lengths = [lengths[0]] * nf
    faces = [[draw(st.integers(0, nv - 1)) for _ in range(m)] for m in lengths]
    values = [
        [
            draw(st.floats(-100, 100, width=32))
            if t in ("float", "double")
            else draw(st.integers(0, 100))
            for _, t in vprops
        ]
        for _ in range(nv)
    ]
    head = ["ply", f"format {fmt} 1.0", f"element vertex {nv}"]
    head += [f"property {t} {n}" for n, t in vprops]
    head += [f"element face {nf}", f"property list {count_type} {index_type} vertex_indices"]
    flag = draw(st.booleans())
    if flag:
        head += ["property uchar flag"]
    tail = draw(st.booleans())
    if tail:
        head += ["element note 2", "property float a"]
    head.append("end_header")
    header = ("\n".join(head) + "\n").encode()
    if fmt == "ascii":
        fmt_value = draw(st.sampled_from(["{:.6g}", "{!r}", "{:.3e}"]))
        rows = [
            " ".join(fmt_value.format(v) if isinstance(v, float) else str(v) for v in row)
            for row in values
        ]
        rows += [" ".join(map(str, [len(f)] + f + ([7] if flag else []))) for f in faces]
        rows += ["1.5", "2.5"] if tail else []
        text = "\n".join(rows) + "\n"
        if draw(st.integers(0, 3)) == 0:  # break something
            words = text.split(" ")
            k = draw(st.integers(0, len(words) - 1))
            words[k] = draw(
                st.sampled_from(
                    ["x", "nan", "-1", "99999", "1e400", "2.5", "", "3#", "-0", "+5", "inf"]
                )
            )
            text = " ".join(words)
        if draw(st.booleans()):
            text = text.replace("\n", draw(st.sampled_from(["\r\n", " \n", "\n\n", "  "])))
        return header + text.encode()
    order = ">" if fmt == "binary_big_endian" else "<"
    code = {
        "char": "i1",
        "uchar": "u1",
        "short": "i2",
        "ushort": "u2",
        "int": "i4",
        "uint": "u4",
        "float": "f4",
        "double": "f8",
    }
    body = b"".join(
        np.array(v, order + code[t]).tobytes()
        for row in values
        for (_, t), v in zip(vprops, row, strict=True)
    )
    for f in faces:
        body += np.array(len(f), order + code[count_type]).tobytes()
        body += np.array(f, order + code[index_type]).tobytes()
        body += b"\x07" if flag else b""
    body += np.array([1.5, 2.5], order + "f4").tobytes() if tail else b""
    if draw(st.integers(0, 3)) == 0:
        body = body[: draw(st.integers(0, len(body)))]
    return header + body


@pytest.mark.slow
@given(ply_file())
@settings(max_examples=400, deadline=None)
def test_generated_ply(data):
    assert_same(ply.parse_ply, data, Path("generated.ply"))


@given(ply_file())
@settings(max_examples=150, deadline=None)
def test_ply_scalar_binary_walk(data):
    """The value-by-value binary walk gives the kernel's arrays (the records path aside)."""
    try:
        header = ply.read_header(data, Path("g.ply"))
        counts, starts, table, nv, nf, has_normals = ply._tables(header, Path("g.ply"))
    except MeshError:
        return
    if header.format == "ascii":
        return
    buf = np.frombuffer(data, np.uint8)
    big = header.format == "binary_big_endian"
    ek, et = np.zeros(7, np.int64), np.zeros(7, np.int64)
    k = _plyparse.parse_binary(
        buf, header.body, counts, starts, table, nv, nf, has_normals, big, ek
    )
    t = plyscalar.parse_binary(
        buf, header.body, counts, starts, table, nv, nf, has_normals, big, et
    )
    np.testing.assert_array_equal(ek, et)
    if not ek[0]:
        for a, b in zip(k, t, strict=True):
            assert a.dtype == b.dtype and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("text", [b"", b"a\nb\nc", b"a\nb\nc\n", b"\n\n\n", b"abc"])
def test_line_end(text):
    buf = np.frombuffer(text, np.uint8)
    for start in range(len(text) + 1):
        for lines in range(5):
            assert plyparse.line_end(buf, start, lines) == _plyparse.line_end(buf, start, lines)


def test_large_ascii_ply_in_two_parts(tmp_path):
    """A body over ply.SPLIT_BODY is read as two parts; the twins agree there too."""
    rng = np.random.default_rng(3)
    nv, nf = 150_000, 100_000
    v = rng.uniform(-1, 1, (nv, 3))
    f = rng.integers(0, nv, (nf, 3))
    body = "\n".join(f"{a:.6f} {b:.6f} {c:.6f}" for a, b, c in v) + "\n"
    body += "\n".join(f"3 {a} {b} {c}" for a, b, c in f) + "\n"
    head = (
        f"ply\nformat ascii 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\n"
        f"property float z\nelement face {nf}\nproperty list uchar int vertex_indices\n"
        "end_header\n"
    )
    data = (head + body).encode()
    assert len(data) > ply.SPLIT_BODY
    assert_same(ply.parse_ply, data, tmp_path / "big.ply")


# ------------------------------------------------------------------ polygons


@st.composite
def polygons(draw):
    """Polygons of 3 to 9 corners: star-shaped, random (often non-convex or
    self-intersecting), flat, repeated points, tiny and huge coordinates."""
    count = draw(st.integers(1, 12))
    verts, starts, cv = [], [0], []
    for _ in range(count):
        m = draw(st.integers(3, 9))
        kind = draw(st.sampled_from(["star", "random", "line", "same", "scaled"]))
        seed = draw(st.integers(0, 2**32 - 1))
        rng = np.random.default_rng(seed)
        angle = np.sort(rng.uniform(0, 2 * np.pi, m))
        radius = rng.uniform(0.2, 1.0, m) if kind != "random" else np.ones(m)
        p = np.stack([radius * np.cos(angle), radius * np.sin(angle), rng.normal(0, 0.05, m)], 1)
        if kind == "random":
            p = rng.normal(size=(m, 3))
        elif kind == "line":
            p = np.outer(rng.uniform(-1, 1, m), rng.normal(size=3))
        elif kind == "same":
            p[rng.integers(0, m, m // 2)] = p[0]
        elif kind == "scaled":
            p *= draw(st.sampled_from([1e-200, 1e-9, 1e9, 1e200]))
        rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        base = len(verts)
        verts += list(p @ rot)
        order = list(range(m)) if draw(st.booleans()) else list(range(m))[::-1]
        cv += [base + k for k in order]
        starts.append(len(cv))
    return np.array(verts, np.float64), np.array(starts, np.int64), np.array(cv, np.int64)


@pytest.mark.slow
@given(polygons())
@settings(max_examples=300, deadline=None)
def test_triangulate(mesh):
    vertices, face_start, cv = mesh
    cn = cv[::-1].copy()
    kernel = _triangulate.triangulate(vertices, face_start, cv, cn)
    twin = ptriangulate.triangulate(vertices, face_start, cv, cn)
    for a, b in zip(kernel, twin, strict=True):
        assert a.dtype == b.dtype and a.shape == b.shape
        np.testing.assert_array_equal(a, b)


def test_twins_work_without_numba(tmp_path):
    """With numba unimportable (and ``termshade.jit.njit`` a no-op, as it will be
    lazily), a frame encodes and OBJ/PLY files with polygons load through the twins."""
    import subprocess
    import textwrap

    (tmp_path / "q.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0.5 0\nf 1 2 3 4\nf 2 5 3\n"
    )
    (tmp_path / "q.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n"
    )
    script = textwrap.dedent(f"""
        import sys, types
        sys.modules["numba"] = None                     # import numba fails
        jit = types.ModuleType("termshade.jit")
        jit.njit = lambda *a, **k: a[0] if a and callable(a[0]) else (lambda f: f)
        sys.modules["termshade.jit"] = jit
        import numpy as np
        from termshade.io import obj, ply, _triangulate
        from termshade.output import ansi, cells, color
        from termshade.plain import ansi as pa, cells as pc, color as pco
        from termshade.plain import objparse, plyparse, triangulate
        obj.K, ply.K, _triangulate.triangulate = objparse, plyparse, triangulate.triangulate
        for m, name, twin in [(cells, "_rgb8_kernel", pc.rgb8_kernel),
                              (cells, "_half_kernel", pc.half_kernel),
                              (color, "_to_256_kernel", pco.to_256_kernel),
                              (color, "_to_16_kernel", pco.to_16_kernel),
                              (ansi, "_pack_kernel", pa.pack_kernel),
                              (ansi, "_encode_kernel", pa.encode_kernel)]:
            setattr(m, name, twin)
        a = obj.read_obj({str(tmp_path / "q.obj")!r})
        b = ply.read_ply({str(tmp_path / "q.ply")!r})
        assert a.faces.shape == (3, 3) and b.faces.shape == (2, 3), (a.faces, b.faces)
        frame = cells.cells_half(np.full((4, 3, 3), 0.5, np.float32), np.ones((4, 3), bool))
        assert ansi.encode_full(frame, 256).startswith(b"\\x1b[0m")
        print("numba" in sys.modules and sys.modules["numba"] is not None)
    """)
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"
