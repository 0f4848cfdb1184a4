"""Big meshes fit in memory, and the OBJ reader's allocations are bounded by the file size."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from termshade.io import _objparse as K

TERMSHADE = Path(sys.executable).with_name("termshade")
GIB = 1 << 30

_PEAK = """
import resource, subprocess, sys
out = subprocess.run(sys.argv[1:], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
sys.stderr.write(out.stderr.decode())
print(out.returncode, len(out.stdout.split()) and len(b"".join(out.stdout.split())), resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
"""


def write_quad_grid(path: Path, side: int) -> int:
    """An OBJ grid of (side - 1)^2 quads, i.e. 2 (side - 1)^2 triangles; returns that number."""
    k = np.arange(side * side)
    x, z = k % side, k // side
    y = np.zeros_like(x)  # flat: every triangle faces the camera
    i = np.arange(side - 1)
    a = (i[:, None] * side + i[None, :]).ravel() + 1
    with open(path, "w") as f:
        f.write(
            "\n".join(map("v {} {} {}".format, x.tolist(), z.tolist(), y.tolist()))
        )  # facing +z
        f.write("\n")
        f.write(
            "\n".join(
                map(
                    "f {} {} {} {}".format,
                    a.tolist(),
                    (a + 1).tolist(),
                    (a + side + 1).tolist(),
                    (a + side).tolist(),
                )
            )
        )  # ccw from +z
        f.write("\n")
    return 2 * (side - 1) ** 2


@pytest.mark.timeout(300)
def test_million_triangles_render_to_text_under_one_gigabyte(tmp_path):
    path = tmp_path / "grid.obj"
    n = write_quad_grid(path, 709)
    assert n >= 1_000_000
    out = subprocess.run(
        [
            sys.executable,
            "-c",
            _PEAK,
            str(TERMSHADE),
            "render",
            str(path),
            "--cols",
            "160",
            "--rows",
            "48",
        ],
        capture_output=True,
        text=True,
        timeout=280,
    )
    code, ink, peak_kib = (int(x) for x in out.stdout.split())
    assert code == 0, out.stderr
    assert ink >= 500  # the picture was written (the plate covers about 1/8 of it)
    assert peak_kib * 1024 < GIB, f"peak RSS {peak_kib / 1024:.0f} MiB"


@settings(max_examples=200, derandomize=True, database=None, deadline=None)
@given(
    st.binary(max_size=400)
    | st.lists(
        st.sampled_from(
            [b"v", b"vn", b"vt", b"f", b"usemtl", b"mtllib", b" ", b"\n", b"1", b"/", b"#", b"\\\n"]
        ),
        max_size=200,
    ).map(b"".join)
)
def test_obj_counts_are_bounded_by_the_file_size(data):
    """Every counted statement or corner needs at least 2 bytes of the file ("v\\n", "1 ").

    read_obj allocates 24 bytes per v/vn, 8 per f (+1), 24 per corner, 24 per
    usemtl and 16 per mtllib, so its arrays are at most a small multiple of
    the file's size whatever the file claims.
    """
    counts = K.scan_counts(np.frombuffer(data, np.uint8))
    nv, nvn, nvt, nf, nc, nu, nl = (int(c) for c in counts)
    statements = nv + nvn + nvt + nf + nu + nl
    assert 2 * statements <= len(data) + 1
    assert 2 * nc <= len(data) + 1
    allocated = 24 * (nv + nvn) + 8 * (nf + 1) + 24 * nc + 24 * nu + 16 * nl
    assert allocated <= 24 * (len(data) + 1) + 8


def test_obj_with_many_empty_statements_is_refused_in_linear_memory(tmp_path):
    path = tmp_path / "v.obj"
    path.write_bytes(b"v\n" * 2_000_000)  # 4 MB claiming 2 million vertices
    from termshade.errors import MeshError
    from termshade.io import read_mesh

    with pytest.raises(MeshError, match="1: v: expected 3 numbers"):
        read_mesh(path)
