"""Property-based fuzzing of every mesh reader (hypothesis).

Property: whatever bytes a mesh file holds, loading it either returns a valid
:class:`~termshade.mesh.Mesh` (finite coordinates, indices in range, arrays of
consistent lengths) that renders without an exception and without NaN in the
frame, or raises :class:`~termshade.errors.MeshError` with a one-line
message. Nothing else: no other exception, no hang (hypothesis' per-example
deadline, and a thread timeout for a hang inside a kernel), no memory blow-up
(the address space is limited while the examples run, so an allocation far
beyond what a small file can justify fails as MemoryError).

Inputs: valid files of every format (OBJ, MTL through an OBJ, PLY ascii and
binary, STL ascii and binary, OFF, glTF, GLB) mutated (bytes flipped,
inserted, deleted, truncated, lines duplicated, numbers replaced by huge,
NaN, negative or garbage values, glTF JSON values replaced), and randomly
generated files of each format.

CI runs a bounded, reproducible profile (derandomized, no example database),
about a minute in all. For longer local runs::

    TERMSHADE_FUZZ_EXAMPLES=5000 TERMSHADE_FUZZ_RANDOM=1 .venv/bin/python -m pytest tests/test_fuzz.py

``TERMSHADE_FUZZ_EXAMPLES`` is the number of examples per test (default 1500);
``TERMSHADE_FUZZ_RANDOM=1`` draws new examples each run instead of the fixed ones;
``TERMSHADE_FUZZ_SKIP_KNOWN=1`` leaves out inputs that hit a known kernel bug
(each is an xfail in ``tests/test_extreme.py``), so that a long run finds new ones.
Every crash found is kept in ``tests/data/bad/`` with its exact message
(``tests/test_io_formats.py``).
"""

from __future__ import annotations

import json
import os
import re
import resource
import shutil
import struct
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from termshade.errors import MeshError
from termshade.io import read_mesh
from termshade.mesh import Mesh
from termshade.pipeline import render
from termshade.scene import Camera, Light, ModelSpec, RenderSettings, Scene

EXAMPLES = int(os.environ.get("TERMSHADE_FUZZ_EXAMPLES", "1500"))
RANDOM = os.environ.get("TERMSHADE_FUZZ_RANDOM", "") not in ("", "0")
#: Long local runs: leave out render settings that hit a known, xfailed kernel bug.
SKIP_KNOWN = os.environ.get("TERMSHADE_FUZZ_SKIP_KNOWN", "") not in ("", "0")

settings.register_profile(
    "fuzz",
    max_examples=EXAMPLES,
    derandomize=not RANDOM,
    database=None,
    deadline=10_000,  # ms per example: a hang, not a slow machine
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.data_too_large,
        HealthCheck.filter_too_much,
    ],
    print_blob=True,
)
FUZZ = settings.get_profile("fuzz")

#: Extra address space the examples may use beyond what the process has after warm-up.
MEMORY_HEADROOM = 1536 << 20

pytestmark = [pytest.mark.timeout(600, method="thread"), pytest.mark.slow]

# --------------------------------------------------------------------- seeds

OBJ = b"""# seed
mtllib seed.mtl
o thing
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0.5 0.5 1.0
vt 0 0
vt 1 0
vt 1 1
vn 0 0 1
vn 0 0 -1
usemtl red
f 1/1/2 4/2/2 3/3/2 2/1/2
usemtl blue
f 1//1 2//1 5//1
f 2 3 5
f -4 -2 -1
s off
l 1 2
"""
MTL = b"""newmtl red
Kd 1 0 0
Ks 0.5 0.5 0.5
Ns 20
newmtl blue
Kd 0 0 1 # blue
Ns 5
"""


def _trimesh_seeds() -> dict[str, bytes]:
    import trimesh

    box = trimesh.creation.box()
    ico = trimesh.creation.icosahedron()
    seeds = {
        "ascii.ply": trimesh.exchange.ply.export_ply(ico, encoding="ascii"),
        "binary.ply": trimesh.exchange.ply.export_ply(ico, encoding="binary"),
        "ascii.stl": trimesh.exchange.stl.export_stl_ascii(box).encode(),
        "binary.stl": trimesh.exchange.stl.export_stl(box),
        "seed.off": trimesh.exchange.off.export_off(box).encode(),
        "seed.glb": trimesh.exchange.gltf.export_glb(trimesh.Scene(ico)),
    }
    files = trimesh.exchange.gltf.export_gltf(trimesh.Scene(box), embed_buffers=True)
    seeds["seed.gltf"] = files["model.gltf"]
    return seeds


SEEDS: dict[str, bytes] = {"seed.obj": OBJ, "seed.mtl": MTL}
SEEDS.update(_trimesh_seeds())
SEED_NAMES = sorted(SEEDS)

# ------------------------------------------------------------- the property

WORK = Path(tempfile.mkdtemp(prefix="termshade-fuzz-"))


@pytest.fixture(scope="module", autouse=True)
def bounded_memory():
    """Warm up numba and trimesh, then limit the address space for the examples."""
    (WORK / "seed.mtl").write_bytes(MTL)
    import itertools

    for name in SEED_NAMES:  # every kernel compiled (or loaded from numba's cache) now
        if name != "seed.mtl":
            for args in itertools.product(
                ["shade", "wire", "fill", "cull"],
                ["flat", "gouraud", "phong"],
                [180.0, 40.0],
                [True, False],
            ):
                check_bytes(name, SEEDS[name], expect_mesh=True, render_args=args)
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    with open("/proc/self/status") as f:
        vm = next(int(line.split()[1]) * 1024 for line in f if line.startswith("VmSize:"))
    limit = vm + MEMORY_HEADROOM
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
        shutil.rmtree(WORK, ignore_errors=True)


def assert_valid_mesh(mesh: Mesh) -> None:
    v, f = mesh.vertices, mesh.faces
    assert v.dtype == np.float64 and v.ndim == 2 and v.shape[1] == 3
    assert f.dtype == np.int64 and f.ndim == 2 and f.shape[1] == 3 and len(f) > 0
    assert np.isfinite(v).all()
    assert f.min() >= 0 and f.max() < len(v)
    n = len(f)
    assert mesh.polygon.shape == (n,) and mesh.edges.shape == (n,)
    assert mesh.face_material.shape == (n,)
    assert (np.diff(mesh.polygon) >= 0).all()
    assert mesh.face_material.min() >= -1 and mesh.face_material.max() < len(mesh.materials)
    if mesh.face_normals is not None:
        assert mesh.normals is not None and mesh.face_normals.shape == (n, 3)
        assert mesh.face_normals.min() >= 0 and mesh.face_normals.max() < len(mesh.normals)
        assert np.isfinite(mesh.normals).all()
    for w in mesh.warnings:
        assert "\n" not in w


def render_check(
    mesh: Mesh,
    mode: str = "shade",
    shading: str = "phong",
    crease: float = 180.0,
    normalize: bool = True,
) -> None:
    scene = Scene(
        model=ModelSpec(source="fuzz", normalize=normalize, crease_angle=crease),
        camera=Camera(),
        lights=(Light(orbit=False),),
        settings=RenderSettings(mode=mode, shading=shading),
        mesh=mesh,
    )
    with np.errstate(invalid="raise"):  # no NaN made anywhere on the way (model matrix...)
        frame = render(scene, 24, 12, pixel_aspect=2.0)
    assert frame.color.shape == (12, 24, 3)
    assert not np.isnan(frame.color).any()
    assert np.isfinite(frame.color).all()
    assert np.array_equal(frame.mask, frame.face >= 0)
    assert np.isfinite(frame.depth[frame.mask]).all()
    assert (frame.face < mesh.n_triangles).all()


def check_bytes(
    name: str, data: bytes, *, expect_mesh: bool = False, render_args: tuple = ()
) -> Mesh | None:
    """Write ``data`` as ``name`` (a mutated MTL is read through the OBJ seed) and check it."""
    if name == "seed.mtl":
        (WORK / "seed.mtl").write_bytes(data)
        path = WORK / "seed.obj"
        path.write_bytes(OBJ)
    else:
        (WORK / "seed.mtl").write_bytes(MTL)
        path = WORK / name
        path.write_bytes(data)
    try:
        mesh = read_mesh(path)
    except MeshError as exc:
        assert not expect_mesh, str(exc)
        text = str(exc)
        assert exc.message and "\n" not in text and "\r" not in text, repr(text)
        assert text.startswith(str(path.parent)), text
        return None
    assert_valid_mesh(mesh)
    render_check(mesh, *render_args)
    return mesh


# ---------------------------------------------------------------- mutations

NUMBER = re.compile(rb"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
REPLACEMENTS = [
    b"1e308",
    b"-1e308",
    b"1e309",
    b"1e-320",
    b"nan",
    b"NaN",
    b"inf",
    b"-inf",
    b"-1",
    b"-0",
    b"0",
    b"1000000000",
    b"-2147483649",
    b"4294967296",
    b"1e30",
    b"1e-30",
    b"99999999999999999999999",
    b"0x10",
    b"abc",
    b"",
    b"1.5",
    b"3e38",
    b"255",
    b"65536",
    b"2",
    b"3",
    b"1/2/3",
    b"//",
    b"-",
    b".",
]
WORDS32 = [
    0,
    1,
    3,
    0xFF,
    0xFFFF,
    0x7FFFFFFF,
    0x80000000,
    0xFFFFFFFF,
    0x3B9ACA00,
    0x7FC00000,
    0x7F800000,
    0xFF800000,
    0x7F7FFFFF,
    0x00000001,
    0x0DF0ADBA,
]


@st.composite
def mutation(draw, data: bytes) -> bytes:
    """One random change to ``data``."""
    n = len(data)
    kind = draw(
        st.sampled_from(
            [
                "flip",
                "insert",
                "delete",
                "truncate",
                "dup_line",
                "number",
                "word32",
                "swap_lines",
                "delete_line",
            ]
        )
    )
    pos = draw(st.integers(0, max(n - 1, 0)))
    if kind == "flip" and n:
        bit = draw(st.integers(0, 7))
        return data[:pos] + bytes([data[pos] ^ (1 << bit)]) + data[pos + 1 :]
    if kind == "insert":
        ins = draw(
            st.binary(min_size=1, max_size=8)
            | st.sampled_from(
                [b"\n", b" ", b"\0", b"#", b"/", b"-", b"\\\n", b"\r", b"\xff", b"\xc3"]
            )
        )
        return data[:pos] + ins + data[pos:]
    if kind == "delete" and n:
        k = draw(st.integers(1, 16))
        return data[:pos] + data[pos + k :]
    if kind == "truncate":
        return data[:pos]
    lines = data.split(b"\n")
    if kind in ("dup_line", "swap_lines", "delete_line") and len(lines) > 1:
        i = draw(st.integers(0, len(lines) - 1))
        if kind == "dup_line":
            times = draw(st.sampled_from([1, 2, 3, 50]))
            return b"\n".join(lines[:i] + [lines[i]] * (times + 1) + lines[i + 1 :])
        if kind == "delete_line":
            return b"\n".join(lines[:i] + lines[i + 1 :])
        j = draw(st.integers(0, len(lines) - 1))
        lines[i], lines[j] = lines[j], lines[i]
        return b"\n".join(lines)
    if kind == "number":
        spans = [m.span() for m in NUMBER.finditer(data)]
        if spans:
            a, b = draw(st.sampled_from(spans))
            return data[:a] + draw(st.sampled_from(REPLACEMENTS)) + data[b:]
    if kind == "word32" and n >= 4:
        at = draw(st.integers(0, (n - 4) // 4)) * 4
        word = draw(st.sampled_from(WORDS32) | st.integers(0, 2**32 - 1))
        return data[:at] + struct.pack("<I", word) + data[at + 4 :]
    return data


JSON_VALUES = [
    0,
    -1,
    1,
    3,
    5126,
    5125,
    1e30,
    -1e30,
    1.5,
    2**31,
    2**32,
    10**9,
    10**18,
    None,
    True,
    "",
    "VEC3",
    "SCALAR",
    "x",
    [],
    {},
    [0, 1, 2],
    float("nan"),
]


def _json_paths(tree, prefix=()):
    yield prefix
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _json_paths(v, prefix + (k,))
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from _json_paths(v, prefix + (i,))


@st.composite
def json_mutation(draw, tree):
    """Replace or delete one value somewhere in a glTF JSON document."""
    tree = json.loads(json.dumps(tree))
    paths = [
        p
        for p in _json_paths(tree)
        if p and not (len(p) >= 2 and p[0] == "buffers" and p[-1] == "uri")
    ]
    path = draw(st.sampled_from(paths))
    parent = tree
    for key in path[:-1]:
        parent = parent[key]
    if draw(st.booleans()) and isinstance(parent, dict):
        del parent[path[-1]]
    else:
        parent[path[-1]] = draw(st.sampled_from(JSON_VALUES))
    return tree


def _glb_split(data: bytes) -> tuple[dict, bytes]:
    (jlen,) = struct.unpack_from("<I", data, 12)
    tree = json.loads(data[20 : 20 + jlen])
    rest = data[20 + jlen :]
    return tree, rest[8:] if len(rest) >= 8 else b""


def _glb_join(tree: dict, binary: bytes) -> bytes:
    text = json.dumps(tree).encode()
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text
    if binary:
        body += struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


@st.composite
def mutated_file(draw):
    name = draw(st.sampled_from(SEED_NAMES))
    data = SEEDS[name]
    if name.endswith((".gltf", ".glb")) and draw(st.booleans()):
        if name.endswith(".gltf"):
            data = json.dumps(draw(json_mutation(json.loads(data)))).encode()
        else:
            tree, binary = _glb_split(data)
            data = _glb_join(draw(json_mutation(tree)), binary)
    for _ in range(draw(st.integers(1, 4))):
        data = draw(mutation(data))
    return name, data


RENDER_ARGS = st.tuples(
    st.sampled_from(["shade", "wire", "fill"]),
    st.sampled_from(["flat", "gouraud", "phong"]),
    st.sampled_from([180.0, 40.0]),
    st.booleans(),
)
if SKIP_KNOWN:
    # test_extreme.py::test_wire_with_huge_coordinates_not_normalized (xfail, raster.py)
    RENDER_ARGS = RENDER_ARGS.filter(lambda a: a[0] != "wire" or a[3])


@FUZZ
@given(mutated_file(), RENDER_ARGS)
def test_mutated_files(case, render_args):
    name, data = case
    check_bytes(name, data, render_args=render_args)


# ---------------------------------------------------------- random files


def _num():
    return st.one_of(
        st.floats(allow_nan=True, allow_infinity=True).map(lambda x: repr(x).encode()),
        st.integers(-5, 10).map(lambda i: str(i).encode()),
        st.sampled_from(REPLACEMENTS),
    )


@st.composite
def random_obj(draw):
    lines = []
    for _ in range(draw(st.integers(0, 30))):
        kind = draw(
            st.sampled_from(
                [
                    b"v",
                    b"vn",
                    b"vt",
                    b"f",
                    b"f",
                    b"usemtl",
                    b"mtllib",
                    b"g",
                    b"#",
                    b"",
                    b"l",
                    b"junk",
                ]
            )
        )
        if kind == b"f":
            ref = st.tuples(
                st.integers(-6, 8), st.sampled_from(["", "/", "//"]), st.integers(-3, 4)
            ).map(lambda t: (str(t[0]) + (t[1] + str(t[2]) if t[1] else "")).encode())
            words = draw(st.lists(ref, min_size=0, max_size=7))
        elif kind in (b"v", b"vn", b"vt"):
            words = draw(st.lists(_num(), min_size=0, max_size=5))
        elif kind in (b"usemtl", b"mtllib"):
            words = [draw(st.sampled_from([b"red", b"blue", b"seed.mtl", b"none.mtl", b""]))]
        else:
            words = draw(st.lists(st.binary(max_size=5), max_size=3))
        end = draw(st.sampled_from([b"\n", b"\r\n", b" \\\n", b" # c\n"]))
        lines.append(b" ".join([kind, *words]) + end)
    return b"".join(lines)


@st.composite
def random_ply(draw):
    fmt = draw(st.sampled_from([b"ascii", b"binary_little_endian", b"binary_big_endian"]))
    types = st.sampled_from(
        [
            b"float",
            b"double",
            b"uchar",
            b"int",
            b"uint",
            b"short",
            b"char",
            b"float32",
            b"int32",
            b"uint8",
            b"bogus",
        ]
    )
    header = [b"ply", b"format " + fmt + b" 1.0"]
    nv = draw(st.integers(0, 6))
    nf = draw(st.integers(0, 4))
    header += [b"element vertex " + str(nv).encode()]
    header += [b"property " + draw(types) + b" " + c for c in (b"x", b"y", b"z")]
    if draw(st.booleans()):
        header += [b"property " + draw(types) + b" nx"]
    header += [
        b"element face " + str(nf).encode(),
        b"property list " + draw(types) + b" " + draw(types) + b" vertex_indices",
        b"end_header",
    ]
    head = b"\n".join(header) + b"\n"
    if fmt == b"ascii":
        rows = [b" ".join(draw(st.lists(_num(), min_size=3, max_size=4))) for _ in range(nv)]
        for _ in range(nf):
            k = draw(st.integers(0, 5))
            rows.append(
                b" ".join(
                    [str(k).encode()]
                    + [str(draw(st.integers(-1, nv + 1))).encode() for _ in range(k)]
                )
            )
        return head + b"\n".join(rows) + b"\n"
    return head + draw(st.binary(max_size=200))


@st.composite
def random_off(draw):
    nv = draw(st.integers(0, 6))
    nf = draw(st.integers(0, 4))
    rows = [
        draw(st.sampled_from([b"OFF", b"COFF", b"OFF ", b"NOFF", b"off"])),
        f"{nv} {nf} 0".encode(),
    ]
    rows += [b" ".join(draw(st.lists(_num(), min_size=2, max_size=4))) for _ in range(nv)]
    for _ in range(nf):
        k = draw(st.integers(0, 5))
        rows.append(
            b" ".join(
                [str(k).encode()]
                + [
                    str(draw(st.integers(-1, nv + 1))).encode()
                    for _ in range(draw(st.integers(0, 6)))
                ]
            )
        )
    return b"\n".join(rows) + b"\n"


@st.composite
def random_stl(draw):
    floats = st.floats(width=32, allow_nan=True, allow_infinity=True)
    n = draw(st.integers(0, 5))
    if draw(st.booleans()):
        tris = b"".join(
            struct.pack("<12fH", *draw(st.lists(floats, min_size=12, max_size=12)), 0)
            for _ in range(n)
        )
        count = draw(st.sampled_from([n, n, n + 1, 10**9, 2**32 - 1]))
        return b"\0" * 80 + struct.pack("<I", count) + tris
    out = [b"solid x"]
    for _ in range(n):
        out.append(b"facet normal " + b" ".join(draw(st.lists(_num(), min_size=3, max_size=3))))
        out.append(b"outer loop")
        for _ in range(draw(st.integers(2, 4))):
            out.append(b"vertex " + b" ".join(draw(st.lists(_num(), min_size=2, max_size=4))))
        out += [b"endloop", b"endfacet"]
    out.append(b"endsolid x")
    return b"\n".join(out) + b"\n"


@st.composite
def random_gltf_tree(draw, binary_size: int):
    n_acc = draw(st.integers(1, 3))
    small = st.integers(0, 8) | st.sampled_from([10**9, 2**32, -1])
    accessors = []
    for _ in range(n_acc):
        a = {
            "componentType": draw(st.sampled_from([5126, 5125, 5123, 5121, 5120, 1])),
            "type": draw(st.sampled_from(["VEC3", "SCALAR", "VEC2", "MAT4", "X"])),
            "count": draw(small),
        }
        if draw(st.integers(0, 4)):
            a["bufferView"] = draw(st.integers(0, 2))
        if draw(st.integers(0, 3)) == 0:
            a["byteOffset"] = draw(small)
        accessors.append(a)
    views = [
        {
            "buffer": draw(st.integers(0, 1)),
            "byteOffset": draw(st.integers(0, 16)),
            "byteLength": draw(st.integers(0, binary_size + 8)),
        }
        for _ in range(2)
    ]
    if draw(st.booleans()):
        views[0]["byteStride"] = draw(st.integers(0, 24))
    prim = {"attributes": {"POSITION": draw(st.integers(0, n_acc))}}
    if draw(st.booleans()):
        prim["indices"] = draw(st.integers(0, n_acc))
    if draw(st.booleans()):
        prim["mode"] = draw(st.sampled_from([0, 1, 4, 5, 6, 7]))
    return {
        "asset": {"version": draw(st.sampled_from(["2.0", "1.0", 2]))},
        "buffers": [{"byteLength": draw(st.sampled_from([binary_size, binary_size + 4, 10**9]))}],
        "bufferViews": views,
        "accessors": accessors,
        "meshes": [{"primitives": [prim]}],
        "nodes": [{"mesh": draw(st.integers(0, 1))}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }


@st.composite
def random_glb(draw):
    floats = st.floats(width=32, allow_nan=True, allow_infinity=True)
    binary = b"".join(struct.pack("<f", x) for x in draw(st.lists(floats, max_size=24)))
    if draw(st.booleans()):
        binary += struct.pack("<6I", 0, 1, 2, 0, 2, draw(st.integers(0, 9)))
    return _glb_join(draw(random_gltf_tree(len(binary))), binary)


@st.composite
def random_gltf(draw):
    import base64

    binary = draw(st.binary(max_size=96))
    tree = draw(random_gltf_tree(len(binary)))
    tree["buffers"][0]["uri"] = draw(
        st.sampled_from(
            [
                "data:application/octet-stream;base64," + base64.b64encode(binary).decode(),
                "missing.bin",
                "/dev/zero",
                "../../../../../../dev/zero",
                ".",
            ]
        )
    )
    return json.dumps(tree).encode()


RANDOM_FILES = st.one_of(
    st.tuples(st.just("r.obj"), random_obj()),
    st.tuples(st.just("r.ply"), random_ply()),
    st.tuples(st.just("r.off"), random_off()),
    st.tuples(st.just("r.stl"), random_stl()),
    st.tuples(st.just("r.glb"), random_glb()),
    st.tuples(st.just("r.gltf"), random_gltf()),
    st.tuples(st.just("seed.mtl"), random_obj()),  # OBJ-like junk as an MTL file
    st.tuples(
        st.sampled_from(["b.obj", "b.ply", "b.stl", "b.off", "b.glb", "b.gltf"]),
        st.binary(max_size=300),
    ),
)


@FUZZ
@given(RANDOM_FILES, RENDER_ARGS)
def test_random_files(case, render_args):
    name, data = case
    check_bytes(name, data, render_args=render_args)


# ------------------------------------------------- the property can fail


def test_seeds_load_and_render():
    """Every seed is a valid mesh (so mutations start from real files)."""
    for name in SEED_NAMES:
        mesh = check_bytes(name, SEEDS[name], expect_mesh=name != "seed.mtl")
        assert name == "seed.mtl" or mesh.n_triangles >= 4


def test_property_rejects_bad_meshes():
    """The checks of the property catch what they must catch."""
    from termshade.mesh import triangle_mesh

    with pytest.raises(AssertionError):
        assert_valid_mesh(triangle_mesh([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]], [[0, 1, 2]]))
    with pytest.raises(AssertionError):
        assert_valid_mesh(triangle_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 3]]))
    with pytest.raises(AssertionError):
        assert_valid_mesh(triangle_mesh(np.zeros((3, 3)), np.zeros((0, 3))))


def test_memory_limit_is_active():
    """An allocation far beyond the headroom fails while the examples run."""
    with pytest.raises(MemoryError):
        np.ones(MEMORY_HEADROOM * 2, np.uint8)


# ------------------------------------------- valid files that once crashed

CRASH = Path(__file__).parent / "data" / "crash"
#: crash files whose render still hits a known kernel bug: lines of vertices 1e15 and more
#: away, not normalized (xfail test_extreme.py::test_wire_with_huge_coordinates_not_normalized)
KNOWN_KERNEL_BUGS = {
    (name, mode, False)
    for name in ("stl_wire_huge.stl", "obj_fuzz_1e308.obj", "obj_quad_1e308.obj")
    for mode in ("wire", "cull")
}


@pytest.mark.parametrize("name", sorted(os.listdir(CRASH)))
def test_crash_regressions(name):
    """Valid files the fuzzer found crashing (errors are in data/bad): they load and render."""
    import itertools

    mesh = read_mesh(CRASH / name)
    assert_valid_mesh(mesh)
    for mode, shading, crease, normalize in itertools.product(
        ["shade", "wire", "fill", "cull"],
        ["flat", "gouraud", "phong"],
        [180.0, 40.0],
        [True, False],
    ):
        if (name, mode, normalize) in KNOWN_KERNEL_BUGS:
            continue
        render_check(mesh, mode, shading, crease, normalize)
